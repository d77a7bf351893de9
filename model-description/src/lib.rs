//! FMI model descriptions (`modelDescription.xml`), FMI 2.0 and FMI 3.0, as one set of types
//! with one parser ([`ModelDescription::parse`], roxmltree) and one writer
//! ([`ModelDescription::to_xml`]). The project's export layer generates its code from it at
//! build time and writes the FMI 3.0 description from the FMI 2.0 source; the optimiser's
//! importer and the test masters read FMUs with it.
//!
//! The types are version-neutral: variables are indexed by their position in
//! `<ModelVariables>` (0-based; FMI 2.0's 1-based indices and FMI 3.0's value references in
//! `<ModelStructure>` and `derivative` are turned into positions on reading and back on
//! writing), FMI 3.0's `Float64` is [`Type::Float64`] and FMI 2.0's `Real` is the same, and an
//! interface's capability flags are one struct whose fields name the attribute in both
//! versions. What the types do not hold (type definitions, annotations, terminals, vendor
//! elements and attributes) is skipped on reading, so every valid description loads.
//!
//! ```
//! use model_description::{Causality, ModelDescription, Version};
//! let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
//!   <CoSimulation modelIdentifier="m"/>
//!   <ModelVariables><ScalarVariable name="u" valueReference="7" causality="input">
//!     <Real start="0"/></ScalarVariable></ModelVariables></fmiModelDescription>"#;
//! let md = ModelDescription::parse(xml)?;
//! assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, "m");
//! assert_eq!(md.variables[0].causality, Causality::Input);
//! let fmi3 = md.converted(Version::Fmi3).to_xml(); // `<Float64 name="u" ...>`, `time` added
//! assert!(fmi3.contains(r#"instantiationToken="{g}""#));
//! # Ok::<(), model_description::Error>(())
//! ```
//!
//! Why not the `fmi-schema` crate: its FMI 2.0 `<Real>` has no `unit`, `min`, `max` or
//! `nominal` (they are dropped on reading and cannot be written), its `<ScalarVariable>`
//! refuses valid attributes such as `canHandleMultipleSetPerTimeInstant`, and it reads an
//! absent `dependencies` (depends on every known) as an empty one (depends on none).
#![forbid(unsafe_code)]

mod parse;
mod write;

pub use parse::Error;

/// The FMI version of a description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// `fmiVersion="2.0"`.
    Fmi2,
    /// `fmiVersion="3.0"` (and 3.x).
    Fmi3,
}

impl Version {
    pub fn as_str(self) -> &'static str {
        match self {
            Version::Fmi2 => "2.0",
            Version::Fmi3 => "3.0",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    /// FMI 3.0 only.
    StructuralParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    fn parse(s: &str, version: Version) -> Option<Self> {
        Some(match s {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "structuralParameter" if version == Version::Fmi3 => Causality::StructuralParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "exact" => Initial::Exact,
            "approx" => Initial::Approx,
            "calculated" => Initial::Calculated,
            _ => return None,
        })
    }
}

/// A variable's type: FMI 2.0's element inside `<ScalarVariable>`, FMI 3.0's element name.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum Type {
    /// FMI 2.0 `Real`, FMI 3.0 `Float64`.
    #[default]
    Float64,
    /// FMI 3.0 `Float32`.
    Float32,
    /// FMI 2.0 `Integer`, FMI 3.0 `Int32`.
    Int32,
    Boolean,
    String,
    Enumeration,
    /// Any other FMI 3.0 type (`Int8`, `UInt64`, `Binary`, `Clock`, ...), by its element name.
    Other(std::string::String),
}

impl Type {
    /// A floating-point variable (FMI 2.0's Real).
    pub fn is_float(&self) -> bool {
        matches!(self, Type::Float64 | Type::Float32)
    }
}

/// One model variable.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    pub ty: Type,
    pub declared_type: Option<String>,
    pub quantity: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    /// A floating-point variable's start value.
    pub start: Option<f64>,
    /// A non-floating-point variable's start value, as written.
    pub start_text: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    pub unbounded: Option<bool>,
    /// For a state derivative: the position (in [`ModelDescription::variables`]) of the state.
    pub derivative: Option<usize>,
    pub reinit: Option<bool>,
}

/// One entry of `<ModelStructure>` (FMI 2.0 `<Unknown>`, FMI 3.0 `<Output>`, ...).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Unknown {
    /// Position of the unknown in [`ModelDescription::variables`].
    pub index: usize,
    /// Positions of the knowns it depends on; `None` when the description lists none, which
    /// means it may depend on every known.
    pub dependencies: Option<Vec<usize>>,
    /// `dependenciesKind`, one per dependency (`dependent`, `constant`, `fixed`, ...).
    pub dependencies_kind: Option<Vec<String>>,
}

#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct ModelStructure {
    pub outputs: Vec<Unknown>,
    /// The state derivatives (FMI 2.0 `<Derivatives>`, FMI 3.0 `<ContinuousStateDerivative>`),
    /// in the order of the state vector.
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// The `<ModelExchange>` or `<CoSimulation>` element: its model identifier and capability
/// flags (each field documents where it exists; an absent flag reads as its default, false).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Interface {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    /// FMI 2.0 only.
    pub can_not_use_memory_management_functions: bool,
    /// FMI 2.0 `canGetAndSetFMUstate`, FMI 3.0 `canGetAndSetFMUState`.
    pub can_get_and_set_fmu_state: bool,
    /// FMI 2.0 `canSerializeFMUstate`, FMI 3.0 `canSerializeFMUState`.
    pub can_serialize_fmu_state: bool,
    /// FMI 2.0 `providesDirectionalDerivative`, FMI 3.0 `providesDirectionalDerivatives`.
    pub provides_directional_derivative: bool,
    /// FMI 3.0 only.
    pub provides_adjoint_derivatives: bool,
    /// Model Exchange, FMI 2.0 `completedIntegratorStepNotNeeded`; FMI 3.0 writes its
    /// negation, `needsCompletedIntegratorStep`.
    pub completed_integrator_step_not_needed: bool,
    /// FMI 3.0 (Model Exchange, and Co-Simulation with event mode).
    pub provides_evaluate_discrete_states: bool,
    /// Co-Simulation.
    pub can_handle_variable_communication_step_size: bool,
    /// Co-Simulation, FMI 2.0 only.
    pub can_interpolate_inputs: bool,
    /// Co-Simulation.
    pub max_output_derivative_order: u32,
    /// Co-Simulation, FMI 2.0 only.
    pub can_run_asynchronuously: bool,
    /// Co-Simulation, FMI 3.0 only.
    pub provides_intermediate_update: bool,
    /// Co-Simulation, FMI 3.0 only.
    pub might_return_early_from_do_step: bool,
    /// Co-Simulation, FMI 3.0 only.
    pub can_return_early_after_intermediate_update: bool,
    /// Co-Simulation, FMI 3.0 only.
    pub has_event_mode: bool,
    /// Co-Simulation, FMI 3.0 only (s).
    pub fixed_internal_step_size: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Unit {
    pub name: String,
    /// `<BaseUnit>`'s attributes (`kg`, `m`, `s`, ..., `factor`, `offset`), as written; `None`
    /// without a `<BaseUnit>`.
    pub base_unit: Option<Vec<(String, String)>>,
}

#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Category {
    pub name: String,
    pub description: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// A model description, FMI 2.0 or 3.0.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: Version,
    pub model_name: String,
    /// FMI 2.0 `guid`, FMI 3.0 `instantiationToken`.
    pub guid: String,
    pub description: Option<String>,
    pub author: Option<String>,
    pub version: Option<String>,
    pub copyright: Option<String>,
    pub license: Option<String>,
    pub generation_tool: Option<String>,
    pub generation_date_and_time: Option<String>,
    pub variable_naming_convention: Option<String>,
    /// FMI 2.0 `numberOfEventIndicators`.
    pub number_of_event_indicators: Option<u32>,
    pub model_exchange: Option<Interface>,
    pub co_simulation: Option<Interface>,
    pub units: Vec<Unit>,
    pub log_categories: Vec<Category>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<Variable>,
    pub model_structure: ModelStructure,
}

impl ModelDescription {
    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The position of the variable with value reference `vr`.
    pub fn index_of_vr(&self, vr: u32) -> Option<usize> {
        self.variables.iter().position(|v| v.value_reference == vr)
    }

    /// The continuous states, in the order of the state vector: the variables whose
    /// derivatives `<ModelStructure>` lists.
    pub fn states(&self) -> Vec<usize> {
        self.model_structure
            .derivatives
            .iter()
            .filter_map(|d| self.variables[d.index].derivative)
            .collect()
    }

    /// The description as the other FMI version would state it: the same variables, value
    /// references and structure; the interfaces' flags that the other version lacks dropped
    /// (FMI 2.0's `canInterpolateInputs`, `canRunAsynchronuously`,
    /// `canNotUseMemoryManagementFunctions`; FMI 3.0's adjoint derivatives, intermediate
    /// update, early return, event mode). FMI 3.0 requires an independent variable: when the
    /// description has none, `time` is added with the next free value reference.
    pub fn converted(&self, to: Version) -> ModelDescription {
        let mut md = self.clone();
        md.fmi_version = to;
        for i in [&mut md.model_exchange, &mut md.co_simulation]
            .into_iter()
            .flatten()
        {
            match to {
                Version::Fmi3 => {
                    i.can_interpolate_inputs = false;
                    i.can_run_asynchronuously = false;
                    i.can_not_use_memory_management_functions = false;
                }
                Version::Fmi2 => {
                    i.provides_adjoint_derivatives = false;
                    i.provides_intermediate_update = false;
                    i.might_return_early_from_do_step = false;
                    i.can_return_early_after_intermediate_update = false;
                    i.has_event_mode = false;
                    i.provides_evaluate_discrete_states = false;
                    i.fixed_internal_step_size = None;
                }
            }
        }
        match to {
            Version::Fmi3 => {
                md.number_of_event_indicators = None;
                if !md
                    .variables
                    .iter()
                    .any(|v| v.causality == Causality::Independent)
                {
                    let vr = md
                        .variables
                        .iter()
                        .map(|v| v.value_reference + 1)
                        .max()
                        .unwrap_or(0);
                    md.variables.push(Variable {
                        name: "time".into(),
                        value_reference: vr,
                        description: Some("simulation time".into()),
                        causality: Causality::Independent,
                        variability: Variability::Continuous,
                        unit: md.units.iter().any(|u| u.name == "s").then(|| "s".into()),
                        ..Variable::default()
                    });
                }
            }
            Version::Fmi2 => {
                if md.number_of_event_indicators.is_none() && md.model_exchange.is_some() {
                    md.number_of_event_indicators = Some(0);
                }
            }
        }
        md
    }
}

#[cfg(test)]
mod tests;
