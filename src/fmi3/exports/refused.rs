//! Every other function of the FMI 3.0 headers, exported so that an importer binding them
//! all finds them, and answering `fmi3Error` with a log line saying why: Model Exchange and
//! Scheduled Execution are not implemented, the FMUs declare no clocks, no structural
//! parameters (so no configuration mode), no output derivatives, and no variable of the
//! types below. A request for no variable of such a type names nothing to refuse and
//! returns fmi3OK.

#![allow(non_snake_case)]

use super::*;

const CS_ONLY: &str = "this FMU implements Co-Simulation only";
const NO_CLOCKS: &str = "the FMU declares no clocks";

/// Functions that take an instance and are refused whatever their arguments.
macro_rules! refused {
    ($($name:ident($($arg:ident: $ty:ty),*) => $why:expr;)*) => {$(
        /// Refused (see the module docs).
        ///
        /// # Safety
        /// `instance` is null or a live instance; no other argument is read.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $ty),*) -> fmi3Status {
            $(let _ = $arg;)*
            call(instance, stringify!($name), mask::LIVE, |inst| {
                inst.fail(&format!("{}: {}", stringify!($name), $why))
            })
        }
    )*};
}

refused! {
    fmi3EnterConfigurationMode() => "the FMU declares no structural parameters";
    fmi3ExitConfigurationMode() => "the FMU declares no structural parameters";
    fmi3GetNumberOfVariableDependencies(_vr: fmi3ValueReference, _n: *mut usize)
        => "not provided: the dependencies are those of the ModelStructure in modelDescription.xml";
    fmi3GetVariableDependencies(
        _dependent: fmi3ValueReference,
        _element_indices_of_dependent: *mut usize,
        _independents: *mut fmi3ValueReference,
        _element_indices_of_independents: *mut usize,
        _dependency_kinds: *mut fmi3DependencyKind,
        _n: usize
    ) => "not provided: the dependencies are those of the ModelStructure in modelDescription.xml";
    fmi3GetOutputDerivatives(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _orders: *const fmi3Int32,
        _values: *mut fmi3Float64,
        _n: usize
    ) => "the FMU declares maxOutputDerivativeOrder=\"0\"; no output derivatives are provided";
    fmi3GetIntervalDecimal(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _intervals: *mut fmi3Float64,
        _qualifiers: *mut fmi3IntervalQualifier
    ) => NO_CLOCKS;
    fmi3GetIntervalFraction(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _counters: *mut fmi3UInt64,
        _resolutions: *mut fmi3UInt64,
        _qualifiers: *mut fmi3IntervalQualifier
    ) => NO_CLOCKS;
    fmi3GetShiftDecimal(_vr: *const fmi3ValueReference, _nvr: usize, _shifts: *mut fmi3Float64)
        => NO_CLOCKS;
    fmi3GetShiftFraction(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _counters: *mut fmi3UInt64,
        _resolutions: *mut fmi3UInt64
    ) => NO_CLOCKS;
    fmi3SetIntervalDecimal(_vr: *const fmi3ValueReference, _nvr: usize, _intervals: *const fmi3Float64)
        => NO_CLOCKS;
    fmi3SetIntervalFraction(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _counters: *const fmi3UInt64,
        _resolutions: *const fmi3UInt64
    ) => NO_CLOCKS;
    fmi3SetShiftDecimal(_vr: *const fmi3ValueReference, _nvr: usize, _shifts: *const fmi3Float64)
        => NO_CLOCKS;
    fmi3SetShiftFraction(
        _vr: *const fmi3ValueReference,
        _nvr: usize,
        _counters: *const fmi3UInt64,
        _resolutions: *const fmi3UInt64
    ) => NO_CLOCKS;
    fmi3EvaluateDiscreteStates() => "the FMU has no Event Mode and no clocks";
    fmi3UpdateDiscreteStates(
        _discrete_states_need_update: *mut fmi3Boolean,
        _terminate_simulation: *mut fmi3Boolean,
        _nominals_changed: *mut fmi3Boolean,
        _values_changed: *mut fmi3Boolean,
        _next_event_time_defined: *mut fmi3Boolean,
        _next_event_time: *mut fmi3Float64
    ) => "the FMU has no Event Mode";
    fmi3EnterContinuousTimeMode() => CS_ONLY;
    fmi3CompletedIntegratorStep(
        _no_set_fmu_state_prior: fmi3Boolean,
        _enter_event_mode: *mut fmi3Boolean,
        _terminate_simulation: *mut fmi3Boolean
    ) => CS_ONLY;
    fmi3SetTime(_time: fmi3Float64) => CS_ONLY;
    fmi3SetContinuousStates(_states: *const fmi3Float64, _n: usize) => CS_ONLY;
    fmi3GetContinuousStateDerivatives(_derivatives: *mut fmi3Float64, _n: usize) => CS_ONLY;
    fmi3GetEventIndicators(_indicators: *mut fmi3Float64, _n: usize) => CS_ONLY;
    fmi3GetContinuousStates(_states: *mut fmi3Float64, _n: usize) => CS_ONLY;
    fmi3GetNominalsOfContinuousStates(_nominals: *mut fmi3Float64, _n: usize) => CS_ONLY;
    fmi3GetNumberOfEventIndicators(_n: *mut usize) => CS_ONLY;
    fmi3GetNumberOfContinuousStates(_n: *mut usize) => CS_ONLY;
    fmi3ActivateModelPartition(_clock: fmi3ValueReference, _time: fmi3Float64) => CS_ONLY;
}

/// A getter or setter of a type no variable has: fine for no value references, refused
/// for any.
unsafe fn no_variables(
    c: fmi3Instance,
    func: &'static str,
    allowed: u16,
    ty: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    call(c, func, allowed, |inst| {
        if nvr == 0 {
            return fmi3OK;
        }
        let first = crate::fmi::ffi::slice(vr, nvr).and_then(|v| v.first().copied());
        inst.fail(&format!(
            "{func}: {} has no {ty} variables (value reference {})",
            inst.description.model_identifier,
            first.map_or("NULL".to_string(), |r| r.to_string())
        ))
    })
}

/// Get and set of a numeric type without variables.
macro_rules! untyped {
    ($($get:ident, $set:ident, $t:ty, $name:literal;)*) => {$(
        /// Refused for any value reference (see the module docs).
        ///
        /// # Safety
        /// `vr` is null or points to `nvr` value references.
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *mut $t, _n: usize) -> fmi3Status {
            no_variables(c, stringify!($get), mask::GET_VALUES, $name, vr, nvr)
        }
        /// Refused for any value reference (see the module docs).
        ///
        /// # Safety
        /// `vr` is null or points to `nvr` value references.
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _values: *const $t, _n: usize) -> fmi3Status {
            no_variables(c, stringify!($set), mask::SET_VALUES, $name, vr, nvr)
        }
    )*};
}

untyped! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32, "Float32";
    fmi3GetInt8, fmi3SetInt8, fmi3Int8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, fmi3Int16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32, "UInt32";
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64, "UInt64";
}

/// # Safety
/// `vr` is null or points to `nvr` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut fmi3Binary,
    _n: usize,
) -> fmi3Status {
    no_variables(c, "fmi3GetBinary", mask::GET_VALUES, "Binary", vr, nvr)
}

/// # Safety
/// `vr` is null or points to `nvr` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _sizes: *const usize,
    _values: *const fmi3Binary,
    _n: usize,
) -> fmi3Status {
    no_variables(c, "fmi3SetBinary", mask::SET_VALUES, "Binary", vr, nvr)
}

/// # Safety
/// `vr` is null or points to `nvr` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *mut fmi3Clock,
) -> fmi3Status {
    no_variables(c, "fmi3GetClock", mask::LIVE, "Clock", vr, nvr)
}

/// # Safety
/// `vr` is null or points to `nvr` value references.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *const fmi3Clock,
) -> fmi3Status {
    no_variables(c, "fmi3SetClock", mask::LIVE, "Clock", vr, nvr)
}

/// Model Exchange is not implemented: no instance is created.
///
/// # Safety
/// Pointer arguments are null or valid per the FMI 3.0 standard.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    no_instance(
        "fmi3InstantiateModelExchange",
        instanceName,
        instanceEnvironment,
        logMessage,
    )
}

/// Scheduled Execution is not implemented: no instance is created.
///
/// # Safety
/// Pointer arguments are null or valid per the FMI 3.0 standard.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    no_instance(
        "fmi3InstantiateScheduledExecution",
        instanceName,
        instanceEnvironment,
        logMessage,
    )
}

unsafe fn no_instance(
    func: &str,
    name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        logger(
            log,
            environment,
            c_str(name).unwrap_or("?"),
            &REQUIRED_CATEGORIES,
            true,
        )
        .error(&format!("{func}: {CS_ONLY}"));
    }));
    std::ptr::null_mut()
}
