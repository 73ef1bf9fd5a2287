//! The connections of an SSP system, batched per type: every connection's two ends resolved
//! and type-checked against the components' model descriptions, and the Jacobi transfer
//! (every source read, then every destination written) through the access function of each
//! end's FMI version.

use super::model_description::ModelDescription;
use super::ssp::Connection;
use super::{AnyInstance, FmiVersion, MasterError, Status, VariableType};
use std::collections::BTreeMap;

pub(super) fn call_ok(
    status: Status,
    what: &str,
    component: &str,
    t: f64,
) -> Result<(), MasterError> {
    match status {
        Status::Ok | Status::Warning => Ok(()),
        s => Err(MasterError::InvalidArgument(format!(
            "{component}: {what} returned {s:?} at t = {t}"
        ))),
    }
}

/// The function family that reads and writes a variable in its component: the type, except
/// that an FMI 3.0 Enumeration is accessed as Int64 (an FMI 2.0 one as Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Access {
    Real,
    Int32,
    Int64,
    Boolean,
    String,
}

fn access(version: FmiVersion, kind: VariableType) -> Access {
    match (kind, version) {
        (VariableType::Real, _) => Access::Real,
        (VariableType::Integer, _) | (VariableType::Enumeration, FmiVersion::Fmi2) => Access::Int32,
        (VariableType::Int64, _) | (VariableType::Enumeration, FmiVersion::Fmi3) => Access::Int64,
        (VariableType::Boolean, _) => Access::Boolean,
        (VariableType::String, _) => Access::String,
    }
}

/// A value type that connections carry, with its get/set for each access.
trait Carrier: Clone + Default {
    fn get(
        inst: &AnyInstance,
        access: Access,
        vrs: &[u32],
        out: &mut Vec<Self>,
    ) -> Result<Status, MasterError>;
    fn set(
        inst: &AnyInstance,
        access: Access,
        vrs: &[u32],
        values: &[Self],
    ) -> Result<Status, MasterError>;
}

/// The carriers with one access each: the same get/set on their own functions.
macro_rules! single_carrier {
    ($t:ty, $zero:expr, $get:ident, $set:ident) => {
        impl Carrier for $t {
            fn get(
                inst: &AnyInstance,
                _: Access,
                vrs: &[u32],
                out: &mut Vec<$t>,
            ) -> Result<Status, MasterError> {
                out.resize(vrs.len(), $zero);
                inst.$get(vrs, out)
            }
            fn set(
                inst: &AnyInstance,
                _: Access,
                vrs: &[u32],
                values: &[$t],
            ) -> Result<Status, MasterError> {
                inst.$set(vrs, values)
            }
        }
    };
}

single_carrier!(f64, 0.0, get_real, set_real);
single_carrier!(bool, false, get_boolean, set_boolean);

impl Carrier for String {
    fn get(
        inst: &AnyInstance,
        _: Access,
        vrs: &[u32],
        out: &mut Vec<String>,
    ) -> Result<Status, MasterError> {
        *out = inst.get_string(vrs)?;
        Ok(Status::Ok)
    }
    fn set(
        inst: &AnyInstance,
        _: Access,
        vrs: &[u32],
        values: &[String],
    ) -> Result<Status, MasterError> {
        let texts: Vec<&str> = values.iter().map(String::as_str).collect();
        inst.set_string(vrs, &texts)
    }
}

/// Integers of every width travel as i64: read with Int32 or Int64 access, written back
/// with the destination's (a value that does not fit a 32-bit destination is an error).
impl Carrier for i64 {
    fn get(
        inst: &AnyInstance,
        access: Access,
        vrs: &[u32],
        out: &mut Vec<i64>,
    ) -> Result<Status, MasterError> {
        out.resize(vrs.len(), 0);
        if access == Access::Int64 {
            return inst.get_int64(vrs, out);
        }
        let mut narrow = vec![0i32; vrs.len()];
        let status = inst.get_int32(vrs, &mut narrow)?;
        for (o, x) in out.iter_mut().zip(narrow) {
            *o = i64::from(x);
        }
        Ok(status)
    }
    fn set(
        inst: &AnyInstance,
        access: Access,
        vrs: &[u32],
        values: &[i64],
    ) -> Result<Status, MasterError> {
        if access == Access::Int64 {
            return inst.set_int64(vrs, values);
        }
        let mut narrow = Vec::with_capacity(values.len());
        for (&x, vr) in values.iter().zip(vrs) {
            narrow.push(i32::try_from(x).map_err(|_| {
                MasterError::InvalidArgument(format!(
                    "the value {x} does not fit the 32-bit input of value reference {vr}"
                ))
            })?);
        }
        inst.set_int32(vrs, &narrow)
    }
}

/// The connections of one type: per source instance (and access) the output vrs read in one
/// call, per destination instance (and access) the input vrs written in one call, and the
/// value slots between.
struct Lane<T> {
    /// per source instance and access: output vrs and the slot each one fills
    sources: Vec<(usize, Access, Vec<u32>, Vec<usize>)>,
    slot_of: BTreeMap<(usize, u32), usize>,
    /// per destination instance and access: input vrs and the slot each one reads
    dest: BTreeMap<(usize, Access), (Vec<u32>, Vec<usize>)>,
    values: Vec<T>,
    scratch: Vec<T>,
    buf: Vec<T>,
}

impl<T: Carrier> Lane<T> {
    fn new() -> Self {
        Lane {
            sources: Vec::new(),
            slot_of: BTreeMap::new(),
            dest: BTreeMap::new(),
            values: Vec::new(),
            scratch: Vec::new(),
            buf: Vec::new(),
        }
    }

    fn connect(&mut self, (si, sa, svr): End, (di, da, dvr): End) {
        let next = self.slot_of.len();
        let slot = *self.slot_of.entry((si, svr)).or_insert_with(|| {
            match self.sources.iter_mut().find(|s| (s.0, s.1) == (si, sa)) {
                Some(s) => {
                    s.2.push(svr);
                    s.3.push(next);
                }
                None => self.sources.push((si, sa, vec![svr], vec![next])),
            }
            next
        });
        let d = self.dest.entry((di, da)).or_default();
        d.0.push(dvr);
        d.1.push(slot);
        self.values.resize(self.slot_of.len(), T::default());
    }

    /// Reads every source at t.
    fn gather(
        &mut self,
        instances: &[AnyInstance],
        names: &[String],
        t: f64,
    ) -> Result<(), MasterError> {
        for (si, access, vrs, slots) in &self.sources {
            let inst = &instances[*si];
            let st = T::get(inst, *access, vrs, &mut self.scratch)?;
            call_ok(
                st,
                &format!("{}Get", inst.version().prefix()),
                &names[*si],
                t,
            )?;
            for (&slot, x) in slots.iter().zip(self.scratch.drain(..)) {
                self.values[slot] = x;
            }
        }
        Ok(())
    }

    /// Writes every destination not in `skip`.
    fn scatter(
        &mut self,
        instances: &[AnyInstance],
        names: &[String],
        t: f64,
        skip: &[bool],
    ) -> Result<(), MasterError> {
        for ((di, access), (vrs, slots)) in &self.dest {
            if skip[*di] {
                continue;
            }
            self.buf.clear();
            self.buf
                .extend(slots.iter().map(|&s| self.values[s].clone()));
            let inst = &instances[*di];
            let st = T::set(inst, *access, vrs, &self.buf).map_err(|e| match e {
                MasterError::InvalidArgument(m) => {
                    MasterError::InvalidArgument(format!("{}: {m} at t = {t}", names[*di]))
                }
                e => e,
            })?;
            call_ok(
                st,
                &format!("{}Set", inst.version().prefix()),
                &names[*di],
                t,
            )?;
        }
        Ok(())
    }
}

/// One end of a connection: instance, access, value reference.
type End = (usize, Access, u32);

/// Every connection, by type.
pub(super) struct Links {
    real: Lane<f64>,
    integer: Lane<i64>,
    boolean: Lane<bool>,
    string: Lane<String>,
}

impl Links {
    /// Resolves and type-checks the connections against the components' model descriptions.
    pub(super) fn new(
        connections: &[Connection],
        index: &BTreeMap<&str, usize>,
        mds: &[&ModelDescription],
        versions: &[FmiVersion],
    ) -> Result<Links, MasterError> {
        let mut links = Links {
            real: Lane::new(),
            integer: Lane::new(),
            boolean: Lane::new(),
            string: Lane::new(),
        };
        let mut fed: BTreeMap<(usize, u32), String> = BTreeMap::new();
        for con in connections {
            let from = format!("{}.{}", con.start_element, con.start_connector);
            let to = format!("{}.{}", con.end_element, con.end_connector);
            let what =
                |m: String| MasterError::InvalidArgument(format!("connection {from} → {to}: {m}"));
            let resolve = |element: &str, connector: &str| {
                let i = index[element];
                let v = mds[i].variable(connector).ok_or_else(|| {
                    what(format!(
                        "component {element:?} has no variable {connector:?}"
                    ))
                })?;
                let kind = v.exchange_type().map_err(|e| what(e.to_string()))?;
                Ok::<_, MasterError>((i, v.value_reference, Some(kind)))
            };
            let (si, svr, skind) = resolve(&con.start_element, &con.start_connector)?;
            let (di, dvr, dkind) = resolve(&con.end_element, &con.end_connector)?;
            let end = |i: usize, vr: u32, kind: Option<VariableType>| {
                (
                    i,
                    access(versions[i], kind.unwrap_or(VariableType::Real)),
                    vr,
                )
            };
            let (from_end, to_end) = (end(si, svr, skind), end(di, dvr, dkind));
            let carrier = |k: Option<VariableType>| match k {
                Some(VariableType::Enumeration) => Some(VariableType::Integer),
                k => k,
            };
            if carrier(skind) != carrier(dkind) {
                return Err(what(format!(
                    "{from} is {} but {to} is {}; a connection joins variables of one type",
                    type_name(skind),
                    type_name(dkind)
                )));
            }
            if let Some(earlier) = fed.insert((di, dvr), from.clone()) {
                return Err(what(format!("{to} is already connected to {earlier}")));
            }
            match carrier(skind) {
                Some(VariableType::Real) => links.real.connect(from_end, to_end),
                Some(VariableType::Integer | VariableType::Int64) => {
                    links.integer.connect(from_end, to_end)
                }
                Some(VariableType::Boolean) => links.boolean.connect(from_end, to_end),
                Some(VariableType::String) => links.string.connect(from_end, to_end),
                _ => return Err(what("untyped variable".into())),
            }
        }
        Ok(links)
    }

    /// Jacobi transfer at t: every source read, then every destination not in `skip` written.
    pub(super) fn transfer(
        &mut self,
        instances: &[AnyInstance],
        names: &[String],
        t: f64,
        skip: &[bool],
    ) -> Result<(), MasterError> {
        self.real.gather(instances, names, t)?;
        self.integer.gather(instances, names, t)?;
        self.boolean.gather(instances, names, t)?;
        self.string.gather(instances, names, t)?;
        self.real.scatter(instances, names, t, skip)?;
        self.integer.scatter(instances, names, t, skip)?;
        self.boolean.scatter(instances, names, t, skip)?;
        self.string.scatter(instances, names, t, skip)
    }
}

fn type_name(kind: Option<VariableType>) -> String {
    kind.map_or("untyped".into(), |k| format!("{k:?}"))
}
