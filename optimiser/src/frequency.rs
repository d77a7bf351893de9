//! The frequency-response analysis, with the FMU: each design simulated once on the study's
//! floor, every pair `OUT/IN` estimated by Welch's H1 ([`crate::spectral`]) over the study
//! window at the grid's frequencies in the band the floor excites, and, for an FMU that
//! offers Model Exchange with directional derivatives, the exact `C(jωI − A)⁻¹B + D` beside
//! it ([`crate::fmu::linear`]). A weighted side of a pair (`wk(a1)/exc.a`) is the signal
//! weighted from t = 0, as a metric weighs it, and its exact response is the model's times
//! the discrete weighting's. Produces [`crate::response`] data; renders nothing.

use crate::comfort::weighting::Filter;
use crate::excitation::Signal;
use crate::fmu::linear::{self, StateSpace};
use crate::fmu::{Fmu, Instance};
use crate::response::{Curve, FrequencyResponse, Pair};
use crate::shaker::Excited;
use crate::spectral::{Segments, Welch};
use crate::study::Study;
use num_complex::Complex64;
use std::sync::Arc;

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
/// `bound` says, each side through its weighting's discrete filter `filters` (step `step`, s).
fn exact_ratio(
    ss: &StateSpace,
    bound: &[Signal],
    pair: &Pair,
    filters: &[Option<Filter>; 2],
    step: f64,
    f: f64,
) -> Result<Complex64, String> {
    let w = 2.0 * std::f64::consts::PI * f;
    let h = ss.response(f)?;
    let of = |name: &str, weighting: Option<&Filter>| -> Complex64 {
        // A weighted signal is the response times the discrete weighting's own (the filter
        // the estimate's signal went through).
        let weight = weighting.map_or(Complex64::new(1.0, 0.0), |w| w.response(f, step));
        weight
            * match name {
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
    Ok(of(&pair.out, filters[0].as_ref()) / of(&pair.input, filters[1].as_ref()))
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
    let problem = crate::resolved::problem(study, fmu.clone(), false)?;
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
    // Each pair's weightings as discrete filters at the study's step.
    let filters: Vec<[Option<Filter>; 2]> = pairs
        .iter()
        .map(|p| {
            let filter = |w: Option<crate::comfort::Weighting>| {
                w.map(|w| {
                    crate::comfort::check_step(w, floor.h)?;
                    w.discretise(floor.h)
                })
                .transpose()
                .map_err(|e| format!("--frequency-response {p}: {e}"))
            };
            Ok([filter(p.weightings[0])?, filter(p.weightings[1])?])
        })
        .collect::<Result<_, String>>()?;
    let (k0, k1) = study.simulation.window.samples(floor.h, floor.steps());
    let len = k1 - k0 + 1;
    let welch = match df {
        Some(df) => Welch::for_resolution(df, floor.h, len),
        None => Welch::default_for(len, floor.h),
    }
    .map_err(|e| {
        format!(
            "--frequency-response: {e} (the study window {}..{} s)",
            study.simulation.window.from, study.simulation.window.to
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
        .simulation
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
        // A weighted signal is filtered from t = 0, as a metric weighs it, then windowed.
        let signal = |s: &str, w: &Option<Filter>| -> Vec<f64> {
            let all = match s {
                "exc.x" => &floor.x,
                "exc.v" => &floor.v,
                "exc.a" => &floor.a,
                n => &columns[traced.iter().position(|t| t == n).expect("traced")],
            };
            match w {
                Some(w) => {
                    let mut w = *w;
                    let y: Vec<f64> = all[..=k1].iter().map(|&v| w.push(v)).collect();
                    y[k0..].to_vec()
                }
                None => all[k0..=k1].to_vec(),
            }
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
            let filters = &filters[p];
            let exact = match &ss {
                Some(ss) => Some(
                    f.iter()
                        .map(|&fk| exact_ratio(ss, &bound, pair, filters, floor.h, fk))
                        .collect::<Result<Vec<_>, _>>()
                        .map_err(|e| format!("design {label}: {pair}: {e}"))?,
                ),
                None => None,
            };
            let (xs, ys): (Segments, Segments) = if tone {
                (
                    welch.transform_at(&signal(&pair.input, &filters[1]), f[0]),
                    welch.transform_at(&signal(&pair.out, &filters[0]), f[0]),
                )
            } else {
                (
                    welch.transform(&signal(&pair.input, &filters[1])),
                    welch.transform(&signal(&pair.out, &filters[0])),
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
        window: (study.simulation.window.from, study.simulation.window.to),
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
