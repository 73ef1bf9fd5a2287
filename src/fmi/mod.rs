//! What the FMI 2.0 and FMI 3.0 export layers share: the model contract (`CoSimModel`), the
//! description generated from each FMU's XML, the logger's filtering, the serialized FMU
//! state format and the per-instance bookkeeping. Nothing here names a C type of either
//! standard: each layer converts its own status and state types at its C boundary.

pub mod binary;
pub mod calls;
pub mod derivatives;
pub mod description;
pub mod ffi;
pub mod fmu_state;
pub mod instance;
pub mod logger;
pub mod model;
pub mod serial;
pub mod values;

pub use description::ModelDescription;
pub use logger::{LogSink, Logger, Status};
pub use model::{CoSimModel, FmuEntry, Outcome};
pub use serial::{SerialError, StateReader, StateWriter};
