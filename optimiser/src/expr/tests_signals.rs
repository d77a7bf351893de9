//! Signal arithmetic, measured data and load cases in expressions, against closed forms and
//! hand computations.

use super::plan::{compile_cases, CaseInput};
use super::*;
use crate::data::Data;
use crate::excitation::{Excitation, Floor};
use std::f64::consts::PI;
use std::path::Path;

const OBSERVABLE: [&str; 4] = ["a1", "a2", "x1", "sag"];

fn observable() -> Vec<String> {
    OBSERVABLE.iter().map(|s| s.to_string()).collect()
}

fn floor(stop: f64, h: f64) -> Floor {
    Floor::sample(
        &Excitation::Sine {
            a: 0.01,
            d: 0.8,
            v: 6.38,
        },
        stop,
        h,
    )
    .unwrap()
}

fn whole(f: &Floor) -> Window {
    Window {
        from: 0.0,
        to: f.steps() as f64 * f.h,
    }
}

fn data(dir: &Path, name: &str, text: &str) -> Data {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    Data::read(&p).unwrap()
}

/// The objective's value and every metric, the FMU's outputs given as functions of time;
/// one case per floor, named `c0`, `c1`... when `named`.
fn run(
    src: &str,
    floors: &[&Floor],
    data: &[Data],
    named: bool,
    signals: &dyn Fn(usize, &str, f64) -> f64,
) -> Result<(f64, Vec<f64>), ExprError> {
    let mut e = Expr::parse(src)?;
    let names: Vec<String> = data.iter().map(|d| d.name.clone()).collect();
    e.bind_data(&names);
    let obs = observable();
    let case_names: Vec<String> = (0..floors.len()).map(|c| format!("c{c}")).collect();
    let cases: Vec<CaseInput> = floors
        .iter()
        .zip(&case_names)
        .map(|(f, n)| CaseInput {
            name: n,
            observable: &obs,
            floor: f,
            window: whole(f),
            data,
        })
        .collect();
    let (plans, compiled) = compile_cases(&[&e], &cases, named)?;
    let mut metrics = vec![];
    for (c, (plan, f)) in plans.iter().zip(floors).enumerate() {
        let mut acc = plan.start();
        let mut y = vec![0.0; plan.outputs().len()];
        for k in 0..=f.steps() {
            let t = k as f64 * f.h;
            for (v, name) in y.iter_mut().zip(plan.outputs()) {
                *v = signals(c, name, t);
            }
            acc.push(&y);
        }
        metrics.extend(acc.metrics());
    }
    Ok((compiled[0].eval(&metrics), metrics))
}

/// A measurement that is exactly linear between its rows (so interpolation is exact):
/// `a1 = 2t + 1`, `x = -t`, every 0.01 s over 0..1 s.
fn linear(dir: &Path) -> Data {
    let mut text = String::from("time,a1 [m/s2],x [m]\n");
    for i in 0..=100 {
        let t = i as f64 * 0.01;
        text += &format!("{t},{},{}\n", 2.0 * t + 1.0, -t);
    }
    data(dir, "meas.csv", &text)
}

#[test]
fn a_residual_against_measured_data_is_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let d = linear(dir.path());
    let f = floor(1.0, 1e-3);
    // a1 = measurement + 0.3 sin(2πt): over one whole period the trapezoidal rms of the
    // residual is 0.3/√2.
    let sim = |_: usize, n: &str, t: f64| match n {
        "a1" => 2.0 * t + 1.0 + 0.3 * (2.0 * PI * t).sin(),
        "x1" => -t + 0.05 * t * t,
        _ => 0.0,
    };
    for src in [
        "rms(a1 - data.a1)",
        "rms(a1 - meas.a1)",
        "rms(-(data.a1 - a1))",
    ] {
        let (v, _) = run(src, &[&f], std::slice::from_ref(&d), false, &sim).unwrap();
        assert!((v - 0.3 / 2f64.sqrt()).abs() < 1e-12, "{src}: {v}");
    }
    // peak(x1 - data.x): 0.05 t², largest at t = 1; a product with a number.
    let (v, _) = run(
        "peak(x1 - data.x)",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &sim,
    )
    .unwrap();
    assert!((v - 0.05).abs() < 1e-12, "{v}");
    let (v, _) = run(
        "peak(2*(x1 - data.x)/4 + 0*a1)",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &sim,
    )
    .unwrap();
    assert!((v - 0.025).abs() < 1e-12, "{v}");
    // A weighted residual is the weighting of the residual: the same as weighting an output
    // that is the residual itself.
    let resid = |_: usize, n: &str, t: f64| match n {
        "a1" => sim(0, "a1", t),
        "a2" => 0.3 * (2.0 * PI * t).sin(),
        _ => 0.0,
    };
    let (w, _) = run(
        "rms(wk(a1 - data.a1))",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &resid,
    )
    .unwrap();
    let (direct, _) = run(
        "rms(wk(a2))",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &resid,
    )
    .unwrap();
    assert!((w - direct).abs() < 1e-12 * direct, "{w} vs {direct}");
    // The measured signal alone, and normalised by it.
    let (v, _) = run("rms(a1 - data.a1)/rms(data.a1)", &[&f], &[d], false, &sim).unwrap();
    assert!(v > 0.0 && v < 1.0);
}

#[test]
fn measured_data_must_cover_the_window_and_name_its_columns() {
    let dir = tempfile::tempdir().unwrap();
    let d = linear(dir.path());
    let f = floor(2.0, 1e-3);
    let zero = |_: usize, _: &str, _: f64| 0.0;
    let e = run(
        "rms(a1 - data.a1)",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &zero,
    )
    .unwrap_err();
    assert!(
        e.message
            .contains("covers 0..1 s, but the metric needs 0..2 s")
            && e.col == 4,
        "{e}"
    );
    // Inside the file's times it is fine; a weighting needs the file from t = 0.
    assert!(run(
        "rms(a1 - data.a1, to=1)",
        &[&f],
        std::slice::from_ref(&d),
        false,
        &zero
    )
    .is_ok());
    let e = run("rms(data.q)", &[&f], std::slice::from_ref(&d), false, &zero).unwrap_err();
    assert!(
        e.message
            .contains("(header at line 1) has no column \"q\": it has a1, x"),
        "{e}"
    );
    let e = run("rms(a1 - data.a1)", &[&f], &[], false, &zero).unwrap_err();
    assert!(e.message.contains("the study has no measured data"), "{e}");
    let other = data(dir.path(), "other.csv", "time,a1\n0,0\n2,0\n");
    let e = run("rms(data.a1)", &[&f], &[d, other], false, &zero).unwrap_err();
    assert!(
        e.message
            .contains("data.NAME is ambiguous: name the file, e.g. meas.NAME or other.NAME"),
        "{e}"
    );
}

#[test]
fn signal_arithmetic_prints_back_to_itself_and_errors_point_at_it() {
    for src in [
        "rms(wk(a1 - data.a1))",
        "peak(-(a1 + 2*a2))",
        "peak(a1 - (a2 - x1))",
        "rms(a1)@heavy + 0.5*(peak(a1) + 1)@light",
        "max_case(rms(wk(a1))) + mean_case(peak(x1))",
        "rms(a1)@heavy^2",
    ] {
        let e = Expr::parse(src).unwrap();
        assert_eq!(e.to_string(), src);
        assert_eq!(Expr::parse(&e.to_string()).unwrap(), e);
    }
    for (src, words, col) in [
        ("peak(1 + 2)", "not only numbers", 5),
        (
            "rms(wk(2))",
            "expected a signal name inside wk(...), not only numbers",
            7,
        ),
        (
            "rms(a1 - wk(a2))",
            "a signal takes one weighting, of the whole signal",
            9,
        ),
        ("rms(a1 - peak(a2))", "a metric is not a signal", 9),
        ("rms(a1)@", "expected a case name after '@'", 8),
        (
            "max_case(rms(a1), 2)",
            "')' after the one argument of max_case",
            16,
        ),
    ] {
        let e = Expr::parse(src).unwrap_err();
        assert!(e.message.contains(words), "{src}: {e}");
        assert_eq!(e.col, col, "{src}: {e}");
    }
}

#[test]
fn load_cases_are_named_aggregated_and_checked() {
    let (f0, f1) = (floor(1.0, 1e-3), floor(0.5, 1e-3));
    // a1 = (c + 1) sin(2π t) in case c: rms (c + 1)/√2 over whole periods.
    let sim = |c: usize, _: &str, t: f64| (c as f64 + 1.0) * (2.0 * PI * t).sin();
    let r = 1.0 / 2f64.sqrt();
    for (src, want) in [
        ("max_case(rms(a1))", 2.0 * r),
        ("mean_case(rms(a1))", 1.5 * r),
        ("rms(a1)@c0 + 10*rms(a1)@c1", 21.0 * r),
        ("(rms(a1) - peak(a1))@c1", 2.0 * r - 2.0),
        ("max_case(rms(a1)@c0)", r),
    ] {
        let (v, m) = run(src, &[&f0, &f1], &[], true, &sim).unwrap();
        assert!((v - want).abs() < 1e-9, "{src}: {v} vs {want} ({m:?})");
    }
    let e = run("rms(a1)", &[&f0, &f1], &[], true, &sim).unwrap_err();
    assert!(
        e.message
            .contains("rms(a1) names no load case, and the study has cases c0, c1"),
        "{e}"
    );
    let e = run("rms(a1)@heavy", &[&f0, &f1], &[], true, &sim).unwrap_err();
    assert!(
        e.message
            .contains("no case \"heavy\": its cases are c0, c1")
            && e.col == 8,
        "{e}"
    );
    let e = run("rms(a1)@heavy", &[&f0], &[], false, &sim).unwrap_err();
    assert!(e.message.contains("the study has no load cases"), "{e}");
    // Without cases, the aggregates are the expression itself.
    let (v, _) = run("max_case(rms(a1))", &[&f0], &[], false, &sim).unwrap();
    assert!((v - r).abs() < 1e-9);
}
