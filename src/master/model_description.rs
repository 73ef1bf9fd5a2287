//! `modelDescription.xml` (FMI 2.0) parsed with quick-xml + serde. These structs are also
//! the form an FMI 3.0 description is converted to (`model_description3`), so the loops of
//! the master read both versions alike.
//!
//! Only what a co-simulation master needs is typed; unknown elements and attributes are
//! ignored so that vendor extensions (annotations, tool-specific attributes) never break
//! loading. Boolean attributes accept `true`/`false` as the XSD prescribes.

use serde::Deserialize;

/// The root element `fmiModelDescription`.
#[derive(Debug, Clone, Deserialize)]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// The FMI 2.0 `guid`, or the FMI 3.0 `instantiationToken`.
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "@generationTool", default)]
    pub generation_tool: Option<String>,
    #[serde(rename = "@variableNamingConvention", default)]
    pub variable_naming_convention: Option<String>,
    #[serde(rename = "CoSimulation", default)]
    pub co_simulation: Option<CoSimulation>,
    #[serde(rename = "UnitDefinitions", default)]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", default)]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories", default)]
    pub log_categories: Option<LogCategories>,
    #[serde(rename = "DefaultExperiment", default)]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure", default)]
    pub model_structure: ModelStructure,
}

/// The `CoSimulation` element: capability flags of the CS interface.
#[derive(Debug, Clone, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions", default)]
    pub can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// A unit with its SI base-unit exponents and display units.
#[derive(Debug, Clone, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default)]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default)]
    pub display_units: Vec<DisplayUnit>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default)]
    pub kg: i32,
    #[serde(rename = "@m", default)]
    pub m: i32,
    #[serde(rename = "@s", default)]
    pub s: i32,
    #[serde(rename = "@A", default)]
    pub a: i32,
    #[serde(rename = "@K", default)]
    pub k: i32,
    #[serde(rename = "@mol", default)]
    pub mol: i32,
    #[serde(rename = "@cd", default)]
    pub cd: i32,
    #[serde(rename = "@rad", default)]
    pub rad: i32,
    #[serde(rename = "@factor", default = "one")]
    pub factor: f64,
    #[serde(rename = "@offset", default)]
    pub offset: f64,
}

/// `value_in_display_unit = factor * value + offset`.
#[derive(Debug, Clone, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@factor", default = "one")]
    pub factor: f64,
    #[serde(rename = "@offset", default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// A named type; exactly one of the type elements is present.
#[derive(Debug, Clone, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "Real", default)]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer", default)]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Enumeration", default)]
    pub enumeration: Option<EnumerationType>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@quantity", default)]
    pub quantity: Option<String>,
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumerationItem>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct EnumerationItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime", default)]
    pub start_time: Option<f64>,
    #[serde(rename = "@stopTime", default)]
    pub stop_time: Option<f64>,
    #[serde(rename = "@tolerance", default)]
    pub tolerance: Option<f64>,
    #[serde(rename = "@stepSize", default)]
    pub step_size: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// One `ScalarVariable`. The type element is kept as optional fields (rather than an enum
/// over `$value`) so that a trailing `Annotations` child does not confuse the parser.
#[derive(Debug, Clone, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@description", default)]
    pub description: Option<String>,
    #[serde(rename = "@causality", default)]
    pub causality: Causality,
    #[serde(rename = "@variability", default)]
    pub variability: Variability,
    #[serde(rename = "@initial", default)]
    pub initial: Option<Initial>,
    #[serde(rename = "Real", default)]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer", default)]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean", default)]
    pub boolean: Option<BooleanAttributes>,
    #[serde(rename = "String", default)]
    pub string: Option<StringAttributes>,
    #[serde(rename = "Enumeration", default)]
    pub enumeration: Option<IntegerAttributes>,
    /// An FMI 3.0 `Int64` variable (FMI 2.0 has no such type).
    #[serde(skip)]
    pub int64: Option<Int64Attributes>,
    /// Why this master cannot exchange the variable: an FMI 3.0 type it does not carry
    /// (`Float32`, `UInt8`, `Binary`, `Clock`, …) or an array. Such a variable has no
    /// [`ScalarVariable::variable_type`]; naming it as an input, parameter, recorded
    /// variable or connection end is refused with this text.
    #[serde(skip)]
    pub unsupported: Option<String>,
}

/// The FMI base type of a variable; decides which get/set function carries it. FMI 3.0's
/// Float64 is `Real`, its Int32 `Integer`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
    /// Carried by fmi2Get/SetInteger and fmi3Get/SetInt64; its values are 32-bit.
    Enumeration,
    /// FMI 3.0 only: carried by fmi3Get/SetInt64.
    Int64,
}

impl ScalarVariable {
    /// The variable's type, or `None` when the XML has no type element (malformed).
    pub fn variable_type(&self) -> Option<VariableType> {
        if self.real.is_some() {
            Some(VariableType::Real)
        } else if self.integer.is_some() {
            Some(VariableType::Integer)
        } else if self.boolean.is_some() {
            Some(VariableType::Boolean)
        } else if self.string.is_some() {
            Some(VariableType::String)
        } else if self.enumeration.is_some() {
            Some(VariableType::Enumeration)
        } else if self.int64.is_some() {
            Some(VariableType::Int64)
        } else {
            None
        }
    }

    /// The variable's type, or why it cannot be exchanged (named in the error).
    pub fn exchange_type(&self) -> Result<VariableType, crate::master::MasterError> {
        self.variable_type().ok_or_else(|| {
            crate::master::MasterError::InvalidArgument(format!(
                "variable {:?} is {}, which this master does not exchange",
                self.name,
                self.unsupported.as_deref().unwrap_or("untyped")
            ))
        })
    }

    /// The unit of a Real variable: its own, else that of its declared type.
    pub fn unit<'a>(&'a self, md: &'a ModelDescription) -> Option<&'a str> {
        let real = self.real.as_ref()?;
        if let Some(u) = real.unit.as_deref() {
            return Some(u);
        }
        let declared = real.declared_type.as_deref()?;
        md.type_definitions
            .as_ref()?
            .simple_types
            .iter()
            .find(|t| t.name == declared)?
            .real
            .as_ref()?
            .unit
            .as_deref()
    }

    /// The `start` attribute as text, whatever the type.
    pub fn start_text(&self) -> Option<String> {
        if let Some(r) = &self.real {
            return r.start.map(|v| v.to_string());
        }
        if let Some(i) = self.integer.as_ref().or(self.enumeration.as_ref()) {
            return i.start.map(|v| v.to_string());
        }
        if let Some(b) = &self.boolean {
            return b.start.map(|v| v.to_string());
        }
        if let Some(i) = &self.int64 {
            return i.start.map(|v| v.to_string());
        }
        self.string.as_ref().and_then(|s| s.start.clone())
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct RealAttributes {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default)]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default)]
    pub unit: Option<String>,
    #[serde(rename = "@displayUnit", default)]
    pub display_unit: Option<String>,
    #[serde(rename = "@min", default)]
    pub min: Option<f64>,
    #[serde(rename = "@max", default)]
    pub max: Option<f64>,
    #[serde(rename = "@nominal", default)]
    pub nominal: Option<f64>,
    #[serde(rename = "@start", default)]
    pub start: Option<f64>,
    #[serde(rename = "@derivative", default)]
    pub derivative: Option<u32>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct IntegerAttributes {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default)]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default)]
    pub min: Option<i32>,
    #[serde(rename = "@max", default)]
    pub max: Option<i32>,
    #[serde(rename = "@start", default)]
    pub start: Option<i32>,
}

/// The attributes of an FMI 3.0 `Int64` variable.
#[derive(Debug, Clone, Default)]
pub struct Int64Attributes {
    pub declared_type: Option<String>,
    pub quantity: Option<String>,
    pub min: Option<i64>,
    pub max: Option<i64>,
    pub start: Option<i64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct BooleanAttributes {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default)]
    pub start: Option<bool>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct StringAttributes {
    #[serde(rename = "@declaredType", default)]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default)]
    pub start: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default)]
    pub outputs: Option<UnknownList>,
    #[serde(rename = "Derivatives", default)]
    pub derivatives: Option<UnknownList>,
    #[serde(rename = "InitialUnknowns", default)]
    pub initial_unknowns: Option<UnknownList>,
}

#[derive(Debug, Clone, Default, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// An `Unknown`: `index` is 1-based into ModelVariables; `dependencies` likewise.
#[derive(Debug, Clone, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies", default)]
    pub dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", default)]
    pub dependencies_kind: Option<String>,
}

impl Unknown {
    /// `None` means "depends on all knowns" (attribute absent); `Some(vec![])` means none.
    pub fn dependency_indices(&self) -> Result<Option<Vec<usize>>, String> {
        match &self.dependencies {
            None => Ok(None),
            Some(text) => text
                .split_whitespace()
                .map(|t| {
                    t.parse::<usize>()
                        .map_err(|e| format!("bad dependency index {t:?}: {e}"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
        }
    }
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, quick_xml::DeError> {
        quick_xml::de::from_str(xml)
    }

    /// The variable with exactly this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
    }

    /// All variables of one causality, in document order.
    pub fn variables_with(&self, causality: Causality) -> impl Iterator<Item = &ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .filter(move |v| v.causality == causality)
    }

    /// The unit definition of this name.
    pub fn unit(&self, name: &str) -> Option<&Unit> {
        self.unit_definitions
            .as_ref()?
            .units
            .iter()
            .find(|u| u.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{abc}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="M" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" canSerializeFMUstate="false" providesDirectionalDerivative="true">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" displayUnit="deg"/></SimpleType>
    <SimpleType name="Mode"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll" description="everything"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2.5" stepSize="0.01"/>
  <VendorAnnotations><Tool name="x"><anything/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="load" valueReference="1" causality="input" variability="continuous">
      <Real unit="N" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="2" causality="output" initial="calculated">
      <Real declaredType="Angle"/>
      <Annotations><Tool name="y"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="3" causality="parameter" variability="fixed"><Integer start="4"/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="4" causality="output"><Boolean/></ScalarVariable>
    <ScalarVariable name="soil" valueReference="5" causality="parameter" variability="fixed"><String start="sand 100%"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="6" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2" dependencies="1" dependenciesKind="dependent"/><Unknown index="4"/></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies=""/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn parses_every_element_a_master_uses() {
        let md = ModelDescription::parse(XML).unwrap();
        assert_eq!(md.guid, "{abc}");
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "M");
        assert!(cs.can_get_and_set_fmu_state && !cs.can_serialize_fmu_state);
        assert!(cs.provides_directional_derivative && !cs.needs_execution_tool);
        assert_eq!(md.default_experiment.as_ref().unwrap().stop_time, Some(2.5));
        let vars = &md.model_variables.variables;
        assert_eq!(vars.len(), 6);
        assert_eq!(vars[0].causality, Causality::Input);
        assert_eq!(vars[0].real.as_ref().unwrap().start, Some(100.0));
        assert_eq!(vars[1].unit(&md), Some("rad"));
        assert_eq!(vars[1].initial, Some(Initial::Calculated));
        assert_eq!(vars[1].variability, Variability::Continuous);
        assert_eq!(vars[2].variable_type(), Some(VariableType::Integer));
        assert_eq!(vars[3].variable_type(), Some(VariableType::Boolean));
        assert_eq!(vars[4].start_text().as_deref(), Some("sand 100%"));
        assert_eq!(vars[5].variable_type(), Some(VariableType::Enumeration));
        assert_eq!(md.unit("rad").unwrap().display_units[0].name, "deg");
        assert_eq!(md.unit("N").unwrap().base_unit.as_ref().unwrap().s, -2);
        let outs = &md.model_structure.outputs.as_ref().unwrap().unknowns;
        assert_eq!(outs[0].dependency_indices().unwrap(), Some(vec![1]));
        assert_eq!(outs[1].dependency_indices().unwrap(), None);
        let init = &md
            .model_structure
            .initial_unknowns
            .as_ref()
            .unwrap()
            .unknowns;
        assert_eq!(init[0].dependency_indices().unwrap(), Some(vec![]));
        let items = &md.type_definitions.as_ref().unwrap().simple_types[1];
        assert_eq!(items.enumeration.as_ref().unwrap().items[1].value, 2);
        assert_eq!(
            md.log_categories.as_ref().unwrap().categories[0].name,
            "logAll"
        );
    }

    #[test]
    fn rejects_a_variable_without_value_reference() {
        let bad = XML.replace(r#"name="load" valueReference="1""#, r#"name="load""#);
        assert!(ModelDescription::parse(&bad).is_err());
    }
}
