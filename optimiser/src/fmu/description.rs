//! The parts of an FMI 2.0 or FMI 3.0 `modelDescription.xml` the optimiser needs, as it
//! uses them: read by the project's one model-description parser (the `model-description`
//! crate, which the export layer and the test masters use too) and reduced here to the
//! optimiser's view: the Co-Simulation interface (a description without one is refused, naming
//! what it offers instead), the scalar floating-point variables as its Real ones, the output
//! dependencies. What it does not need is ignored, so any valid description loads.

use super::FmuError;
use model_description as md;
pub use model_description::Version;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: String,
    /// Only Real variables can be optimised or observed.
    pub is_real: bool,
    pub start: Option<f64>,
    pub unit: Option<String>,
    /// What the variable is, in the FMU's words.
    pub description: Option<String>,
}

#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub guid: String,
    pub model_name: String,
    pub model_identifier: String,
    pub can_interpolate_inputs: bool,
    pub can_handle_variable_step: bool,
    pub variables: Vec<Variable>,
    /// `<ModelStructure><Outputs>`: for each output listed (its index in `variables`), the
    /// indices of the variables it depends on, `None` when the description gives no
    /// `dependencies` (then, as FMI 2.0 says, it may depend on all of them).
    pub output_dependencies: Vec<(usize, Option<Vec<usize>>)>,
    /// For a system, its components' names (its variables are `component.variable`); empty
    /// for one FMU.
    pub components: Vec<String>,
}

/// Whether `id` names a file in its own folder and nothing else: the binary loaded is
/// `binaries/<platform>/<modelIdentifier>.so`, so a `/`, `\\`, `..`, NUL or a drive or root
/// would load a library from elsewhere. (FMI 2.0 asks for a C identifier; only what could
/// leave the folder is refused.)
pub fn plain_file_name(id: &str) -> bool {
    use std::path::{Component, Path};
    let mut parts = Path::new(id).components();
    !id.is_empty()
        && !id.contains(['/', '\\', '\0'])
        && !id.contains("..")
        && matches!(parts.next(), Some(Component::Normal(_)))
        && parts.next().is_none()
}

/// A description without `<CoSimulation>`: refused, saying what it offers.
fn not_co_simulation(d: &md::ModelDescription) -> FmuError {
    FmuError::NotCoSimulation(match &d.model_exchange {
        Some(me) => format!(
            "it offers only Model Exchange (<ModelExchange modelIdentifier=\"{}\">)",
            me.model_identifier
        ),
        None => "it offers no Co-Simulation interface".into(),
    })
}

impl ModelDescription {
    /// Reads an FMI 2.0 or FMI 3.0 description; also returns which it is.
    pub fn parse_any(xml: &str) -> Result<(Version, Self), FmuError> {
        let d = md::ModelDescription::parse(xml).map_err(|e| match e {
            md::Error::FmiVersion(v) => FmuError::FmiVersion(v),
            e => FmuError::ModelDescription(e.to_string()),
        })?;
        let cs = d
            .co_simulation
            .as_ref()
            .ok_or_else(|| not_co_simulation(&d))?;
        if !plain_file_name(&cs.model_identifier) {
            return Err(FmuError::ModelIdentifier(cs.model_identifier.clone()));
        }
        let variables = d
            .variables
            .iter()
            .map(|v| {
                // FMI 3.0's Float32 would need fmi3GetFloat32: only Float64 (FMI 2.0's Real).
                let is_real = v.ty == md::Type::Float64;
                Variable {
                    name: v.name.clone(),
                    vr: v.value_reference,
                    causality: match v.causality {
                        md::Causality::Parameter => Causality::Parameter,
                        md::Causality::CalculatedParameter => Causality::CalculatedParameter,
                        md::Causality::Input => Causality::Input,
                        md::Causality::Output => Causality::Output,
                        md::Causality::Independent => Causality::Independent,
                        // A structural parameter is neither a study parameter nor an input.
                        md::Causality::StructuralParameter | md::Causality::Local => {
                            Causality::Local
                        }
                    },
                    variability: v.variability.as_str().to_string(),
                    is_real,
                    start: if is_real { v.start } else { None },
                    unit: v.unit.clone(),
                    description: v.description.clone(),
                }
            })
            .collect();
        let output_dependencies = d
            .model_structure
            .outputs
            .iter()
            .map(|u| (u.index, u.dependencies.clone()))
            .collect();
        Ok((
            d.fmi_version,
            ModelDescription {
                guid: d.guid.clone(),
                model_name: d.model_name.clone(),
                model_identifier: cs.model_identifier.clone(),
                // FMI 3.0 Co-Simulation has no input derivatives: the flag is FMI 2.0's.
                can_interpolate_inputs: d.fmi_version == Version::Fmi2 && cs.can_interpolate_inputs,
                can_handle_variable_step: cs.can_handle_variable_communication_step_size,
                variables,
                output_dependencies,
                components: vec![],
            },
        ))
    }

    /// Reads an FMI 2.0 or FMI 3.0 description.
    pub fn parse(xml: &str) -> Result<Self, FmuError> {
        Ok(ModelDescription::parse_any(xml)?.1)
    }

    /// The inputs (indices in `variables`) that the variable at `output` depends on directly:
    /// those its `<ModelStructure>` entry lists, all of them when it lists no dependencies or
    /// the output is not listed (what FMI 2.0 lets a master assume), none for a variable that
    /// is not an output.
    pub fn direct_inputs(&self, output: usize) -> Vec<usize> {
        if self.variables.get(output).map(|v| v.causality) != Some(Causality::Output) {
            return vec![];
        }
        let is_input = |i: &usize| {
            self.variables
                .get(*i)
                .is_some_and(|v| v.causality == Causality::Input)
        };
        match self.output_dependencies.iter().find(|(o, _)| *o == output) {
            Some((_, Some(on))) => on.iter().copied().filter(is_input).collect(),
            _ => (0..self.variables.len()).filter(is_input).collect(),
        }
    }

    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    fn names(&self, causality: Causality) -> String {
        let names: Vec<&str> = self
            .variables
            .iter()
            .filter(|v| v.causality == causality && v.is_real)
            .map(|v| v.name.as_str())
            .collect();
        if names.is_empty() {
            "none".into()
        } else {
            names.join(", ")
        }
    }

    /// The error for a name that is not a `kind`; for a system, with what is wrong with a
    /// `component.variable` name: an unknown component, or a plain name.
    fn no_such(&self, kind: &'static str, name: &str, causality: Causality) -> FmuError {
        let mut available = self.names(causality);
        if !self.components.is_empty() {
            match name.split_once('.') {
                Some((c, _)) if !self.components.iter().any(|k| k == c) => {
                    available += &format!(
                        "; there is no component \"{c}\", the components are {}",
                        self.components.join(", ")
                    )
                }
                None => {
                    let like: Vec<&str> = self
                        .variables
                        .iter()
                        .filter(|v| v.name.split_once('.').is_some_and(|(_, n)| n == name))
                        .map(|v| v.name.as_str())
                        .collect();
                    available += "; a system's variables are named component.variable";
                    if !like.is_empty() {
                        available += &format!(", e.g. {}", like.join(" or "));
                    }
                }
                _ => {}
            }
        }
        FmuError::NoSuchVariable {
            kind,
            name: name.into(),
            model: self.model_name.clone(),
            available,
        }
    }

    /// A Real parameter that can be set before initialisation.
    pub fn parameter(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality == Causality::Parameter => Ok(v),
            _ => Err(self.no_such("Real parameter", name, Causality::Parameter)),
        }
    }

    /// A Real output (or any Real variable the FMU computes) to observe.
    pub fn output(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality != Causality::Input => Ok(v),
            _ => Err(self.no_such("Real output", name, Causality::Output)),
        }
    }

    /// A Real input.
    pub fn input(&self, name: &str) -> Result<&Variable, FmuError> {
        match self.variable(name) {
            Some(v) if v.is_real && v.causality == Causality::Input => Ok(v),
            _ => Err(self.no_such("Real input", name, Causality::Input)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{plain_file_name, ModelDescription, Version};

    #[test]
    fn direct_feedthrough_is_read_from_the_model_structure() {
        let var = |name: &str, causality: &str| {
            format!("<ScalarVariable name=\"{name}\" valueReference=\"0\" causality=\"{causality}\"><Real/></ScalarVariable>")
        };
        let xml = format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\
             <CoSimulation modelIdentifier=\"m\"/><ModelVariables>{}{}{}{}{}</ModelVariables>\
             <ModelStructure><Outputs><Unknown index=\"3\" dependencies=\"2\"/>\
             <Unknown index=\"4\" dependencies=\"\"/><Unknown index=\"5\"/></Outputs></ModelStructure>\
             </fmiModelDescription>",
            var("u", "input"),
            var("w", "input"),
            var("y", "output"),
            var("z", "output"),
            var("q", "output"),
        );
        let md = ModelDescription::parse(&xml).unwrap();
        assert_eq!(md.direct_inputs(2), vec![1], "y on w only");
        assert_eq!(md.direct_inputs(3), Vec::<usize>::new(), "z on no input");
        assert_eq!(
            md.direct_inputs(4),
            vec![0, 1],
            "q lists none: on every input"
        );
        assert_eq!(
            md.direct_inputs(0),
            Vec::<usize>::new(),
            "an input is no output"
        );
        let bad = xml.replace("dependencies=\"2\"", "dependencies=\"9\"");
        let e = ModelDescription::parse(&bad).unwrap_err().to_string();
        assert!(
            e.contains("a dependency 9 is not the index of a variable (1 to 5)"),
            "{e}"
        );
    }

    #[test]
    fn only_a_plain_file_name_is_a_model_identifier() {
        for ok in ["seat", "Seat_2", "a.b", "my-model"] {
            assert!(plain_file_name(ok), "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../evil",
            "../../../tmp/x/evil",
            "a/b",
            "/abs",
            "a\\b",
            "C:\\x",
            "a..b",
            "nul\0byte",
            "./seat",
        ] {
            assert!(!plain_file_name(bad), "{bad:?}");
        }
    }

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m3" instantiationToken="{tok}">
  <CoSimulation modelIdentifier="m3" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="k" valueReference="7" causality="parameter" variability="tunable" start="2.5" unit="N/m"/>
    <Float64 name="u" valueReference="3" causality="input" start="0"/>
    <Int32 name="n" valueReference="4" causality="parameter" variability="fixed" start="2"/>
    <Float64 name="arr" valueReference="5" causality="output"><Dimension start="2"/></Float64>
    <Float64 name="y" valueReference="9" causality="output" description="the output"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="9" dependencies="3"/><Output valueReference="5"/></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn float64_scalars_are_the_real_variables_and_dependencies_are_value_references() {
        let (v, md) = ModelDescription::parse_any(XML).unwrap();
        assert_eq!(v, Version::Fmi3);
        assert_eq!(md.guid, "{tok}");
        assert_eq!(md.model_identifier, "m3");
        assert!(md.can_handle_variable_step && !md.can_interpolate_inputs);
        let k = md.parameter("k").unwrap();
        assert_eq!(
            (k.vr, k.start, k.unit.as_deref()),
            (7, Some(2.5), Some("N/m"))
        );
        assert!(md.parameter("n").is_err(), "an Int32 is not Real");
        assert_eq!(md.input("u").unwrap().vr, 3);
        assert_eq!(md.direct_inputs(5), vec![2], "y depends on u");
        assert_eq!(
            md.variable("y").unwrap().description.as_deref(),
            Some("the output")
        );
    }

    #[test]
    fn model_exchange_only_and_bad_structure_are_refused_by_name() {
        let me = XML.replace(
            r#"<CoSimulation modelIdentifier="m3" canHandleVariableCommunicationStepSize="true"/>"#,
            r#"<ModelExchange modelIdentifier="m3"/>"#,
        );
        let e = ModelDescription::parse_any(&me).unwrap_err().to_string();
        assert!(e.contains("only Model Exchange"), "{e}");
        let bad = XML.replace(r#"dependencies="3""#, r#"dependencies="42""#);
        let e = ModelDescription::parse_any(&bad).unwrap_err().to_string();
        assert!(
            e.contains("a dependency 42 is not the value reference"),
            "{e}"
        );
        let v4 = XML.replace(r#"fmiVersion="3.0""#, r#"fmiVersion="4.0""#);
        let e = ModelDescription::parse_any(&v4).unwrap_err().to_string();
        assert!(e.contains("fmiVersion=\"4.0\""), "{e}");
    }
}
