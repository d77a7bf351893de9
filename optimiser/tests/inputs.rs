//! Driving FMUs other than the seat: inputs bound by name to the floor's displacement,
//! velocity, acceleration or a constant (checked on five integrators built here from C, with
//! and without input interpolation, against sums computed here from the formulas); the seat
//! with its inputs renamed; an FMU with no inputs (Dahlquist's test equation) optimised with
//! `--excitation none` against its closed form; parameters held with `--set`.

mod common;
use common::{decay_objective, ok, optimiser};
use optimiser::cli::{Args, Config};
use optimiser::evaluate::Pool;
use optimiser::fmu::{Fmu, Instance};
use optimiser::study::{ParamRange, Setting, Study};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

fn study(fmu: &Path, f: impl FnOnce(&mut Args)) -> Study {
    let mut args = Args {
        fmu: Some(fmu.to_path_buf()),
        ..Default::default()
    };
    f(&mut args);
    Config::from_args(args).unwrap().studies.remove(0)
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn json(dir: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap())
        .unwrap()
}

/// The floor's `(x, v, a)` written out here from the formulas: a sine `a sin(ωt)` with
/// `ω = πv/d`, and a raised-cosine step of `height` over `rise`.
fn sine(a: f64, d: f64, v: f64) -> impl Fn(f64) -> [f64; 3] {
    let w = PI * v / d;
    move |t| {
        [
            a * (w * t).sin(),
            a * w * (w * t).cos(),
            -a * w * w * (w * t).sin(),
        ]
    }
}

fn step(height: f64, rise: f64) -> impl Fn(f64) -> [f64; 3] {
    move |t| {
        if t < rise {
            let s = PI * t / rise;
            [
                height * (1.0 - s.cos()) / 2.0,
                height * PI / (2.0 * rise) * s.sin(),
                height * PI * PI / (2.0 * rise * rise) * s.cos(),
            ]
        } else {
            [height, 0.0, 0.0]
        }
    }
}

type Formula = Box<dyn Fn(f64) -> [f64; 3]>;

#[test]
#[allow(clippy::needless_range_loop)] // k indexes time in several columns at once
fn each_bound_input_gets_its_signal_and_with_interpolation_its_slope() {
    let dir = tempfile::tempdir().unwrap();
    let (h, n) = (0.004, 125);
    let gain = 1.37;
    for interpolate in [true, false] {
        let path = common::c_fmu(
            dir.path(),
            "integrator",
            if interpolate {
                "integrator"
            } else {
                "no-interp"
            },
            |x| {
                if interpolate {
                    x
                } else {
                    x.replace(
                        "canInterpolateInputs=\"true\"",
                        "canInterpolateInputs=\"false\"",
                    )
                }
            },
        );
        let fmu = Arc::new(Fmu::open(&path).unwrap());
        assert_eq!(fmu.description.can_interpolate_inputs, interpolate);
        let cases: [(&str, Formula); 2] = [
            ("sine:a=0.03,d=0.9,v=7.1", Box::new(sine(0.03, 0.9, 7.1))),
            ("step:height=0.015,rise=0.02", Box::new(step(0.015, 0.02))),
        ];
        for (spec, signal) in cases {
            let s = study(&path, |a| {
                a.excitation = strings(&[spec]);
                a.inputs = strings(&["u1=x", "u2=v", "u3=a", "u4=-0.7"]);
                a.params = strings(&["gain=0.5..2"]);
                a.objective = vec!["peak(y1)".into()];
                a.stop_time = Some(n as f64 * h);
                a.step = Some(h);
            });
            let problem = optimiser::run::problem(&fmu, &s, false).unwrap();
            let bound: Vec<String> = problem.inputs.iter().map(|b| b.to_string()).collect();
            assert_eq!(bound, ["u1=x", "u2=v", "u3=a", "u4=-0.7"]);
            let mut inst = Instance::new(&fmu, "t", false).unwrap();
            let names = strings(&["y1", "y2", "y3", "y4", "y5"]);
            let y = problem.trace(&mut inst, &[gain], &names).unwrap();
            // Integrals of the inputs as the FMU sees them: linear between the samples
            // (trapezoids) when it interpolates, held over each step (rectangles) otherwise.
            let mut expected = [0.0f64; 3];
            for k in 0..=n {
                let t = k as f64 * h;
                if k > 0 {
                    let (s0, s1) = (signal(t - h), signal(t));
                    for i in 0..3 {
                        expected[i] += gain
                            * h
                            * if interpolate {
                                (s0[i] + s1[i]) / 2.0
                            } else {
                                s0[i]
                            };
                    }
                }
                for i in 0..3 {
                    let e = expected[i];
                    assert!(
                        (y[i][k] - e).abs() <= 1e-12 * (1.0 + e.abs()),
                        "{spec}, interpolate {interpolate}: y{} at t = {t}: {} against {e}",
                        i + 1,
                        y[i][k]
                    );
                }
                // The constant, and the unbound input at its start value 0.25.
                assert!((y[3][k] - gain * -0.7 * t).abs() < 1e-12);
                assert!((y[4][k] - gain * 0.25 * t).abs() < 1e-12);
            }
            // The slopes matter: the rectangles are measurably off the trapezoids.
            let other: f64 = (1..=n)
                .map(|k| {
                    let t = k as f64 * h;
                    gain * h
                        * if interpolate {
                            signal(t - h)[0]
                        } else {
                            (signal(t - h)[0] + signal(t)[0]) / 2.0
                        }
                })
                .sum();
            assert!(
                (y[0][n] - other).abs() > 1e-7,
                "{spec}: {} {other}",
                y[0][n]
            );
        }
    }
}

#[test]
fn the_seat_with_renamed_inputs_is_driven_through_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Its inputs renamed, and its default studies without the bindings of the old names.
    let xml = common::edit_xml(|x| {
        x.replace("name=\"x_b\"", "name=\"z_r\"")
            .replace("name=\"v_b\"", "name=\"dz_r\"")
    });
    let renamed = common::variant(
        d,
        "renamed.fmu",
        |name, bytes| {
            if name == "resources/studies.toml" {
                let text = String::from_utf8(bytes).unwrap();
                let kept: Vec<&str> = text.lines().filter(|l| !l.starts_with("input")).collect();
                Some(kept.join("\n").into_bytes())
            } else {
                xml(name, bytes)
            }
        },
        &[],
    );
    let seat = common::seat_fmu();
    let ga = [
        "--excitation",
        "sine",
        "--stop-time",
        "2",
        "--population",
        "8",
        "--generations",
        "3",
        "--threads",
        "2",
        "--no-report",
    ];
    let run = |fmu: &Path, out: &str, extra: &[&str]| {
        let out_dir = d.join(out);
        let mut args = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ];
        args.extend(ga);
        args.extend(extra);
        (optimiser(&args), out_dir)
    };
    let (o, original) = run(&seat, "original", &[]);
    ok(&o);
    let (o, bound) = run(
        &renamed,
        "bound",
        &["--input", "z_r=x", "--input", "dz_r=v"],
    );
    ok(&o);
    let (a, b) = (json(&original, "sine"), json(&bound, "sine"));
    assert_eq!(a["inputs"], serde_json::json!(["x_b=x", "v_b=v"]));
    assert_eq!(b["inputs"], serde_json::json!(["z_r=x", "dz_r=v"]));
    for point in ["optimum", "passive"] {
        assert_eq!(a[point], b[point], "{point}");
    }
    assert!(a["passive"]["objective"].as_f64().unwrap() > 1.0);

    // With its velocity input unbound (held at its start, 0) the damper sees a still floor.
    let (o, half) = run(&renamed, "half", &["--input", "z_r=x"]);
    ok(&o);
    let c = json(&half, "sine");
    assert_eq!(c["inputs"], serde_json::json!(["z_r=x"]));
    assert_ne!(a["passive"]["objective"], c["passive"]["objective"]);

    // Nothing bound: the floor would drive nothing.
    let (o, _) = run(&renamed, "none", &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in [
        "the floor drives no input",
        "no input of seat follows x, v or a",
        "its Real inputs: z_r, dz_r",
        "--input NAME=x",
    ] {
        assert!(err.contains(w), "{w:?}: {err}");
    }
}

/// Golden-section search for the minimum of a unimodal `f` on `[a, b]`.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-10 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    (a + b) / 2.0
}

#[test]
fn an_fmu_without_inputs_is_optimised_with_excitation_none() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fmu = common::c_fmu(d, "decay", "decay", |x| x);
    let (w, h, n) = (0.1, 0.01, 500);
    let out = d.join("results");
    let base = [
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "none",
        "--param",
        "k=0.1..10",
        "--objective",
        "0.1*peak(der_x) + 1*rms(x)",
        "--stop-time",
        "5",
        "--step",
        "0.01",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    ok(&optimiser(&base));
    let r = json(&out, "none");
    assert_eq!(r["inputs"], serde_json::json!([]));
    let k = r["optimum"]["params"][0]["value"].as_f64().unwrap();
    let got = r["optimum"]["objective"].as_f64().unwrap();
    let k_best = golden(|k| decay_objective(k, 1.0, w, h, n), 0.1, 10.0);
    let best = decay_objective(k_best, 1.0, w, h, n);
    println!("GA k = {k}, objective {got}; closed form k = {k_best}, objective {best}");
    // The FMU's objective at the GA's k is the closed form's; the GA's k is the minimum.
    let at_k = decay_objective(k, 1.0, w, h, n);
    assert!((got - at_k).abs() < 1e-12 * at_k, "{got} {at_k}");
    assert!(
        got >= best * (1.0 - 1e-12) && got <= best * (1.0 + 1e-6),
        "{got} {best}"
    );
    assert!((k - k_best).abs() < 0.01 * k_best, "{k} {k_best}");
    // The passive point is the start value, k = 1.
    let passive = r["passive"]["objective"].as_f64().unwrap();
    assert!((passive - decay_objective(1.0, 1.0, w, h, n)).abs() < 1e-12);

    // The fixed parameter x0 held at 2.5 from a study file: the objective scales with it.
    let study = d.join("held.toml");
    std::fs::write(&study, "set = { x0 = 2.5 }\n").unwrap();
    let mut args = base.to_vec();
    args.extend(["--study", study.to_str().unwrap(), "--generations", "10"]);
    ok(&optimiser(&args));
    let r = json(&out, "none");
    assert_eq!(
        r["study"]["set"],
        serde_json::json!([{"name": "x0", "value": 2.5}])
    );
    let k = r["optimum"]["params"][0]["value"].as_f64().unwrap();
    let got = r["optimum"]["objective"].as_f64().unwrap();
    let at_k = decay_objective(k, 2.5, w, h, n);
    assert!((got - at_k).abs() < 1e-12 * at_k, "{got} {at_k}");
    let passive = r["passive"]["objective"].as_f64().unwrap();
    assert!((passive - decay_objective(1.0, 2.5, w, h, n)).abs() < 1e-12);

    // A floor would drive nothing (without --excitation there is none, as above).
    let o = optimiser(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "sine",
        "--param",
        "k=0.1..10",
        "--objective",
        "rms(x)",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in [
        "the floor drives no input",
        "its Real inputs: none",
        "--excitation none",
    ] {
        assert!(err.contains(w), "{w:?}: {err}");
    }
    // A constant may be bound with no floor, the floor's signals may not.
    let o = optimiser(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "none",
        "--param",
        "k=0.1..10",
        "--objective",
        "rms(x)",
        "--input",
        "u=x",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--input u=x: binds the floor's x, but --excitation none"),
        "{err}"
    );
    let o = optimiser(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "none",
        "--param",
        "k=0.1..10",
        "--objective",
        "rms(x)",
        "--input",
        "u=1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no Real input \"u\""), "{err}");
    assert!(err.contains("the Real inputs of decay are: none"), "{err}");
}

#[test]
fn a_held_parameter_acts_as_the_same_value_optimised() {
    let seat = common::seat_fmu();
    let fmu = Arc::new(Fmu::open(&seat).unwrap());
    let base = study(&seat, |a| {
        a.excitation = strings(&["sine"]);
        a.stop_time = Some(1.0);
    });
    let m1 = 61.3;
    let mut free = base.clone();
    free.params.push(ParamRange {
        name: "m1".into(),
        lo: 40.0,
        hi: 90.0,
    });
    let mut held = base.clone();
    held.simulation.set = vec![Setting {
        expr: None,
        name: "m1".into(),
        value: m1,
    }];
    assert!(optimiser::paper::published(&held).is_none());
    let eval = |s: &Study, x: Vec<f64>| {
        let p = optimiser::run::problem(&fmu, s, false).unwrap();
        Pool::new(Arc::new(p), 1).evaluate(&[x]).remove(0).unwrap()
    };
    let (k, c) = (23456.0, 789.0);
    let a = eval(&free, vec![k, c, m1]);
    let b = eval(&held, vec![k, c]);
    let plain = eval(&base, vec![k, c]);
    assert_eq!(a, b);
    assert_ne!(a.objective, plain.objective);

    // Not a parameter, or optimised as well: refused before anything runs.
    let mut bad = base.clone();
    bad.simulation.set = vec![Setting {
        expr: None,
        name: "a1".into(),
        value: 1.0,
    }];
    let e = optimiser::run::problem(&fmu, &bad, false)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("--set a1=1") && e.contains("no Real parameter \"a1\""),
        "{e}"
    );
    assert!(e.contains("m_se") && e.contains("k_se"), "{e}");
    bad.simulation.set = vec![Setting {
        expr: None,
        name: "c_se".into(),
        value: 100.0,
    }];
    let e = optimiser::run::problem(&fmu, &bad, false)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("also optimised by --param"), "{e}");
}

/// The seat driven by the floor's acceleration (`--set input_mode=2 --input a_b=a`) scores
/// every design as when driven by its displacement and velocity (the FMU's default bindings
/// `x_b=x`, `v_b=v`): the two modes are the same equations (the FMU integrates the floor's own
/// motion from `a_b`), so the objectives differ only by how each interpolates its input
/// between the samples (linear `x_b`, `v_b` against linear `a_b`), `O((ωh)²)`: below 1e-8
/// of the objective at a 10 µs step.
#[test]
fn the_seat_driven_by_acceleration_scores_as_driven_by_displacement() {
    let seat = common::seat_fmu();
    let fmu = Arc::new(Fmu::open(&seat).unwrap());
    let make = |accel: bool| {
        study(&seat, |a| {
            a.excitation = strings(&["sine"]);
            a.stop_time = Some(0.4);
            a.step = Some(1e-5);
            if accel {
                a.inputs = strings(&["a_b=a"]);
                a.sets = strings(&["input_mode=2"]);
            }
        })
    };
    let (disp, acc) = (make(false), make(true));
    let eval = |s: &Study, x: Vec<f64>| {
        let p = optimiser::run::problem(&fmu, s, false).unwrap();
        Pool::new(Arc::new(p), 1).evaluate(&[x]).remove(0).unwrap()
    };
    for (k, c) in [(19600.0, 2156.0), (5014.1, 55.5), (123456.0, 432.1)] {
        let (a, b) = (eval(&disp, vec![k, c]), eval(&acc, vec![k, c]));
        let rel = (a.objective - b.objective).abs() / a.objective.abs();
        assert!(
            rel <= 1e-8,
            "k_se = {k}, c_se = {c}: {} driven by x_b, v_b, {} by a_b ({rel:e})",
            a.objective,
            b.objective
        );
        assert!(a.objective > 0.1, "{}", a.objective);
    }
}
