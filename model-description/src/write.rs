//! Writing a description as the `modelDescription.xml` of its FMI version.

use crate::*;
use std::fmt::Write;

/// A value as an XML attribute: `&`, `<`, `>`, `"` and line breaks escaped.
fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\n' => o.push_str("&#10;"),
            '\r' => o.push_str("&#13;"),
            '\t' => o.push_str("&#9;"),
            c => o.push(c),
        }
    }
    o
}

/// The shortest text that reads back as the same `f64`: `19600`, `0.4629`, `1e-300`.
fn num(x: f64) -> String {
    let debug = format!("{x:?}");
    if debug.contains('e') || !x.is_finite() {
        debug
    } else {
        format!("{x}")
    }
}

/// The attributes of one element, written in order, skipping the absent ones.
#[derive(Default)]
struct Attrs(String);

impl Attrs {
    fn s(&mut self, name: &str, v: Option<&str>) -> &mut Self {
        if let Some(v) = v {
            write!(self.0, " {name}=\"{}\"", escape(v)).ok();
        }
        self
    }
    fn f(&mut self, name: &str, v: Option<f64>) -> &mut Self {
        self.s(name, v.map(num).as_deref())
    }
    fn b(&mut self, name: &str, v: Option<bool>) -> &mut Self {
        self.s(name, v.map(|b| if b { "true" } else { "false" }))
    }
}

impl ModelDescription {
    /// The description as XML in its FMI version ([`ModelDescription::fmi_version`]); use
    /// [`ModelDescription::converted`] first to write it in the other version. Every capability
    /// flag of the version is written, true or false, so a reader sees each one stated.
    pub fn to_xml(&self) -> String {
        let v3 = self.fmi_version == Version::Fmi3;
        let mut o = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let mut a = Attrs::default();
        a.s("fmiVersion", Some(self.fmi_version.as_str()))
            .s("modelName", Some(&self.model_name))
            .s(
                if v3 { "instantiationToken" } else { "guid" },
                Some(&self.guid),
            )
            .s("description", self.description.as_deref())
            .s("author", self.author.as_deref())
            .s("version", self.version.as_deref())
            .s("copyright", self.copyright.as_deref())
            .s("license", self.license.as_deref())
            .s("generationTool", self.generation_tool.as_deref())
            .s(
                "generationDateAndTime",
                self.generation_date_and_time.as_deref(),
            )
            .s(
                "variableNamingConvention",
                self.variable_naming_convention.as_deref(),
            );
        if !v3 {
            a.s(
                "numberOfEventIndicators",
                self.number_of_event_indicators
                    .map(|n| n.to_string())
                    .as_deref(),
            );
        }
        writeln!(o, "<fmiModelDescription{}>", a.0).ok();
        if let Some(me) = &self.model_exchange {
            interface(&mut o, "ModelExchange", me, v3);
        }
        if let Some(cs) = &self.co_simulation {
            interface(&mut o, "CoSimulation", cs, v3);
        }
        if !self.units.is_empty() {
            o.push_str("  <UnitDefinitions>\n");
            for u in &self.units {
                write!(
                    o,
                    "    <Unit{}",
                    Attrs::default().s("name", Some(&u.name)).0
                )
                .ok();
                match &u.base_unit {
                    None => o.push_str("/>\n"),
                    Some(b) => {
                        let mut a = Attrs::default();
                        for (k, v) in b {
                            a.s(k, Some(v));
                        }
                        writeln!(o, "><BaseUnit{}/></Unit>", a.0).ok();
                    }
                }
            }
            o.push_str("  </UnitDefinitions>\n");
        }
        if !self.log_categories.is_empty() {
            o.push_str("  <LogCategories>\n");
            for c in &self.log_categories {
                let mut a = Attrs::default();
                a.s("name", Some(&c.name))
                    .s("description", c.description.as_deref());
                writeln!(o, "    <Category{}/>", a.0).ok();
            }
            o.push_str("  </LogCategories>\n");
        }
        if let Some(d) = &self.default_experiment {
            let mut a = Attrs::default();
            a.f("startTime", d.start_time)
                .f("stopTime", d.stop_time)
                .f("tolerance", d.tolerance)
                .f("stepSize", d.step_size);
            writeln!(o, "  <DefaultExperiment{}/>", a.0).ok();
        }
        o.push_str("  <ModelVariables>\n");
        for v in &self.variables {
            self.write_variable(&mut o, v, v3);
        }
        o.push_str("  </ModelVariables>\n");
        o.push_str("  <ModelStructure>\n");
        let ms = &self.model_structure;
        if v3 {
            for (tag, list) in [
                ("Output", &ms.outputs),
                ("ContinuousStateDerivative", &ms.derivatives),
                ("InitialUnknown", &ms.initial_unknowns),
            ] {
                for u in list {
                    writeln!(o, "    <{tag}{}/>", self.unknown(u, v3)).ok();
                }
            }
        } else {
            for (tag, list) in [
                ("Outputs", &ms.outputs),
                ("Derivatives", &ms.derivatives),
                ("InitialUnknowns", &ms.initial_unknowns),
            ] {
                if list.is_empty() {
                    continue;
                }
                writeln!(o, "    <{tag}>").ok();
                for u in list {
                    writeln!(o, "      <Unknown{}/>", self.unknown(u, v3)).ok();
                }
                writeln!(o, "    </{tag}>").ok();
            }
        }
        o.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
        o
    }

    /// How `<ModelStructure>` and `derivative` refer to the variable at `index`: FMI 2.0 by
    /// 1-based index, FMI 3.0 by value reference.
    fn reference(&self, index: usize, v3: bool) -> String {
        if v3 {
            self.variables[index].value_reference.to_string()
        } else {
            (index + 1).to_string()
        }
    }

    fn unknown(&self, u: &Unknown, v3: bool) -> String {
        let mut a = Attrs::default();
        a.s(
            if v3 { "valueReference" } else { "index" },
            Some(&self.reference(u.index, v3)),
        );
        if let Some(d) = &u.dependencies {
            let list: Vec<String> = d.iter().map(|&i| self.reference(i, v3)).collect();
            a.s("dependencies", Some(&list.join(" ")));
        }
        if let Some(k) = &u.dependencies_kind {
            a.s("dependenciesKind", Some(&k.join(" ")));
        }
        a.0
    }

    fn write_variable(&self, o: &mut String, v: &Variable, v3: bool) {
        let mut head = Attrs::default();
        head.s("name", Some(&v.name))
            .s("valueReference", Some(&v.value_reference.to_string()))
            .s("description", v.description.as_deref())
            .s("causality", Some(v.causality.as_str()))
            .s("variability", Some(v.variability.as_str()))
            .s("initial", v.initial.map(Initial::as_str))
            .b(
                "canHandleMultipleSetPerTimeInstant",
                v.can_handle_multiple_set_per_time_instant,
            );
        let mut ty = Attrs::default();
        ty.s("declaredType", v.declared_type.as_deref())
            .s("quantity", v.quantity.as_deref())
            .s("unit", v.unit.as_deref())
            .s("displayUnit", v.display_unit.as_deref())
            .f("start", v.start)
            .s("start", v.start_text.as_deref())
            .f("min", v.min)
            .f("max", v.max)
            .f("nominal", v.nominal)
            .b("unbounded", v.unbounded)
            .s(
                "derivative",
                v.derivative.map(|i| self.reference(i, v3)).as_deref(),
            )
            .b("reinit", v.reinit);
        let tag = match (&v.ty, v3) {
            (Type::Float64, false) => "Real",
            (Type::Float64, true) => "Float64",
            (Type::Float32, _) => "Float32",
            (Type::Int32, false) => "Integer",
            (Type::Int32, true) => "Int32",
            (Type::Boolean, _) => "Boolean",
            (Type::String, _) => "String",
            (Type::Enumeration, _) => "Enumeration",
            (Type::Other(t), _) => t.as_str(),
        };
        if v3 {
            writeln!(o, "    <{tag}{}{}/>", head.0, ty.0).ok();
        } else {
            writeln!(
                o,
                "    <ScalarVariable{}>\n      <{tag}{}/>\n    </ScalarVariable>",
                head.0, ty.0
            )
            .ok();
        }
    }
}

fn interface(o: &mut String, tag: &str, i: &Interface, v3: bool) {
    let cs = tag == "CoSimulation";
    let mut a = Attrs::default();
    a.s("modelIdentifier", Some(&i.model_identifier))
        .b("needsExecutionTool", Some(i.needs_execution_tool))
        .b(
            "canBeInstantiatedOnlyOncePerProcess",
            Some(i.can_be_instantiated_only_once_per_process),
        );
    if v3 {
        a.b("canGetAndSetFMUState", Some(i.can_get_and_set_fmu_state))
            .b("canSerializeFMUState", Some(i.can_serialize_fmu_state))
            .b(
                "providesDirectionalDerivatives",
                Some(i.provides_directional_derivative),
            )
            .b(
                "providesAdjointDerivatives",
                Some(i.provides_adjoint_derivatives),
            );
        if cs {
            a.b(
                "canHandleVariableCommunicationStepSize",
                Some(i.can_handle_variable_communication_step_size),
            )
            .f("fixedInternalStepSize", i.fixed_internal_step_size)
            .s(
                "maxOutputDerivativeOrder",
                Some(&i.max_output_derivative_order.to_string()),
            )
            .b(
                "providesIntermediateUpdate",
                Some(i.provides_intermediate_update),
            )
            .b(
                "mightReturnEarlyFromDoStep",
                Some(i.might_return_early_from_do_step),
            )
            .b(
                "canReturnEarlyAfterIntermediateUpdate",
                Some(i.can_return_early_after_intermediate_update),
            )
            .b("hasEventMode", Some(i.has_event_mode));
        } else {
            a.b(
                "needsCompletedIntegratorStep",
                Some(!i.completed_integrator_step_not_needed),
            );
        }
        a.b(
            "providesEvaluateDiscreteStates",
            Some(i.provides_evaluate_discrete_states),
        );
    } else {
        if cs {
            a.b(
                "canHandleVariableCommunicationStepSize",
                Some(i.can_handle_variable_communication_step_size),
            )
            .b("canInterpolateInputs", Some(i.can_interpolate_inputs))
            .s(
                "maxOutputDerivativeOrder",
                Some(&i.max_output_derivative_order.to_string()),
            )
            .b("canRunAsynchronuously", Some(i.can_run_asynchronuously));
        } else {
            a.b(
                "completedIntegratorStepNotNeeded",
                Some(i.completed_integrator_step_not_needed),
            );
        }
        a.b(
            "canNotUseMemoryManagementFunctions",
            Some(i.can_not_use_memory_management_functions),
        )
        .b("canGetAndSetFMUstate", Some(i.can_get_and_set_fmu_state))
        .b("canSerializeFMUstate", Some(i.can_serialize_fmu_state))
        .b(
            "providesDirectionalDerivative",
            Some(i.provides_directional_derivative),
        );
    }
    writeln!(o, "  <{tag}{}/>", a.0).ok();
}
