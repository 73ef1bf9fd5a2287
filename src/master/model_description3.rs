//! `modelDescription.xml` of FMI 3.0, parsed with quick-xml + serde and converted to the form
//! of [`ModelDescription`] the master's loops read for both versions: Float64 → Real, Int32 →
//! Integer, Int64 → Int64, Boolean, String and Enumeration alike, the instantiationToken as
//! `guid`, the value references of ModelStructure as 1-based indices into ModelVariables (the
//! FMI 2.0 form), an `Alias` as one more variable of the same value reference (as FMI 2.0
//! writes aliases). Variables of the types this master does not carry (Float32, the 8-, 16-bit
//! and unsigned integers, Binary, Clock) and arrays are kept, named, with the reason
//! ([`ScalarVariable::unsupported`]); using one is refused, loading is not.
//!
//! Unknown attributes and child elements (annotations, vendor extensions) are ignored.

use super::model_description::*;
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
struct Root {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@generationTool", default)]
    generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention", default)]
    variable_naming_convention: Option<String>,
    #[serde(rename = "ModelExchange", default)]
    model_exchange: Option<Interface>,
    #[serde(rename = "ScheduledExecution", default)]
    scheduled_execution: Option<Interface>,
    #[serde(rename = "CoSimulation", default)]
    co_simulation: Option<CoSimulation3>,
    #[serde(rename = "UnitDefinitions", default)]
    unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", default)]
    type_definitions: Option<TypeDefinitions3>,
    #[serde(rename = "LogCategories", default)]
    log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", default)]
    default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables3,
    #[serde(rename = "ModelStructure", default)]
    model_structure: ModelStructure3,
}

#[derive(Deserialize)]
struct Interface {
    #[serde(rename = "@modelIdentifier")]
    _model_identifier: String,
}

#[derive(Deserialize)]
struct CoSimulation3 {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState", default)]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUState", default)]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives", default)]
    provides_directional_derivatives: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    max_output_derivative_order: u32,
}

#[derive(Deserialize, Default)]
struct TypeDefinitions3 {
    #[serde(rename = "$value", default)]
    types: Vec<TypeDefinition3>,
}

/// Every type definition element of the FMI 3.0 schema; only Float64Type, Int32Type and
/// EnumerationType have a counterpart in the converted form.
#[derive(Deserialize)]
#[allow(clippy::enum_variant_names)] // the schema's element names
enum TypeDefinition3 {
    Float32Type(serde::de::IgnoredAny),
    Float64Type(Type3),
    Int8Type(serde::de::IgnoredAny),
    UInt8Type(serde::de::IgnoredAny),
    Int16Type(serde::de::IgnoredAny),
    UInt16Type(serde::de::IgnoredAny),
    Int32Type(Type3),
    UInt32Type(serde::de::IgnoredAny),
    Int64Type(serde::de::IgnoredAny),
    UInt64Type(serde::de::IgnoredAny),
    BooleanType(serde::de::IgnoredAny),
    StringType(serde::de::IgnoredAny),
    BinaryType(serde::de::IgnoredAny),
    EnumerationType(Type3),
    ClockType(serde::de::IgnoredAny),
}

/// The attributes of any type definition, numbers as text (parsed by the type's rules).
#[derive(Deserialize)]
struct Type3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@quantity", default)]
    quantity: Option<String>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
    #[serde(rename = "@displayUnit", default)]
    display_unit: Option<String>,
    #[serde(rename = "@min", default)]
    min: Option<String>,
    #[serde(rename = "@max", default)]
    max: Option<String>,
    #[serde(rename = "@nominal", default)]
    nominal: Option<String>,
    #[serde(rename = "Item", default)]
    items: Vec<Item3>,
}

#[derive(Deserialize)]
struct Item3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@value")]
    value: i64,
    #[serde(rename = "@description", default)]
    description: Option<String>,
}

#[derive(Deserialize, Default)]
struct ModelVariables3 {
    #[serde(rename = "$value", default)]
    variables: Vec<Variable3>,
}

/// Every variable element of the FMI 3.0 schema.
#[derive(Deserialize)]
enum Variable3 {
    Float32(Var3),
    Float64(Var3),
    Int8(Var3),
    UInt8(Var3),
    Int16(Var3),
    UInt16(Var3),
    Int32(Var3),
    UInt32(Var3),
    Int64(Var3),
    UInt64(Var3),
    Boolean(Var3),
    String(Var3),
    Binary(Var3),
    Enumeration(Var3),
    Clock(Var3),
}

/// The attributes of any variable element; the typed ones as text, parsed by the element's
/// type (an array's `start` is a list).
#[derive(Deserialize)]
struct Var3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", default)]
    description: Option<String>,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "@variability", default)]
    variability: Option<Variability>,
    #[serde(rename = "@initial", default)]
    initial: Option<Initial>,
    #[serde(rename = "@declaredType", default)]
    declared_type: Option<String>,
    #[serde(rename = "@quantity", default)]
    quantity: Option<String>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
    #[serde(rename = "@displayUnit", default)]
    display_unit: Option<String>,
    #[serde(rename = "@min", default)]
    min: Option<String>,
    #[serde(rename = "@max", default)]
    max: Option<String>,
    #[serde(rename = "@nominal", default)]
    nominal: Option<String>,
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@derivative", default)]
    derivative: Option<u32>,
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<serde::de::IgnoredAny>,
    #[serde(rename = "Start", default)]
    start_values: Vec<StartValue>,
    #[serde(rename = "Alias", default)]
    aliases: Vec<Alias3>,
}

#[derive(Deserialize)]
struct StartValue {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Deserialize)]
struct Alias3 {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description", default)]
    description: Option<String>,
}

#[derive(Deserialize, Default)]
struct ModelStructure3 {
    #[serde(rename = "$value", default)]
    unknowns: Vec<Unknown3>,
}

#[derive(Deserialize)]
enum Unknown3 {
    Output(Dependencies3),
    ContinuousStateDerivative(Dependencies3),
    ClockedState(serde::de::IgnoredAny),
    InitialUnknown(Dependencies3),
    EventIndicator(serde::de::IgnoredAny),
}

#[derive(Deserialize)]
struct Dependencies3 {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", default)]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", default)]
    dependencies_kind: Option<String>,
}

/// Why a description cannot be converted; the text names the element.
type Result<T> = std::result::Result<T, String>;

/// `text` as a number of type `T`, the message naming `what`.
fn number<T: std::str::FromStr>(
    text: &Option<String>,
    what: impl Fn() -> String,
) -> Result<Option<T>>
where
    T::Err: std::fmt::Display,
{
    text.as_deref()
        .map(|t| {
            t.trim()
                .parse::<T>()
                .map_err(|e| format!("{}: {t:?}: {e}", what()))
        })
        .transpose()
}

/// xs:boolean.
fn boolean(text: &Option<String>, what: impl Fn() -> String) -> Result<Option<bool>> {
    text.as_deref()
        .map(|t| match t.trim() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            other => Err(format!("{}: {other:?} is not a boolean", what())),
        })
        .transpose()
}

fn causality(text: Option<&str>) -> Result<Causality> {
    Ok(match text {
        None | Some("local") => Causality::Local,
        Some("parameter") => Causality::Parameter,
        // Structural parameters are parameters set before initialization here: this master
        // never enters Configuration Mode.
        Some("structuralParameter") => Causality::Parameter,
        Some("calculatedParameter") => Causality::CalculatedParameter,
        Some("input") => Causality::Input,
        Some("output") => Causality::Output,
        Some("independent") => Causality::Independent,
        Some(other) => return Err(format!("unknown causality {other:?}")),
    })
}

/// Enumeration values travel as 32-bit integers in both versions (FMI 3.0 accesses them as
/// Int64); a value outside that range is refused at load, naming it.
fn enum_value(x: i64, what: impl Fn() -> String) -> Result<i32> {
    i32::try_from(x).map_err(|_| {
        format!(
            "{}: {x} is outside the range this master carries Enumerations in ({} to {})",
            what(),
            i32::MIN,
            i32::MAX
        )
    })
}

/// The converted variable(s) of one element: the variable, then one per alias.
fn convert_variable(element: Variable3) -> Result<Vec<ScalarVariable>> {
    use Variable3 as V;
    let (kind, v) = match element {
        V::Float32(v) => ("Float32", v),
        V::Float64(v) => ("Float64", v),
        V::Int8(v) => ("Int8", v),
        V::UInt8(v) => ("UInt8", v),
        V::Int16(v) => ("Int16", v),
        V::UInt16(v) => ("UInt16", v),
        V::Int32(v) => ("Int32", v),
        V::UInt32(v) => ("UInt32", v),
        V::Int64(v) => ("Int64", v),
        V::UInt64(v) => ("UInt64", v),
        V::Boolean(v) => ("Boolean", v),
        V::String(v) => ("String", v),
        V::Binary(v) => ("Binary", v),
        V::Enumeration(v) => ("Enumeration", v),
        V::Clock(v) => ("Clock", v),
    };
    let what = |attribute: &str| {
        let name = v.name.clone();
        let attribute = attribute.to_string();
        move || format!("{kind} variable {name:?}, attribute {attribute}")
    };
    let float = kind == "Float64" || kind == "Float32";
    let mut out = ScalarVariable {
        name: v.name.clone(),
        value_reference: v.value_reference,
        description: v.description.clone(),
        causality: causality(v.causality.as_deref())
            .map_err(|e| format!("{kind} variable {:?}: {e}", v.name))?,
        // FMI 3.0: continuous is the default of Float variables only.
        variability: v.variability.unwrap_or(if float {
            Variability::Continuous
        } else {
            Variability::Discrete
        }),
        initial: v.initial,
        real: None,
        integer: None,
        boolean: None,
        string: None,
        enumeration: None,
        int64: None,
        unsupported: None,
    };
    if !v.dimensions.is_empty() {
        out.unsupported = Some(format!("an array of {kind}"));
    } else {
        match kind {
            "Float64" => {
                out.real = Some(RealAttributes {
                    declared_type: v.declared_type.clone(),
                    quantity: v.quantity.clone(),
                    unit: v.unit.clone(),
                    display_unit: v.display_unit.clone(),
                    min: number(&v.min, what("min"))?,
                    max: number(&v.max, what("max"))?,
                    nominal: number(&v.nominal, what("nominal"))?,
                    start: number(&v.start, what("start"))?,
                    // A value reference until `convert` turns it into an index.
                    derivative: v.derivative,
                })
            }
            "Int32" => {
                out.integer = Some(IntegerAttributes {
                    declared_type: v.declared_type.clone(),
                    quantity: v.quantity.clone(),
                    min: number(&v.min, what("min"))?,
                    max: number(&v.max, what("max"))?,
                    start: number(&v.start, what("start"))?,
                })
            }
            "Int64" => {
                out.int64 = Some(Int64Attributes {
                    declared_type: v.declared_type.clone(),
                    quantity: v.quantity.clone(),
                    min: number(&v.min, what("min"))?,
                    max: number(&v.max, what("max"))?,
                    start: number(&v.start, what("start"))?,
                })
            }
            "Enumeration" => {
                let narrow =
                    |x: Option<i64>, a: &str| x.map(|x| enum_value(x, what(a))).transpose();
                out.enumeration = Some(IntegerAttributes {
                    declared_type: v.declared_type.clone(),
                    quantity: v.quantity.clone(),
                    min: narrow(number(&v.min, what("min"))?, "min")?,
                    max: narrow(number(&v.max, what("max"))?, "max")?,
                    start: narrow(number(&v.start, what("start"))?, "start")?,
                })
            }
            "Boolean" => {
                out.boolean = Some(BooleanAttributes {
                    declared_type: v.declared_type.clone(),
                    start: boolean(&v.start, what("start"))?,
                })
            }
            "String" => {
                out.string = Some(StringAttributes {
                    declared_type: v.declared_type.clone(),
                    start: v.start_values.first().map(|s| s.value.clone()),
                })
            }
            other => out.unsupported = Some(format!("of type {other}")),
        }
    }
    let mut all = Vec::with_capacity(1 + v.aliases.len());
    for alias in &v.aliases {
        let mut a = out.clone();
        a.name = alias.name.clone();
        a.description = alias.description.clone();
        all.push(a);
    }
    all.insert(0, out);
    Ok(all)
}

fn convert_type(t: TypeDefinition3) -> Result<Option<SimpleType>> {
    use TypeDefinition3 as T;
    let what = |name: &str, attribute: &str| {
        let name = name.to_string();
        let attribute = attribute.to_string();
        move || format!("type {name:?}, attribute {attribute}")
    };
    let simple = |t: &Type3| SimpleType {
        name: t.name.clone(),
        description: t.description.clone(),
        real: None,
        integer: None,
        enumeration: None,
    };
    Ok(match t {
        T::Float64Type(t) => Some(SimpleType {
            real: Some(RealAttributes {
                declared_type: None,
                quantity: t.quantity.clone(),
                unit: t.unit.clone(),
                display_unit: t.display_unit.clone(),
                min: number(&t.min, what(&t.name, "min"))?,
                max: number(&t.max, what(&t.name, "max"))?,
                nominal: number(&t.nominal, what(&t.name, "nominal"))?,
                start: None,
                derivative: None,
            }),
            ..simple(&t)
        }),
        T::Int32Type(t) => Some(SimpleType {
            integer: Some(IntegerAttributes {
                declared_type: None,
                quantity: t.quantity.clone(),
                min: number(&t.min, what(&t.name, "min"))?,
                max: number(&t.max, what(&t.name, "max"))?,
                start: None,
            }),
            ..simple(&t)
        }),
        T::EnumerationType(t) => {
            let mut items = Vec::with_capacity(t.items.len());
            for item in &t.items {
                items.push(EnumerationItem {
                    name: item.name.clone(),
                    value: enum_value(item.value, || {
                        format!("type {:?}, item {:?}", t.name, item.name)
                    })?,
                    description: item.description.clone(),
                });
            }
            Some(SimpleType {
                enumeration: Some(EnumerationType {
                    quantity: t.quantity.clone(),
                    items,
                }),
                ..simple(&t)
            })
        }
        _ => None,
    })
}

/// Parses an FMI 3.0 model description into the converted form. A description without a
/// CoSimulation element is refused, naming the interfaces it has.
pub fn parse(xml: &str) -> std::result::Result<ModelDescription, String> {
    let root: Root = quick_xml::de::from_str(xml).map_err(|e| e.to_string())?;
    let Some(cs) = root.co_simulation else {
        let has: Vec<&str> = [
            root.model_exchange.as_ref().map(|_| "Model Exchange"),
            root.scheduled_execution
                .as_ref()
                .map(|_| "Scheduled Execution"),
        ]
        .into_iter()
        .flatten()
        .collect();
        return Err(if has.is_empty() {
            "no CoSimulation element: not a Co-Simulation FMU".to_string()
        } else {
            format!(
                "no CoSimulation element: the FMU implements only {}; this master runs \
                 Co-Simulation",
                has.join(" and ")
            )
        });
    };
    let mut variables = Vec::with_capacity(root.model_variables.variables.len());
    for element in root.model_variables.variables {
        variables.extend(convert_variable(element)?);
    }
    // The first variable of each value reference (not its aliases) is the one ModelStructure
    // and `derivative` name.
    let mut index_of: BTreeMap<u32, usize> = BTreeMap::new();
    for (i, v) in variables.iter().enumerate() {
        index_of.entry(v.value_reference).or_insert(i + 1);
    }
    let index = |vr: u32, whose: &str| {
        index_of
            .get(&vr)
            .copied()
            .ok_or_else(|| format!("{whose}: no variable has value reference {vr}"))
    };
    for v in &mut variables {
        if let Some(real) = v.real.as_mut() {
            if let Some(vr) = real.derivative {
                real.derivative = Some(index(vr, &format!("derivative of {:?}", v.name))? as u32);
            }
        }
    }
    let mut structure = ModelStructure::default();
    for unknown in root.model_structure.unknowns {
        let (list, u) = match unknown {
            Unknown3::Output(u) => (&mut structure.outputs, u),
            Unknown3::ContinuousStateDerivative(u) => (&mut structure.derivatives, u),
            Unknown3::InitialUnknown(u) => (&mut structure.initial_unknowns, u),
            Unknown3::ClockedState(_) | Unknown3::EventIndicator(_) => continue,
        };
        let whose = format!(
            "ModelStructure entry of value reference {}",
            u.value_reference
        );
        let dependencies = u
            .dependencies
            .as_deref()
            .map(|text| {
                text.split_whitespace()
                    .map(|t| {
                        let vr = t
                            .parse::<u32>()
                            .map_err(|e| format!("{whose}: {t:?}: {e}"))?;
                        index(vr, &whose).map(|i| i.to_string())
                    })
                    .collect::<Result<Vec<_>>>()
                    .map(|ids| ids.join(" "))
            })
            .transpose()?;
        list.get_or_insert_with(UnknownList::default)
            .unknowns
            .push(Unknown {
                index: index(u.value_reference, &whose)?,
                dependencies,
                dependencies_kind: u.dependencies_kind,
            });
    }
    let mut simple_types = Vec::new();
    for t in root.type_definitions.unwrap_or_default().types {
        simple_types.extend(convert_type(t)?);
    }
    Ok(ModelDescription {
        fmi_version: root.fmi_version,
        model_name: root.model_name,
        guid: root.instantiation_token,
        description: root.description,
        generation_tool: root.generation_tool,
        variable_naming_convention: root.variable_naming_convention,
        co_simulation: Some(CoSimulation {
            model_identifier: cs.model_identifier,
            needs_execution_tool: cs.needs_execution_tool,
            can_handle_variable_communication_step_size: cs
                .can_handle_variable_communication_step_size,
            can_interpolate_inputs: false,
            max_output_derivative_order: cs.max_output_derivative_order,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: cs.can_be_instantiated_only_once_per_process,
            can_not_use_memory_management_functions: false,
            can_get_and_set_fmu_state: cs.can_get_and_set_fmu_state,
            can_serialize_fmu_state: cs.can_serialize_fmu_state,
            provides_directional_derivative: cs.provides_directional_derivatives,
        }),
        unit_definitions: root.unit_definitions,
        type_definitions: (!simple_types.is_empty()).then_some(TypeDefinitions { simple_types }),
        log_categories: root.log_categories,
        default_experiment: root.default_experiment,
        model_variables: ModelVariables { variables },
        model_structure: structure,
    })
}

#[cfg(test)]
mod tests;
