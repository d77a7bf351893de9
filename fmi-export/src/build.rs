//! Build-time code generation (feature `build`): a model's `modelDescription.xml` becomes
//! Rust (a [`crate::Description`] constant with the variable table, value-reference
//! constants, GUID, model identifier and log categories), so the code cannot drift from the
//! XML. Call [`generate`] from the FMU crate's `build.rs`; nothing here knows any model.
#![forbid(unsafe_code)]

use crate::logger::Category;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One `<ScalarVariable>` as read from the XML.
#[derive(Clone, Debug)]
pub struct VariableSpec {
    pub name: String,
    pub vr: u32,
    pub causality: String,
    pub variability: String,
    pub unit: String,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: String,
}

/// What the layer needs of a model description, checked.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    pub guid: String,
    pub model_identifier: String,
    pub log_categories: Vec<String>,
    pub variables: Vec<VariableSpec>,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
    pub can_handle_variable_communication_step_size: bool,
}

const CAUSALITIES: [(&str, &str); 6] = [
    ("parameter", "Parameter"),
    ("calculatedParameter", "CalculatedParameter"),
    ("input", "Input"),
    ("output", "Output"),
    ("local", "Local"),
    ("independent", "Independent"),
];
const VARIABILITIES: [(&str, &str); 5] = [
    ("constant", "Constant"),
    ("fixed", "Fixed"),
    ("tunable", "Tunable"),
    ("discrete", "Discrete"),
    ("continuous", "Continuous"),
];

fn flag(node: roxmltree::Node, a: &str) -> bool {
    matches!(node.attribute(a), Some("true") | Some("1"))
}

fn number(name: &str, what: &str, s: Option<&str>) -> Result<Option<f64>, String> {
    s.map(|s| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("{name}: {what} = {s:?} is not a number"))
    })
    .transpose()
}

/// The Rust constant name for a variable name: `F_b` → `F_B`, `x1` → `X1`.
pub fn const_name(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.starts_with(|c: char| c.is_ascii_digit()) || s.is_empty() {
        s.insert(0, '_');
    }
    s
}

impl ModelDescription {
    /// Parses and checks the XML text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let doc =
            roxmltree::Document::parse(text).map_err(|e| format!("not well-formed XML: {e}"))?;
        let root = doc.root_element();
        let attr = |n: roxmltree::Node, a: &str| -> Result<String, String> {
            n.attribute(a)
                .map(str::to_string)
                .ok_or_else(|| format!("<{}> has no attribute {a}", n.tag_name().name()))
        };
        if root.attribute("fmiVersion") != Some("2.0") {
            return Err("fmiVersion must be \"2.0\"".into());
        }
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .ok_or("no <CoSimulation> element: the layer exports Co-Simulation FMUs")?;
        let log_categories: Vec<String> = root
            .descendants()
            .filter(|n| n.has_tag_name("Category"))
            .map(|n| attr(n, "name"))
            .collect::<Result<_, _>>()?;
        for c in Category::NAMES {
            if !log_categories.iter().any(|d| d == c) {
                return Err(format!(
                    "<LogCategories> must declare the category {c:?}: the layer logs in {}",
                    Category::NAMES.join(", ")
                ));
            }
        }
        let mut variables = Vec::new();
        for (index, sv) in root
            .descendants()
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .enumerate()
        {
            let name = attr(sv, "name")?;
            let vr: u32 = attr(sv, "valueReference")?
                .parse()
                .map_err(|_| format!("{name}: valueReference is not an unsigned integer"))?;
            if vr as usize != index {
                return Err(format!(
                    "{name}: valueReference {vr}: value references must be 0, 1, 2, ... in \
                     document order (expected {index}), so that they index the variable table"
                ));
            }
            let real = sv
                .children()
                .find(|n| n.has_tag_name("Real"))
                .ok_or_else(|| format!("{name}: only Real variables are supported"))?;
            let causality = sv.attribute("causality").unwrap_or("local").to_string();
            let variability = sv
                .attribute("variability")
                .unwrap_or("continuous")
                .to_string();
            if !CAUSALITIES.iter().any(|(c, _)| *c == causality) {
                return Err(format!("{name}: causality {causality:?} is not FMI 2.0's"));
            }
            if !VARIABILITIES.iter().any(|(v, _)| *v == variability) {
                return Err(format!(
                    "{name}: variability {variability:?} is not FMI 2.0's"
                ));
            }
            let v = VariableSpec {
                start: number(&name, "start", real.attribute("start"))?,
                min: number(&name, "min", real.attribute("min"))?,
                max: number(&name, "max", real.attribute("max"))?,
                unit: real.attribute("unit").unwrap_or("").to_string(),
                description: sv.attribute("description").unwrap_or("").to_string(),
                name,
                vr,
                causality,
                variability,
            };
            if let (Some(lo), Some(hi)) = (v.min, v.max) {
                if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
                    return Err(format!("{}: min = {lo} > max = {hi}", v.name));
                }
            }
            if matches!(v.causality.as_str(), "parameter" | "input") {
                let start = v.start.ok_or_else(|| {
                    format!(
                        "{} {}: a parameter or input needs a start value",
                        v.causality, v.name
                    )
                })?;
                if v.min.is_some_and(|m| start < m) || v.max.is_some_and(|m| start > m) {
                    return Err(format!("{}: start = {start} is outside [min, max]", v.name));
                }
            }
            variables.push(v);
        }
        let mut names: Vec<String> = variables.iter().map(|v| const_name(&v.name)).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!(
                "two variables have the constant name {}: names must differ by more than case \
                 and punctuation",
                w[0]
            ));
        }
        Ok(ModelDescription {
            guid: attr(root, "guid")?,
            model_identifier: attr(cs, "modelIdentifier")?,
            log_categories,
            variables,
            can_interpolate_inputs: flag(cs, "canInterpolateInputs"),
            max_output_derivative_order: cs
                .attribute("maxOutputDerivativeOrder")
                .map(|s| {
                    s.parse()
                        .map_err(|_| "maxOutputDerivativeOrder is not a number")
                })
                .transpose()?
                .unwrap_or(0),
            can_get_and_set_fmu_state: flag(cs, "canGetAndSetFMUstate"),
            can_serialize_fmu_state: flag(cs, "canSerializeFMUstate"),
            provides_directional_derivative: flag(cs, "providesDirectionalDerivative"),
            can_handle_variable_communication_step_size: flag(
                cs,
                "canHandleVariableCommunicationStepSize",
            ),
        })
    }

    /// The Rust source: `GUID`, `MODEL_IDENTIFIER`, `LOG_CATEGORIES`, `VARIABLES`, `mod vr`
    /// (one `u32` constant per variable) and `DESCRIPTION`.
    pub fn rust(&self) -> String {
        let mut o = String::new();
        let w = &mut o;
        let opt = |x: Option<f64>| x.map_or("None".to_string(), |v| format!("Some({v:?})"));
        let variant = |table: &[(&str, &'static str)], s: &str| {
            table.iter().find(|(k, _)| *k == s).map_or("", |(_, v)| *v)
        };
        writeln!(
            w,
            "// Generated by fmi_export::build from modelDescription.xml. Do not edit."
        )
        .ok();
        writeln!(w, "pub const GUID: &str = {:?};", self.guid).ok();
        writeln!(
            w,
            "pub const MODEL_IDENTIFIER: &str = {:?};",
            self.model_identifier
        )
        .ok();
        writeln!(
            w,
            "pub const LOG_CATEGORIES: [&str; {}] = {:?};",
            self.log_categories.len(),
            self.log_categories
        )
        .ok();
        writeln!(w, "/// Value references, by variable name.").ok();
        writeln!(w, "#[allow(dead_code)]\npub mod vr {{").ok();
        for v in &self.variables {
            writeln!(
                w,
                "    /// `{}`: {}",
                v.name,
                v.description.replace('\n', " ")
            )
            .ok();
            writeln!(w, "    pub const {}: u32 = {};", const_name(&v.name), v.vr).ok();
        }
        writeln!(w, "}}").ok();
        writeln!(
            w,
            "pub const VARIABLES: [::fmi_export::Variable; {}] = [",
            self.variables.len()
        )
        .ok();
        for v in &self.variables {
            writeln!(
                w,
                "    ::fmi_export::Variable {{ name: {:?}, vr: {}, causality: ::fmi_export::Causality::{}, \
                 variability: ::fmi_export::Variability::{}, unit: {:?}, start: {}, min: {}, max: {} }},",
                v.name,
                v.vr,
                variant(&CAUSALITIES, &v.causality),
                variant(&VARIABILITIES, &v.variability),
                v.unit,
                opt(v.start),
                opt(v.min),
                opt(v.max)
            )
            .ok();
        }
        writeln!(w, "];").ok();
        writeln!(
            w,
            "pub const SET_RULES: [::fmi_export::SetRule; {}] = ::fmi_export::SetRule::table(&VARIABLES);",
            self.variables.len()
        )
        .ok();
        writeln!(
            w,
            "pub const DESCRIPTION: &::fmi_export::Description = &::fmi_export::Description {{\n    \
             guid: GUID,\n    model_identifier: MODEL_IDENTIFIER,\n    log_categories: &LOG_CATEGORIES,\n    \
             variables: &VARIABLES,\n    set_rules: &SET_RULES,\n    capabilities: ::fmi_export::Capabilities {{\n        \
             can_interpolate_inputs: {},\n        max_output_derivative_order: {},\n        \
             can_get_and_set_fmu_state: {},\n        can_serialize_fmu_state: {},\n        \
             provides_directional_derivative: {},\n        \
             can_handle_variable_communication_step_size: {},\n    }},\n}};",
            self.can_interpolate_inputs,
            self.max_output_derivative_order,
            self.can_get_and_set_fmu_state,
            self.can_serialize_fmu_state,
            self.provides_directional_derivative,
            self.can_handle_variable_communication_step_size
        )
        .ok();
        o
    }
}

/// From a build script: reads `xml` (relative to the crate's manifest directory), writes its
/// Rust form to `$OUT_DIR/<out>`, asks Cargo to rerun when the XML changes, and returns the
/// description for any model-specific generation the build script adds.
pub fn generate(xml: impl AsRef<Path>, out: &str) -> Result<ModelDescription, String> {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").ok_or("CARGO_MANIFEST_DIR is not set")?;
    let path = PathBuf::from(manifest).join(xml);
    println!("cargo:rerun-if-changed={}", path.display());
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let md = ModelDescription::parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = std::env::var_os("OUT_DIR").ok_or("OUT_DIR is not set")?;
    let dest = PathBuf::from(dir).join(out);
    std::fs::write(&dest, md.rust())
        .map_err(|e| format!("cannot write {}: {e}", dest.display()))?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::const_name;

    #[test]
    fn constant_names_are_rust_identifiers() {
        for (name, want) in [
            ("a_se", "A_SE"),
            ("der(x.y)", "DER_X_Y_"),
            ("F_total", "F_TOTAL"),
            // An identifier cannot start with a digit, nor be empty.
            ("2nd", "_2ND"),
            ("9", "_9"),
            ("", "_"),
            ("x2", "X2"),
            ("é", "_"),
        ] {
            assert_eq!(const_name(name), want, "{name:?}");
        }
    }
}
