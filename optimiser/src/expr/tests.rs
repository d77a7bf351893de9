//! The language: numbers, precedence, canonical text, terms, every error with its caret,
//! and the metrics through a plan against closed forms and hand computations.

use super::*;
use crate::comfort::Weighting;
use crate::excitation::{Excitation, Floor};
use std::f64::consts::PI;

const OBSERVABLE: [&str; 6] = ["a1", "a2", "a_se", "ssws", "x1", "body.a[2]"];

fn observable() -> Vec<String> {
    OBSERVABLE.iter().map(|s| s.to_string()).collect()
}

/// A floor `x = a sin(ωt)`, ω = πv/d, over `stop` s at step `h`.
fn sine_floor(a: f64, d: f64, v: f64, stop: f64, h: f64) -> Floor {
    Floor::sample(&Excitation::Sine { a, d, v }, stop, h).unwrap()
}

fn whole(floor: &Floor) -> Window {
    Window {
        from: 0.0,
        to: floor.steps() as f64 * floor.h,
    }
}

/// The objective, its terms, its metrics and their labels.
type Run = (f64, Vec<f64>, Vec<f64>, Vec<String>);

/// Evaluates `src` with FMU signals given as functions of time.
fn run(
    src: &str,
    floor: &Floor,
    window: Window,
    signals: &dyn Fn(&str, f64) -> f64,
) -> Result<Run, ExprError> {
    let e = Expr::parse(src)?;
    let (plan, compiled) = Plan::new(&[&e], &observable(), floor, window)?;
    let mut acc = plan.start();
    // The same points taken as they come: the same bits as recorded and taken at the end.
    let mut now = plan.start_as(false, 0);
    let mut y = vec![0.0; plan.outputs().len()];
    for k in 0..=floor.steps() {
        let t = k as f64 * floor.h;
        for (v, name) in y.iter_mut().zip(plan.outputs()) {
            *v = signals(name, t);
        }
        acc.push(&y);
        now.push(&y);
    }
    let m = acc.metrics();
    let bits = |m: &[f64]| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&m),
        bits(&now.metrics()),
        "{src}: recorded vs taken at once"
    );
    assert_eq!(plan.labels(), e.metric_labels().as_slice());
    Ok((
        compiled[0].eval(&m),
        compiled[0].terms(&m),
        m,
        plan.labels().to_vec(),
    ))
}

fn constant(src: &str) -> f64 {
    let floor = sine_floor(0.01, 0.8, 6.38, 0.01, 1e-3);
    run(src, &floor, whole(&floor), &|_, _| 0.0).unwrap().0
}

#[test]
fn numbers_in_any_float_notation() {
    for (src, v) in [
        ("1e+3", 1000.0),
        (".5", 0.5),
        ("2.", 2.0),
        ("1E-3", 0.001),
        ("2.5e2", 250.0),
        ("007", 7.0),
        ("1e+3*2", 2000.0),
    ] {
        assert_eq!(constant(src), v, "{src}");
    }
}

#[test]
fn operators_bind_as_usual() {
    for (src, v) in [
        ("2 + 3*4", 14.0),
        ("(2 + 3)*4", 20.0),
        ("2^3^2", 512.0),
        ("-2^2", -4.0),
        ("(-2)^2", 4.0),
        ("2^-1", 0.5),
        ("2*-3", -6.0),
        ("8/2/2", 2.0),
        ("2 - 3 - 4", -5.0),
        ("2 - (3 - 4)", 3.0),
        ("--3", 3.0),
        ("+3", 3.0),
        ("min(3, 1, 2)", 1.0),
        ("max(1, 5)", 5.0),
        ("abs(-3) + abs(2)", 5.0),
        ("max(2, min(7, 4)) ^ 0.5", 2.0),
        ("1/4*2", 0.5),
    ] {
        assert_eq!(constant(src), v, "{src}");
    }
}

#[test]
fn the_canonical_text_parses_back_to_the_same_expression() {
    for (src, canonical) in [
        ("1.5*peak(a1)+1.0*peak(ssws)", "1.5*peak(a1) + 1*peak(ssws)"),
        ("-(2*rms(a1))", "-(2*rms(a1))"),
        ("(-2)^2^3", "(-2)^2^3"),
        ("(2^3)^2", "(2^3)^2"),
        ("2^(1+1)", "2^(1 + 1)"),
        ("1 - (2 - 3)", "1 - (2 - 3)"),
        ("1 - -2", "1 - -2"),
        ("1/(2*3)", "1/(2*3)"),
        (
            "1e-7 * vdv( wk(a_se) , from = 0.5 )",
            "1e-7*vdv(wk(a_se), from=0.5)",
        ),
        ("rms(\"body.a[2]\")", "rms(body.a[2])"),
        (
            "peak(\"der(x)\") + seat(a_se, to=4)",
            "peak(\"der(x)\") + seat(a_se, to=4)",
        ),
        (
            "peak(\"exc.x\") + peak(exc.x)",
            "peak(\"exc.x\") + peak(exc.x)",
        ),
        (
            "max(crest(wd(a1)), mtvv(wf(a2)))",
            "max(crest(wd(a1)), mtvv(wf(a2)))",
        ),
    ] {
        let e = Expr::parse(src).unwrap();
        assert_eq!(e.to_string(), canonical, "{src}");
        assert_eq!(Expr::parse(&e.to_string()).unwrap(), e, "{src}");
    }
}

#[test]
fn terms_are_the_signed_top_level_summands() {
    let floor = sine_floor(0.01, 0.8, 6.38, 2.0, 1e-3);
    let (obj, terms, metrics, labels) = run(
        "peak(a1) - 0.5*rms(a2) + 3 + (peak(a1) + 1)/2",
        &floor,
        whole(&floor),
        &|n, t| if n == "a1" { 2.0 * t - 1.0 } else { 0.7 },
    )
    .unwrap();
    let e = Expr::parse("peak(a1) - 0.5*rms(a2) + 3 + (peak(a1) + 1)/2").unwrap();
    assert_eq!(
        e.term_labels(),
        ["peak(a1)", "-0.5*rms(a2)", "3", "(peak(a1) + 1)/2"]
    );
    assert_eq!(labels, ["peak(a1)", "rms(a2)"]);
    // peak |2t - 1| on 0..2 s is 3; a constant's rms is itself.
    assert!((metrics[0] - 3.0).abs() < 1e-12 && (metrics[1] - 0.7).abs() < 1e-12);
    let hand = [3.0, -0.35, 3.0, 2.0];
    for (t, h) in terms.iter().zip(hand) {
        assert!((t - h).abs() < 1e-12, "{terms:?}");
    }
    assert!((obj - terms.iter().sum::<f64>()).abs() < 1e-12);
}

#[test]
fn the_papers_objective_gives_the_same_bits_as_the_weighted_sum() {
    let floor = sine_floor(0.025, 0.8, 6.38, 5.0, 1e-3);
    let f = |n: &str, t: f64| match n {
        "a1" => 8.7 * (13.1 * t).sin() * (-0.3 * t).exp(),
        "ssws" => 0.031 * (25.05 * t + 0.4).cos(),
        _ => 90.0 * (-40.0 * t).exp() + 3.0 * (7.7 * t).sin(),
    };
    let (obj, terms, metrics, _) = run(
        "1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)",
        &floor,
        whole(&floor),
        &f,
    )
    .unwrap();
    // The former computation: max |y| per output, then Σ weight·value.
    let peak = |n: &str| {
        (0..=floor.steps())
            .map(|k| f(n, k as f64 * floor.h))
            .fold(0.0f64, |p, y| p.max(y.abs()))
    };
    let values = [peak("a1"), peak("ssws"), peak("a_se")];
    let old: f64 = [1.5, 1.0, 1.1]
        .iter()
        .zip(&values)
        .map(|(w, v)| w * v)
        .sum();
    assert_eq!(obj.to_bits(), old.to_bits());
    for i in 0..3 {
        assert_eq!(metrics[i].to_bits(), values[i].to_bits());
    }
    assert_eq!(terms[0], 1.5 * values[0]);
}

#[test]
fn metrics_of_a_sine_floor_are_the_closed_forms() {
    // x = A sin(ωt), ω = πv/d = 8π rad/s (4 Hz); windows of whole periods (0.25 s).
    let (a, d, v) = (0.037, 0.5, 4.0);
    let w = PI * v / d;
    let floor = sine_floor(a, d, v, 3.0, 1e-3);
    let src = "rms(exc.x, from=0.5, to=2.5) + vdv(exc.x, from=0.5, to=2.5) + peak(exc.a) \
               + crest(exc.v, from=1, to=2) + mtvv(exc.x) + rms(exc.a, from=0.25, to=1.25)";
    let (_, _, m, labels) = run(src, &floor, whole(&floor), &|_, _| 0.0).unwrap();
    assert_eq!(labels[0], "rms(exc.x, from=0.5, to=2.5)");
    let t = 2.0;
    let close = |got: f64, want: f64, tol: f64, what: &str| {
        assert!(
            (got - want).abs() <= tol * want.abs(),
            "{what}: {got} vs {want}"
        )
    };
    close(m[0], a / 2f64.sqrt(), 1e-12, "rms");
    close(m[1], (a.powi(4) * t * 3.0 / 8.0).powf(0.25), 1e-12, "vdv");
    // Samples every 1 ms hit the crest of a 4 Hz sine (t = 1/16 s).
    // The crests of exc.a fall half a sample from the 1 ms grid: 1 − cos(ω · 0.5 ms) = 7.9e-5.
    close(m[2], a * w * w, 8e-5, "peak of exc.a");
    close(m[3], 2f64.sqrt(), 1e-12, "crest of exc.v");
    close(m[4], a / 2f64.sqrt(), 1e-12, "mtvv");
    close(m[5], a * w * w / 2f64.sqrt(), 1e-12, "rms of exc.a");
}

#[test]
fn windows_study_wide_and_per_call() {
    // A hump of 0.8/6.38 s: after it the floor is still.
    let floor = Floor::sample(
        &Excitation::parse("hump:a=0.025,d=0.8,v=6.38").unwrap(),
        2.0,
        1e-3,
    )
    .unwrap();
    let late = Window { from: 0.5, to: 2.0 };
    let (_, _, m, _) = run(
        "peak(exc.x) + peak(exc.x, from=0) + peak(a1, from=1.5) + peak(a1, to=1.2)",
        &floor,
        late,
        &|_, t| if t < 0.5 { 100.0 } else { 1.0 + t },
    )
    .unwrap();
    assert_eq!(m[0], 0.0);
    // The hump's crest falls between samples: within (ω · 0.5 ms)²/2 of A.
    assert!((m[1] - 0.025).abs() < 3e-6, "{}", m[1]);
    assert_eq!(m[2], 3.0);
    assert_eq!(m[3], 2.2);
    // The study's from=0.5 with the call's to=0.1 is empty.
    let e = run("peak(exc.x, to=0.1)", &floor, late, &|_, _| 0.0).unwrap_err();
    assert!(
        e.message
            .contains("it is empty: from 0.5 s is not before to 0.1 s"),
        "{}",
        e.message
    );
}

#[test]
fn seat_is_the_hand_computation() {
    // Floor x = A sin(ωt): exc.a = −Aω² sin(ωt). A seat signal 0.4·exc.a gives SEAT 40 %
    // whatever the weighting does (a linear filter of 0.4·u is 0.4 times that of u).
    // 4 Hz, and a 3..8 s window of whole periods of it and of 5 Hz.
    let (a, d, v) = (0.02, 0.5, 4.0);
    let w = PI * v / d;
    let floor = sine_floor(a, d, v, 8.0, 1e-3);
    let window = Window { from: 3.0, to: 8.0 };
    let fa = |t: f64| -a * w * w * (w * t).sin();
    let (s, ..) = run("seat(a_se)", &floor, window, &|_, t| 0.4 * fa(t)).unwrap();
    assert!((s - 40.0).abs() < 1e-9, "{s}");
    // A seat at another frequency: 100·B·|Wk(f)| / (Aω²·|Wk(f_floor)|), steady sines.
    let (b, f) = (0.3, 5.0);
    let (s, ..) = run("seat(a_se)", &floor, window, &|_, t| {
        b * (2.0 * PI * f * t).sin()
    })
    .unwrap();
    let hand = 100.0 * b * Weighting::Wk.analog(f).norm()
        / (a * w * w * Weighting::Wk.analog(w / (2.0 * PI)).norm());
    assert!((s - hand).abs() < 2e-3 * hand, "{s} vs {hand}");
    // rms(wk(...)) of the seat signal agrees with the analog gain the same way.
    let (r, ..) = run("rms(wk(a_se))", &floor, window, &|_, t| {
        b * (2.0 * PI * f * t).sin()
    })
    .unwrap();
    let hand = b * Weighting::Wk.analog(f).norm() / 2f64.sqrt();
    assert!((r - hand).abs() < 2e-3 * hand, "{r} vs {hand}");
}

/// `src` fails with `words` in its message and the caret at character `col` (0-based).
fn fails(src: &str, words: &str, col: usize) {
    let floor = sine_floor(0.01, 0.8, 6.38, 2.0, 1e-3);
    let e = match run(src, &floor, whole(&floor), &|_, _| 1.0) {
        Err(e) => e,
        Ok(v) => panic!("{src} was accepted: {:?}", v.0),
    };
    assert!(e.message.contains(words), "{src}: {}", e.message);
    assert_eq!(e.col, col, "{src}: {}", e.message);
    let shown = e.to_string();
    let lines: Vec<&str> = shown.lines().collect();
    assert_eq!(lines.len(), 3, "{shown}");
    assert_eq!(lines[1], format!("    {src}"));
    assert_eq!(lines[2], format!("    {}^", " ".repeat(col)));
}

#[test]
fn every_error_points_at_the_bad_token() {
    for (src, words, col) in [
        (
            "rms(a1",
            "expected ')' after the arguments of rms, found the end",
            6,
        ),
        (
            "rms(a1 a2)",
            "expected ')' after the arguments of rms, found 'a2'",
            7,
        ),
        (
            "1.5*peak(a1) +",
            "expected a number, a metric such as peak(a1), or '('",
            14,
        ),
        ("1.5*max(a1)", "'a1' is a signal, not a number", 8),
        (
            "1.5 peak(a1)",
            "expected an operator (+ - * / ^) or the end",
            4,
        ),
        ("x*peak(a1)", "'x' is a signal, not a number", 0),
        ("peak(a1))", "this ')' closes no '('", 8),
        ("(peak(a1)", "expected ')' to close the '(' at column 1", 9),
        ("foo(a1)", "unknown function 'foo'", 0),
        ("peak", "expected '(' after peak", 4),
        ("peak()", "expected a signal", 5),
        ("peak(1)", "expected a signal", 5),
        ("rms(wk(a1)", "expected ')' after the arguments of rms", 10),
        (
            "rms(wk a1)",
            "expected ')' after the arguments of rms, found 'a1'",
            7,
        ),
        ("rms(wk(a1, a2))", "expected ')' after the signal of wk", 9),
        ("rms(wk(wd(a1)))", "a signal takes one weighting", 7),
        ("rms(wq(a1))", "'wq' is not a weighting", 4),
        ("seat(wk(a1))", "seat applies the Wk weighting itself", 5),
        ("wk(a1)", "a weighted signal wk(...) is not a number", 0),
        ("rms(a1, from 1)", "expected '=' after from", 13),
        ("rms(a1, from=x)", "expected a time in seconds", 13),
        ("rms(a1, from=-1)", "expected a time in seconds", 13),
        ("rms(a1, upto=1)", "expected from=T or to=T", 8),
        ("rms(a1, from=1, from=2)", "from is given twice", 16),
        ("rms(a1, from=2, to=1)", "from=2 is not before to=1", 0),
        (
            "peak(exc.q)",
            "'exc.q' is not a signal of the excitation",
            5,
        ),
        ("1e*peak(a1)", "expected the exponent's digits after 'e'", 1),
        (
            "2x",
            "expected an operator after the number 2, found 'x'",
            1,
        ),
        ("peak(a1) # 2", "unexpected character '#'", 9),
        ("peak(a1) == 2", "'==' is not an operator", 9),
        (
            "peak(a1) <= 2",
            "a comparison ('<=') belongs in a constraint",
            9,
        ),
        ("peak(\"a1)", "expected the closing '\"'", 5),
        ("min(peak(a1))", "min takes two or more arguments", 0),
        ("abs(1, 2)", "abs takes one argument, not 2", 0),
        ("max(1; 2)", "unexpected character ';'", 5),
        (
            "max(1 2)",
            "expected ',' or ')' after an argument of max",
            6,
        ),
        ("peak(a[)", "expected an index such as [1]", 6),
        // Resolved against the FMU, the floor and the window.
        (
            "1 + peak(a11)",
            "the FMU has no Real output, calculated parameter or parameter \"a11\"; close names: a1",
            9,
        ),
        (
            "rms(wk(zzz_q))",
            "the FMU has no Real output, calculated parameter or parameter \"zzz_q\"; it has a1, a2",
            4,
        ),
        (
            "rms(a1, to=3)",
            "the window of rms(a1, to=3): it ends at 3 s, after the run ends at 2 s",
            0,
        ),
        (
            "2*peak(a1, from=1.0001, to=1.0009)",
            "holds fewer than two communication points",
            2,
        ),
        ("mtvv(a1, from=1.5)", "expected a window of at least 1 s", 0),
    ] {
        fails(src, words, col);
    }
}

#[test]
fn a_coarse_step_for_a_weighting_is_refused_at_the_weighting() {
    let floor = sine_floor(0.01, 0.8, 6.38, 2.0, 0.002);
    let e = Expr::parse("peak(a1) + rms(wk(a_se))").unwrap();
    let err = Plan::new(&[&e], &observable(), &floor, whole(&floor)).unwrap_err();
    assert_eq!(err.col, 15);
    assert!(
        err.message.contains("wk at communication step 0.002 s"),
        "{}",
        err.message
    );
    assert!(
        err.message.contains("expected a step of at most"),
        "{}",
        err.message
    );
}

#[test]
fn seat_on_a_still_floor_is_refused() {
    let mut still = sine_floor(0.01, 0.8, 6.38, 2.0, 1e-3);
    still.a.iter_mut().for_each(|a| *a = 0.0);
    let e = Expr::parse("seat(a_se)").unwrap();
    let err = Plan::new(&[&e], &observable(), &still, whole(&still)).unwrap_err();
    assert!(err.message.contains("SEAT is undefined"), "{}", err.message);
}

#[test]
fn the_full_message_shows_the_expression_and_a_caret() {
    let e = Expr::parse("1.5*peak(a1) + rms(a2").unwrap_err();
    assert_eq!(
        e.to_string(),
        "expected ')' after the arguments of rms, found the end of the expression (column 22)\n    1.5*peak(a1) + rms(a2\n                         ^"
    );
}

#[test]
fn a_comparison_parses_both_sides() {
    let (l, cmp, r) = Expr::parse_comparison("peak(ssws) <= 0.04").unwrap();
    assert_eq!(l.to_string(), "peak(ssws)");
    assert_eq!(cmp, Cmp::Le);
    assert_eq!(r.to_string(), "0.04");
    let (_, cmp, _) = Expr::parse_comparison("rms(wk(a1)) >= 2*peak(x1)").unwrap();
    assert_eq!(cmp, Cmp::Ge);
    let e = Expr::parse_comparison("peak(ssws) 0.04").unwrap_err();
    assert!(e.message.contains("expected an operator"), "{}", e.message);
    let e = Expr::parse_comparison("peak(ssws)").unwrap_err();
    assert!(e.message.contains("expected '<=' or '>='"), "{}", e.message);
}

#[test]
fn the_weighted_signals_are_distinct_in_first_use_order_and_seat_adds_its_two() {
    let e = Expr::parse(
        "rms(wk(a1)) + vdv(wk(a1), from=1) + seat(a_se) + peak(x1) + rms(wd(\"der(x)\")) + mtvv(wf(exc.a)) + rms(wk(a_se))",
    )
    .unwrap();
    let got: Vec<String> = e.weighted_signals().iter().map(|s| s.to_string()).collect();
    assert_eq!(
        got,
        [
            "wk(a1)",
            "wk(a_se)",
            "wk(exc.a)",
            "wd(\"der(x)\")",
            "wf(exc.a)"
        ]
    );
    assert!(Expr::parse("1.5*peak(a1) + rms(exc.a)")
        .unwrap()
        .weighted_signals()
        .is_empty());
}

/// The pairs of signals a metric's signal adds or subtracts (whose units must agree) are
/// found at any depth, under a product or a negation as well as at the top.
#[test]
fn summed_signals_are_found_inside_products_and_negations() {
    use crate::expr::ast::Source;
    let pairs = |src: &str| -> Vec<(String, String)> {
        let e = Expr::parse(src).unwrap();
        let mut calls = vec![];
        e.root.metric_calls(&mut calls);
        let name = |s: &Source| match s {
            Source::Var(n) => n.clone(),
            other => format!("{other:?}"),
        };
        calls[0]
            .signal
            .source
            .summed()
            .into_iter()
            .map(|(a, b)| (name(a), name(b)))
            .collect()
    };
    let p = |a: &str, b: &str| (a.to_string(), b.to_string());
    assert_eq!(pairs("rms(y1 - y2)"), [p("y1", "y2")]);
    assert_eq!(pairs("rms(2*(y1 - y2))"), [p("y1", "y2")]);
    assert_eq!(pairs("rms(-(y3 + y4))"), [p("y3", "y4")]);
    assert_eq!(pairs("rms(y1*y2)"), []);
}

/// Metrics asked for before any point came (a simulation that failed at once) are those of
/// the accumulators at rest, recorded or taken at once alike, and nothing panics.
#[test]
fn metrics_before_any_point_are_those_at_rest() {
    let floor = sine_floor(0.01, 0.8, 6.38, 0.01, 1e-3);
    let e = Expr::parse("rms(wk(a1)) + peak(a2) + vdv(a1 - x1)").unwrap();
    let (plan, _) = Plan::new(&[&e], &observable(), &floor, whole(&floor)).unwrap();
    let bits = |m: Vec<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(plan.start().metrics()),
        bits(plan.start_as(false, 0).metrics())
    );
}
