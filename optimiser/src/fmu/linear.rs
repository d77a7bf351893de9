//! The linearisation of an FMU that offers FMI 2.0 Model Exchange with directional
//! derivatives: `ẋ = A x + B u`, `y = C x + D u` at the start (after initialisation, at the
//! parameters set), one `fmi2GetDirectionalDerivative` per known (each continuous state, each
//! input) giving a column of `[A B; C D]`. For a linear time-invariant FMU these are its
//! matrices exactly, so its frequency response is `C(jωI − A)⁻¹B + D`.
//!
//! The states and their derivatives come from the model description's `<Derivatives>` (each
//! derivative variable's `derivative=` attribute names its state).

use super::instance::UnitInstance;
use super::{Fmu, Kind};
use fmi_sys::fmi2 as sys;
use num_complex::Complex64;

/// `[A B; C D]` over the named inputs and outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// n × n, n × m, p × n, p × m, row-major.
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<Vec<f64>>,
    pub d: Vec<Vec<f64>>,
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
}

impl StateSpace {
    /// `C(jωI − A)⁻¹B + D` at `f` Hz: p × m.
    pub fn response(&self, f: f64) -> Result<Vec<Vec<Complex64>>, String> {
        let n = self.a.len();
        let jw = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let d = if i == j { jw } else { Complex64::new(0.0, 0.0) };
            d - self.a[i][j]
        });
        let b = nalgebra::DMatrix::from_fn(n, self.inputs.len(), |i, j| {
            Complex64::new(self.b[i][j], 0.0)
        });
        let x = m
            .lu()
            .solve(&b)
            .ok_or_else(|| format!("jωI − A is singular at {f} Hz (a pole on the axis)"))?;
        Ok((0..self.outputs.len())
            .map(|r| {
                (0..self.inputs.len())
                    .map(|j| {
                        (0..n).fold(Complex64::new(self.d[r][j], 0.0), |acc, k| {
                            acc + x[(k, j)] * self.c[r][k]
                        })
                    })
                    .collect()
            })
            .collect())
    }
}

/// Linearises `fmu` with the parameters `set` (value reference, value) at its start, over
/// `inputs` and `outputs` (names); `Err` says why it cannot (not one FMU, no Model Exchange,
/// no directional derivatives, an FMI error).
pub fn linearise(
    fmu: &Fmu,
    set: &[(u32, f64)],
    inputs: &[String],
    outputs: &[String],
) -> Result<StateSpace, String> {
    let Kind::Unit(unit) = &fmu.kind else {
        return Err("a system has no Model Exchange linearisation here".into());
    };
    let xml = std::fs::read_to_string(unit.dir().join("modelDescription.xml"))
        .map_err(|e| format!("modelDescription.xml: {e}"))?;
    let (states, derivatives) = states(&xml)?;
    let md = &unit.description;
    let vr = |n: &String| {
        md.variable(n)
            .map(|v| v.vr)
            .ok_or_else(|| format!("no variable {n}"))
    };
    let input_vrs = inputs.iter().map(vr).collect::<Result<Vec<_>, _>>()?;
    let output_vrs = outputs.iter().map(vr).collect::<Result<Vec<_>, _>>()?;
    let super::Library::Fmi2(lib) = &unit._lib else {
        return Err(
            "an FMI 3.0 FMU: the exact response linearises FMI 2.0 Model Exchange only".into(),
        );
    };
    let missing = |name: &str| format!("the FMU's binary has no {name}");
    let Ok(dd) = &lib.fmi2GetDirectionalDerivative else {
        return Err(missing("fmi2GetDirectionalDerivative"));
    };
    let Ok(nds) = &lib.fmi2NewDiscreteStates else {
        return Err(missing("fmi2NewDiscreteStates"));
    };
    let Ok(ectm) = &lib.fmi2EnterContinuousTimeMode else {
        return Err(missing("fmi2EnterContinuousTimeMode"));
    };
    let mut inst = UnitInstance::of_type(unit, "linearise", false, sys::fmi2Type_fmi2ModelExchange)
        .map_err(|e| e.to_string())?;
    let fail = |e: super::CallError| e.to_string();
    if !set.is_empty() {
        let (vrs, vals): (Vec<u32>, Vec<f64>) = set.iter().copied().unzip();
        inst.set_real(&vrs, &vals).map_err(fail)?;
    }
    inst.setup_experiment(0.0, None).map_err(fail)?;
    inst.enter_initialization_mode().map_err(fail)?;
    inst.exit_initialization_mode().map_err(fail)?;
    let c = inst.component();
    // SAFETY: a live Model Exchange instance in event mode; the info struct outlives the call.
    let mut info: sys::fmi2EventInfo = unsafe { std::mem::zeroed() };
    inst.check("fmi2NewDiscreteStates", unsafe { nds(c, &mut info) })
        .map_err(fail)?;
    // SAFETY: as above.
    inst.check("fmi2EnterContinuousTimeMode", unsafe { ectm(c) })
        .map_err(fail)?;
    let unknowns: Vec<u32> = derivatives.iter().chain(&output_vrs).copied().collect();
    let knowns: Vec<u32> = states.iter().chain(&input_vrs).copied().collect();
    let mut columns = vec![];
    for &k in &knowns {
        let mut out = vec![f64::NAN; unknowns.len()];
        let seed = [1.0];
        // SAFETY: the pointers and lengths describe live slices of the right lengths.
        let s = unsafe {
            dd(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                &k,
                1,
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        inst.check("fmi2GetDirectionalDerivative", s)
            .map_err(fail)?;
        columns.push(out);
    }
    let (n, m) = (states.len(), inputs.len());
    let block = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| -> Vec<Vec<f64>> {
        rows.map(|r| cols.clone().map(|j| columns[j][r]).collect())
            .collect()
    };
    let p = outputs.len();
    Ok(StateSpace {
        a: block(0..n, 0..n),
        b: block(0..n, n..n + m),
        c: block(n..n + p, 0..n),
        d: block(n..n + p, n..n + m),
        inputs: inputs.to_vec(),
        outputs: outputs.to_vec(),
    })
}

/// The value references of the continuous states and of their derivatives, in the order of
/// `<Derivatives>`; `Err` when the FMU offers no Model Exchange with directional derivatives.
fn states(xml: &str) -> Result<(Vec<u32>, Vec<u32>), String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| e.to_string())?;
    let root = doc.root_element();
    let me = root
        .children()
        .find(|n| n.has_tag_name("ModelExchange"))
        .ok_or("the FMU offers no Model Exchange")?;
    if me.attribute("providesDirectionalDerivative") != Some("true") {
        return Err("its Model Exchange gives no directional derivatives \
                    (providesDirectionalDerivative is not \"true\")"
            .into());
    }
    let vars: Vec<roxmltree::Node> = root
        .children()
        .find(|n| n.has_tag_name("ModelVariables"))
        .ok_or("no ModelVariables")?
        .children()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    let vr_of = |index: usize| -> Result<u32, String> {
        vars.get(index.wrapping_sub(1))
            .and_then(|v| v.attribute("valueReference"))
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| format!("no ScalarVariable {index} with a value reference"))
    };
    let derivatives = root
        .descendants()
        .find(|n| n.has_tag_name("Derivatives"))
        .ok_or("no Derivatives in the ModelStructure")?;
    let (mut st, mut der) = (vec![], vec![]);
    for u in derivatives.children().filter(|n| n.has_tag_name("Unknown")) {
        let i: usize = u
            .attribute("index")
            .and_then(|s| s.parse().ok())
            .ok_or("a Derivatives Unknown without an index")?;
        let state: usize = vars
            .get(i.wrapping_sub(1))
            .and_then(|v| v.children().find(|c| c.has_tag_name("Real")))
            .and_then(|r| r.attribute("derivative"))
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| format!("ScalarVariable {i} has no derivative= attribute"))?;
        der.push(vr_of(i)?);
        st.push(vr_of(state)?);
    }
    Ok((st, der))
}
