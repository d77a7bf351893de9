//! The frequency-response analysis (`--frequency-response a1/exc.a,a_se/exc.a,F_b/exc.a`):
//! for each design (the passive one, those evaluated or the optimum, the reference) and each
//! pair `OUT/IN`, Welch's H1 estimate of OUT over IN ([`crate::spectral`]) over the study
//! window, from one simulation per design: magnitude, phase and coherence at every frequency of
//! the estimate's grid in the band the floor excites. Computed with the FMU; the results are
//! plain data ([`FrequencyResponse`]) that the CSV and the figure render.

use crate::atomic;
use crate::excitation::Signal;
use crate::fmu::linear::{self, StateSpace};
use crate::fmu::{Fmu, Instance};
use crate::run;
use crate::shaker::Excited;
use crate::spectral::{Segments, Welch};
use crate::study::Study;
use num_complex::Complex64;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One `OUT/IN`: an FMU output or a floor signal (`exc.x`, `exc.v`, `exc.a`) over another.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    pub out: String,
    pub input: String,
}

impl std::fmt::Display for Pair {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.out, self.input)
    }
}

impl Pair {
    /// `OUT/IN,OUT/IN,...`.
    pub fn parse_list(spec: &str) -> Result<Vec<Pair>, String> {
        let bad = |what: String| {
            format!(
                "--frequency-response \"{spec}\": {what}; expected OUT/IN pairs separated by \
                 commas, e.g. a1/exc.a,a_se/exc.a,F_b/exc.a"
            )
        };
        let mut out: Vec<Pair> = vec![];
        for p in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (o, i) = p
                .split_once('/')
                .map(|(o, i)| (o.trim(), i.trim()))
                .filter(|(o, i)| !o.is_empty() && !i.is_empty())
                .ok_or_else(|| bad(format!("\"{p}\" is not OUT/IN")))?;
            for s in [o, i] {
                if s.starts_with("exc.") && !matches!(s, "exc.x" | "exc.v" | "exc.a") {
                    return Err(bad(format!(
                        "\"{s}\" is not a signal of the floor (exc.x, exc.v, exc.a)"
                    )));
                }
            }
            let pair = Pair {
                out: o.into(),
                input: i.into(),
            };
            if out.contains(&pair) {
                return Err(bad(format!("{pair} is given twice")));
            }
            out.push(pair);
        }
        if out.is_empty() {
            return Err(bad("no pair".into()));
        }
        Ok(out)
    }
}

/// One pair for one design.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Indices into [`FrequencyResponse::pairs`] and [`FrequencyResponse::designs`].
    pub pair: usize,
    pub design: usize,
    /// `|H1|` (unit of OUT per unit of IN), `arg H1` (degrees), coherence (0..1), at
    /// [`FrequencyResponse::f`].
    pub magnitude: Vec<f64>,
    pub phase: Vec<f64>,
    pub coherence: Vec<f64>,
    /// The exact response of a linear FMU at the same frequencies, where it is known.
    pub exact: Option<Vec<Complex64>>,
}

/// A study's frequency response: every pair for every design.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyResponse {
    pub study: String,
    /// Hz.
    pub f: Vec<f64>,
    /// The estimator: resolution (Hz), segment (s), segments averaged, window (s).
    pub df: f64,
    pub segment: f64,
    pub segments: usize,
    pub window: (f64, f64),
    pub pairs: Vec<Pair>,
    /// Each pair's units, OUT and IN (`m/s2`, `N`), for the axes.
    pub units: Vec<(String, String)>,
    /// The designs' labels (`passive`, `k_se=5000, c_se=50`).
    pub designs: Vec<String>,
    pub curves: Vec<Curve>,
    /// Why there is no exact response beside the estimate, when there is none.
    pub no_exact: Option<String>,
}

/// A floor signal's phasor per unit floor displacement at `w` rad/s (0 for a constant).
fn phasor(s: Signal, w: f64) -> Complex64 {
    match s {
        Signal::X => Complex64::new(1.0, 0.0),
        Signal::V => Complex64::new(0.0, w),
        Signal::A => Complex64::new(-w * w, 0.0),
        Signal::Const(_) => Complex64::new(0.0, 0.0),
    }
}

/// The exact `OUT/IN` of a linearised FMU at `f` Hz, its inputs driven by the floor as
/// `bound` says.
fn exact_ratio(
    ss: &StateSpace,
    bound: &[Signal],
    pair: &Pair,
    f: f64,
) -> Result<Complex64, String> {
    let w = 2.0 * std::f64::consts::PI * f;
    let h = ss.response(f)?;
    let of = |name: &str| -> Complex64 {
        match name {
            "exc.x" => phasor(Signal::X, w),
            "exc.v" => phasor(Signal::V, w),
            "exc.a" => phasor(Signal::A, w),
            n => {
                let r = ss
                    .outputs
                    .iter()
                    .position(|o| o == n)
                    .expect("linearised output");
                h[r].iter()
                    .zip(bound)
                    .map(|(hj, &s)| hj * phasor(s, w))
                    .sum()
            }
        }
    };
    Ok(of(&pair.out) / of(&pair.input))
}

/// The frequencies to report: the grid's from `df` to the top of what the floor excites (all
/// of the grid below the Nyquist frequency when unknown), the one frequency of a sine.
fn frequencies(welch: &Welch, excited: Option<Excited>) -> Vec<f64> {
    let (lo, hi) = match excited {
        Some(Excited::Tone(f)) => return vec![f],
        Some(Excited::Band { f0, f1 }) | Some(Excited::Sweep { f0, f1, .. }) => (f0, f1),
        None => (0.0, f64::INFINITY),
    };
    let tol = 1e-9 * welch.df();
    welch
        .frequencies()
        .into_iter()
        .filter(|&f| f >= welch.df() - tol && f >= lo - tol && f <= hi + tol && f < welch.nyquist())
        // k·df as printed: 0.6, not 0.6000000000000001.
        .map(|f| (f * 1e9).round() / 1e9)
        .collect()
}

/// Simulates each of `designs` (a label and a value per optimised parameter) on `study` and
/// estimates every pair over the study window; `df` (Hz) or the default resolution for it.
pub fn compute(
    fmu: &Arc<Fmu>,
    study: &Study,
    designs: &[(String, Vec<f64>)],
    pairs: &[Pair],
    df: Option<f64>,
) -> Result<FrequencyResponse, String> {
    let problem = run::problem(fmu, study, false).map_err(|e| e.0)?;
    let md = &fmu.description;
    let mut traced: Vec<String> = vec![];
    for p in pairs {
        for s in [&p.out, &p.input] {
            if !s.starts_with("exc.") {
                md.output(s)
                    .map_err(|e| format!("--frequency-response {p}: {e}"))?;
                if !traced.contains(s) {
                    traced.push(s.clone());
                }
            }
        }
    }
    let floor = &problem.floor;
    let (k0, k1) = study.window.samples(floor.h, floor.steps());
    let len = k1 - k0 + 1;
    let welch = match df {
        Some(df) => Welch::for_resolution(df, floor.h, len),
        None => Welch::default_for(len, floor.h),
    }
    .map_err(|e| {
        format!(
            "--frequency-response: {e} (the study window {}..{} s)",
            study.window.from, study.window.to
        )
    })?;
    let f = frequencies(&welch, floor.excited);
    if f.is_empty() {
        return Err(format!(
            "--frequency-response: no frequency of the estimate's grid (df = {} Hz) lies in the \
             band the floor excites",
            welch.df()
        ));
    }
    let unit = |s: &str| match s {
        "exc.x" => "m".to_string(),
        "exc.v" => "m/s".to_string(),
        "exc.a" => "m/s2".to_string(),
        n => md
            .variable(n)
            .and_then(|v| v.unit.clone())
            .unwrap_or_default(),
    };
    let tone = matches!(floor.excited, Some(Excited::Tone(_)));
    // The exact response where the FMU can be linearised (Model Exchange with directional
    // derivatives): the study's held parameters, then each design's.
    let held: Vec<(u32, f64)> = study
        .set
        .iter()
        .filter_map(|s| md.parameter(&s.name).ok().map(|v| (v.vr, s.value)))
        .collect();
    let param_vrs: Vec<u32> = study
        .params
        .iter()
        .filter_map(|p| md.parameter(&p.name).ok().map(|v| v.vr))
        .collect();
    let input_names: Vec<String> = problem.inputs.iter().map(|b| b.input.clone()).collect();
    let bound: Vec<Signal> = problem.inputs.iter().map(|b| b.signal).collect();
    let mut no_exact = None;
    let mut inst = Instance::new(fmu, "frequency-response", false).map_err(|e| e.to_string())?;
    let mut curves = vec![];
    for (d, (label, x)) in designs.iter().enumerate() {
        if d > 0 {
            inst.reset().map_err(|e| e.to_string())?;
        }
        let columns = problem
            .trace(&mut inst, x, &traced)
            .map_err(|e| format!("design {label}: {e}"))?;
        let signal = |s: &str| -> &[f64] {
            let all = match s {
                "exc.x" => &floor.x,
                "exc.v" => &floor.v,
                "exc.a" => &floor.a,
                n => &columns[traced.iter().position(|t| t == n).expect("traced")],
            };
            &all[k0..=k1]
        };
        let ss = if no_exact.is_none() {
            let mut set = held.clone();
            set.extend(param_vrs.iter().copied().zip(x.iter().copied()));
            match linear::linearise(fmu, &set, &input_names, &traced) {
                Ok(ss) => Some(ss),
                Err(e) => {
                    no_exact = Some(e);
                    None
                }
            }
        } else {
            None
        };
        for (p, pair) in pairs.iter().enumerate() {
            let exact = match &ss {
                Some(ss) => Some(
                    f.iter()
                        .map(|&fk| exact_ratio(ss, &bound, pair, fk))
                        .collect::<Result<Vec<_>, _>>()
                        .map_err(|e| format!("design {label}: {pair}: {e}"))?,
                ),
                None => None,
            };
            let (xs, ys): (Segments, Segments) = if tone {
                (
                    welch.transform_at(signal(&pair.input), f[0]),
                    welch.transform_at(signal(&pair.out), f[0]),
                )
            } else {
                (
                    welch.transform(signal(&pair.input)),
                    welch.transform(signal(&pair.out)),
                )
            };
            let s = welch.spectra(&xs, &ys, tone.then_some(f[0]));
            let index = |fk: f64| -> usize {
                if tone {
                    0
                } else {
                    (fk / welch.df()).round() as usize
                }
            };
            let h: Vec<Complex64> = f.iter().map(|&fk| s.h1(index(fk))).collect();
            curves.push(Curve {
                pair: p,
                design: d,
                magnitude: h.iter().map(|h| h.norm()).collect(),
                phase: h.iter().map(|h| h.arg().to_degrees()).collect(),
                coherence: f.iter().map(|&fk| s.coherence(index(fk))).collect(),
                exact: exact.clone(),
            });
        }
    }
    Ok(FrequencyResponse {
        study: study.name.clone(),
        df: welch.df(),
        segment: welch.seconds(),
        segments: welch.segments(len),
        window: (study.window.from, study.window.to),
        f,
        units: pairs
            .iter()
            .map(|p| (unit(&p.out), unit(&p.input)))
            .collect(),
        pairs: pairs.to_vec(),
        designs: designs.iter().map(|d| d.0.clone()).collect(),
        curves,
        no_exact,
    })
}

/// The designs of a study's frequency response: the passive one (the FMU's start values, when
/// it has them for every parameter), then `more` (the evaluated designs or the optimum), then
/// the reference.
pub fn designs(fmu: &Fmu, study: &Study, more: &[(String, Vec<f64>)]) -> Vec<(String, Vec<f64>)> {
    let md = &fmu.description;
    let starts: Option<Vec<f64>> = study
        .params
        .iter()
        .map(|p| md.variable(&p.name).and_then(|v| v.start))
        .collect();
    let mut out = vec![];
    if let Some(x) = starts {
        if !more.iter().any(|(_, m)| *m == x) {
            out.push(("passive".to_string(), x));
        }
    }
    out.extend(more.iter().cloned());
    if let Some(r) = &study.reference {
        if r.params.len() == study.params.len() {
            out.push((format!("reference ({})", r.label), r.params.clone()));
        }
    }
    out
}

/// A design's label: `k_se=5000, c_se=50`.
pub fn label(study: &Study, x: &[f64]) -> String {
    study
        .params
        .iter()
        .zip(x)
        .map(|(p, v)| format!("{}={v}", p.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `OUT/NAME-frequency-response.csv`: one row per pair, design and frequency.
pub fn write_csv(dir: &Path, fr: &FrequencyResponse) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{}-frequency-response.csv", fr.study));
    let exact = fr.curves.iter().any(|c| c.exact.is_some());
    atomic::write(&path, |w| {
        let mut w = csv::Writer::from_writer(w);
        let mut head = vec![
            "pair",
            "design",
            "frequency [Hz]",
            "magnitude",
            "phase [deg]",
            "coherence",
        ];
        if exact {
            head.extend(["exact magnitude", "exact phase [deg]"]);
        }
        w.write_record(&head)?;
        for c in &fr.curves {
            for (k, f) in fr.f.iter().enumerate() {
                let mut row = vec![
                    fr.pairs[c.pair].to_string(),
                    fr.designs[c.design].clone(),
                    f.to_string(),
                    c.magnitude[k].to_string(),
                    c.phase[k].to_string(),
                    c.coherence[k].to_string(),
                ];
                if exact {
                    match &c.exact {
                        Some(e) => {
                            row.push(e[k].norm().to_string());
                            row.push(e[k].arg().to_degrees().to_string());
                        }
                        None => row.extend([String::new(), String::new()]),
                    }
                }
                w.write_record(&row)?;
            }
        }
        w.flush()
    })?;
    Ok(path)
}
