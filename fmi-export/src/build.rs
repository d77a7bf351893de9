//! Build-time code generation (feature `build`): a model's `modelDescription.xml` becomes
//! Rust (a [`crate::Description`] constant with the variable table, value-reference
//! constants, GUID, model identifier and log categories), so the code cannot drift from the
//! XML. Call [`generate`] from the FMU crate's `build.rs`; nothing here knows any model.
#![forbid(unsafe_code)]

use crate::logger::Category;
use std::fmt::Write;
use std::path::{Path, PathBuf};

pub use model_description::ModelDescription;
use model_description::{Causality, Type, Variability, Version};

fn causality_variant(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "Parameter",
        Causality::CalculatedParameter => "CalculatedParameter",
        Causality::Input => "Input",
        Causality::Output => "Output",
        Causality::Local | Causality::StructuralParameter => "Local",
        Causality::Independent => "Independent",
    }
}

fn variability_variant(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "Constant",
        Variability::Fixed => "Fixed",
        Variability::Tunable => "Tunable",
        Variability::Discrete => "Discrete",
        Variability::Continuous => "Continuous",
    }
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

/// Parses the XML text with the model-description crate and checks it is one the layer can
/// serve: FMI 2.0, a `<CoSimulation>` element (a `<ModelExchange>` beside it is optional), the
/// layer's log categories, Real variables only with value references 0, 1, 2, ... in document
/// order, a start value within `[min, max]` for every parameter and input, and constant names
/// that differ.
pub fn parse(text: &str) -> Result<ModelDescription, String> {
    let md = ModelDescription::parse(text).map_err(|e| e.to_string())?;
    if md.fmi_version != Version::Fmi2 {
        return Err(format!(
            "fmiVersion must be \"2.0\" (the source; the FMI 3.0 description is written from it), not \"{}\"",
            md.fmi_version.as_str()
        ));
    }
    let cs = md
        .co_simulation
        .as_ref()
        .ok_or("no <CoSimulation> element: the layer exports Co-Simulation FMUs")?;
    if let Some(me) = &md.model_exchange {
        if me.model_identifier != cs.model_identifier {
            return Err(format!(
                "<ModelExchange modelIdentifier=\"{}\"> differs from <CoSimulation modelIdentifier=\"{}\">: the layer builds one binary for both",
                me.model_identifier, cs.model_identifier
            ));
        }
        if md.number_of_event_indicators.unwrap_or(0) != 0 {
            return Err(
                "numberOfEventIndicators must be 0: the layer's Model Exchange has no events"
                    .into(),
            );
        }
    }
    for c in Category::NAMES {
        if !md.log_categories.iter().any(|d| d.name == c) {
            return Err(format!(
                "<LogCategories> must declare the category {c:?}: the layer logs in {}",
                Category::NAMES.join(", ")
            ));
        }
    }
    for (index, v) in md.variables.iter().enumerate() {
        let name = &v.name;
        if v.value_reference as usize != index {
            return Err(format!(
                "{name}: valueReference {}: value references must be 0, 1, 2, ... in \
                 document order (expected {index}), so that they index the variable table",
                v.value_reference
            ));
        }
        if v.ty != Type::Float64 {
            return Err(format!("{name}: only Real variables are supported"));
        }
        if matches!(v.causality, Causality::StructuralParameter) {
            return Err(format!(
                "{name}: causality structuralParameter is not FMI 2.0's"
            ));
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
                return Err(format!("{name}: min = {lo} > max = {hi}"));
            }
        }
        if matches!(v.causality, Causality::Parameter | Causality::Input) {
            let start = v.start.ok_or_else(|| {
                format!(
                    "{} {name}: a parameter or input needs a start value",
                    v.causality.as_str()
                )
            })?;
            if v.min.is_some_and(|m| start < m) || v.max.is_some_and(|m| start > m) {
                return Err(format!("{name}: start = {start} is outside [min, max]"));
            }
        }
    }
    if md.model_exchange.is_some() {
        for d in &md.model_structure.derivatives {
            let v = &md.variables[d.index];
            if v.causality == Causality::Input || v.variability != Variability::Continuous {
                return Err(format!(
                    "{}: a derivative must be continuous and not an input",
                    v.name
                ));
            }
        }
    }
    let mut names: Vec<String> = md.variables.iter().map(|v| const_name(&v.name)).collect();
    names.sort();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!(
            "two variables have the constant name {}: names must differ by more than case \
             and punctuation",
            w[0]
        ));
    }
    Ok(md)
}

/// The FMI 3.0 description of the same FMU (written into the FMI 3.0 archive): the same
/// variables and value references, `time` added as the independent variable, and the FMI 3.0
/// flags of what the layer does: adjoint derivatives wherever directional ones are given, no
/// intermediate update, no early return, no event mode (a master needs none of them for a
/// model without events).
pub fn fmi3(md: &ModelDescription) -> ModelDescription {
    let mut md = md.converted(Version::Fmi3);
    for i in [&mut md.model_exchange, &mut md.co_simulation]
        .into_iter()
        .flatten()
    {
        i.provides_adjoint_derivatives = i.provides_directional_derivative;
        i.completed_integrator_step_not_needed = true;
    }
    md
}

/// The Rust source: `GUID`, `MODEL_IDENTIFIER`, `LOG_CATEGORIES`, `VARIABLES`, `mod vr`
/// (one `u32` constant per variable) and `DESCRIPTION`.
pub fn rust(md: &ModelDescription) -> String {
    let cs = md
        .co_simulation
        .as_ref()
        .expect("parse checks there is a <CoSimulation>");
    let mut o = String::new();
    let w = &mut o;
    let opt = |x: Option<f64>| x.map_or("None".to_string(), |v| format!("Some({v:?})"));
    writeln!(
        w,
        "// Generated by fmi_export::build from modelDescription.xml. Do not edit."
    )
    .ok();
    writeln!(w, "pub const GUID: &str = {:?};", md.guid).ok();
    writeln!(
        w,
        "pub const MODEL_IDENTIFIER: &str = {:?};",
        cs.model_identifier
    )
    .ok();
    let categories: Vec<&str> = md.log_categories.iter().map(|c| c.name.as_str()).collect();
    writeln!(
        w,
        "pub const LOG_CATEGORIES: [&str; {}] = {:?};",
        categories.len(),
        categories
    )
    .ok();
    writeln!(w, "/// Value references, by variable name.").ok();
    writeln!(w, "#[allow(dead_code)]\npub mod vr {{").ok();
    for v in &md.variables {
        writeln!(
            w,
            "    /// `{}`: {}",
            v.name,
            v.description.as_deref().unwrap_or("").replace('\n', " ")
        )
        .ok();
        writeln!(
            w,
            "    pub const {}: u32 = {};",
            const_name(&v.name),
            v.value_reference
        )
        .ok();
    }
    writeln!(w, "}}").ok();
    writeln!(
        w,
        "pub const VARIABLES: [::fmi_export::Variable; {}] = [",
        md.variables.len()
    )
    .ok();
    for v in &md.variables {
        writeln!(
            w,
            "    ::fmi_export::Variable {{ name: {:?}, vr: {}, causality: ::fmi_export::Causality::{}, \
             variability: ::fmi_export::Variability::{}, unit: {:?}, start: {}, min: {}, max: {}, nominal: {} }},",
            v.name,
            v.value_reference,
            causality_variant(v.causality),
            variability_variant(v.variability),
            v.unit.as_deref().unwrap_or(""),
            opt(v.start),
            opt(v.min),
            opt(v.max),
            opt(v.nominal),
        )
        .ok();
    }
    writeln!(w, "];").ok();
    writeln!(
        w,
        "pub const SET_RULES: [::fmi_export::SetRule; {}] = ::fmi_export::SetRule::table(&VARIABLES);",
        md.variables.len()
    )
    .ok();
    // Model Exchange: the state vector (value references of the states, in the order of
    // <Derivatives>) and the value references of their derivatives.
    let me = md.model_exchange.as_ref();
    let (states, derivatives): (Vec<u32>, Vec<u32>) = if me.is_some() {
        md.model_structure
            .derivatives
            .iter()
            .map(|d| {
                let state = md.variables[d.index]
                    .derivative
                    .expect("checked by the parser");
                (
                    md.variables[state].value_reference,
                    md.variables[d.index].value_reference,
                )
            })
            .unzip()
    } else {
        (vec![], vec![])
    };
    writeln!(
        w,
        "pub const DESCRIPTION: &::fmi_export::Description = &::fmi_export::Description {{\n    \
         guid: GUID,\n    model_identifier: MODEL_IDENTIFIER,\n    log_categories: &LOG_CATEGORIES,\n    \
         variables: &VARIABLES,\n    set_rules: &SET_RULES,\n    states: &{states:?},\n    derivatives: &{derivatives:?},\n    \
         capabilities: ::fmi_export::Capabilities {{\n        \
         can_interpolate_inputs: {},\n        max_output_derivative_order: {},\n        \
         can_get_and_set_fmu_state: {},\n        can_serialize_fmu_state: {},\n        \
         provides_directional_derivative: {},\n        \
         can_handle_variable_communication_step_size: {},\n        model_exchange: {},\n    }},\n}};",
        cs.can_interpolate_inputs,
        cs.max_output_derivative_order,
        cs.can_get_and_set_fmu_state,
        cs.can_serialize_fmu_state,
        cs.provides_directional_derivative,
        cs.can_handle_variable_communication_step_size,
        me.is_some(),
    )
    .ok();
    o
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
    let md = parse(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = std::env::var_os("OUT_DIR").ok_or("OUT_DIR is not set")?;
    let dest = PathBuf::from(dir).join(out);
    std::fs::write(&dest, rust(&md))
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
