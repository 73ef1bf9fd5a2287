//! The saved states of an FMI 2.0 instance (`fmi2FMUstate`): get, set, serialize.

use super::Instance;
use crate::master::ffi::*;
use crate::master::MasterError;

/// A saved FMU state (`fmi2FMUstate`), freed with `fmi2FreeFMUstate` on drop.
pub struct FmuState<'a> {
    pub(super) instance: &'a Instance,
    pub(super) state: Fmi2FmuState,
}

impl Drop for FmuState<'_> {
    fn drop(&mut self) {
        if let Some(free_state) = self.instance.shared.api.free_fmu_state {
            if !self.instance.fatal.get() && !self.state.is_null() {
                unsafe { free_state(self.instance.component, &mut self.state) };
            }
        }
    }
}

impl Instance {
    /// An FMU state belongs to the instance that made it (FMI 2.0 §2.1.8): handing it to
    /// another instance is refused here instead of being passed to the FMU.
    fn owns(&self, saved: &FmuState<'_>) -> Result<(), MasterError> {
        if std::ptr::eq(saved.instance, self) {
            Ok(())
        } else {
            Err(MasterError::InvalidArgument(
                "this FMU state belongs to another instance".into(),
            ))
        }
    }

    /// `fmi2GetFMUstate`: a new saved copy of the instance's state.
    pub fn get_fmu_state(&self) -> Result<FmuState<'_>, MasterError> {
        self.guard()?;
        let f = self
            .shared
            .api
            .get_fmu_state
            .ok_or(MasterError::Unsupported("fmi2GetFMUstate"))?;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        let raw = unsafe { f(self.component, &mut state) };
        self.check("fmi2GetFMUstate", raw)?;
        Ok(FmuState {
            instance: self,
            state,
        })
    }

    /// `fmi2GetFMUstate` into an existing state (the FMU overwrites it in place).
    pub fn update_fmu_state(&self, saved: &mut FmuState<'_>) -> Result<Fmi2Status, MasterError> {
        self.guard()?;
        self.owns(saved)?;
        let f = self
            .shared
            .api
            .get_fmu_state
            .ok_or(MasterError::Unsupported("fmi2GetFMUstate"))?;
        let raw = unsafe { f(self.component, &mut saved.state) };
        self.check("fmi2GetFMUstate", raw)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&self, saved: &FmuState<'_>) -> Result<Fmi2Status, MasterError> {
        self.guard()?;
        self.owns(saved)?;
        let f = self
            .shared
            .api
            .set_fmu_state
            .ok_or(MasterError::Unsupported("fmi2SetFMUstate"))?;
        let raw = unsafe { f(self.component, saved.state) };
        self.check("fmi2SetFMUstate", raw)
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&self, saved: &FmuState<'_>) -> Result<Vec<u8>, MasterError> {
        self.guard()?;
        self.owns(saved)?;
        let size_fn = self
            .shared
            .api
            .serialized_fmu_state_size
            .ok_or(MasterError::Unsupported("fmi2SerializedFMUstateSize"))?;
        let ser_fn = self
            .shared
            .api
            .serialize_fmu_state
            .ok_or(MasterError::Unsupported("fmi2SerializeFMUstate"))?;
        let mut size = 0usize;
        let raw = unsafe { size_fn(self.component, saved.state, &mut size) };
        self.check("fmi2SerializedFMUstateSize", raw)?;
        let mut bytes = vec![0u8; size];
        let raw = unsafe {
            ser_fn(
                self.component,
                saved.state,
                bytes.as_mut_ptr() as *mut Fmi2Byte,
                size,
            )
        };
        self.check("fmi2SerializeFMUstate", raw)?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate` into a new state.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> Result<FmuState<'_>, MasterError> {
        self.guard()?;
        let f = self
            .shared
            .api
            .de_serialize_fmu_state
            .ok_or(MasterError::Unsupported("fmi2DeSerializeFMUstate"))?;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        let raw = unsafe {
            f(
                self.component,
                bytes.as_ptr() as *const Fmi2Byte,
                bytes.len(),
                &mut state,
            )
        };
        self.check("fmi2DeSerializeFMUstate", raw)?;
        Ok(FmuState {
            instance: self,
            state,
        })
    }
}
