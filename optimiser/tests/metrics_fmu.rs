//! The metrics of an objective on seat.fmu equal those computed here from the same run's
//! time histories with plain loops (windows by time, trapezoids, a brute-force running rms),
//! so the plumbing (which output feeds which statistic, filter and window) is checked end
//! to end; the filters themselves are checked against ISO 2631-1 in the unit tests.

mod common;
use optimiser::comfort::Weighting;
use optimiser::drive::{Binding, Drive};
use optimiser::evaluate::Problem;
use optimiser::excitation::{Excitation, Floor};
use optimiser::expr::Window;
use optimiser::fmu::{Fmu, Instance};
use optimiser::objective::Objective;
use std::sync::Arc;

const SRC: &str = "peak(a1, from=0.5) + 0.3*rms(x1) - vdv(a_se, to=4) / 7 \
                   + crest(a1, from=1.25, to=3.5) + mtvv(a_se) + 2*rms(wk(a1), from=0.5) \
                   + seat(a_se, from=0.5) + vdv(wk(exc.a)) + max(peak(exc.v), rms(wd(x1))) \
                   + abs(peak(ssws)) ^ 2";

#[test]
fn metrics_on_seat_fmu_equal_a_computation_from_its_time_histories() {
    let fmu = Arc::new(Fmu::open(&common::seat_fmu()).unwrap());
    let excitation = Excitation::parse("sine:a=0.025,d=0.8,v=6.38").unwrap();
    let (stop, h) = (4.5, 1e-3);
    let floor = Floor::sample(&excitation, stop, h).unwrap();
    let window = Window {
        from: 0.25,
        to: stop,
    };
    let params = vec!["k_se".to_string(), "c_se".to_string()];
    let objective = Objective::parse(SRC).unwrap();
    let problem = Problem::new(
        fmu.clone(),
        &params,
        std::slice::from_ref(&objective),
        &[],
        floor.clone(),
        &Drive {
            // seat.fmu's default bindings (an FMU's default studies give them on the CLI).
            inputs: vec![
                Binding::parse("x_b=x").unwrap(),
                Binding::parse("v_b=v").unwrap(),
            ],
            set: vec![],
            floor: true,
        },
        window,
        false,
    )
    .unwrap();
    let x = [23456.0, 345.0];
    let mut inst = Instance::new(&fmu, "metrics", false).unwrap();
    let e = problem.simulate(&mut inst, &x).unwrap();
    inst.reset().unwrap();
    let names: Vec<String> = ["a1", "x1", "a_se", "ssws"].map(String::from).to_vec();
    let cols = problem.trace(&mut inst, &x, &names).unwrap();
    let (a1, x1, a_se, ssws) = (&cols[0], &cols[1], &cols[2], &cols[3]);

    // Plain computations over the samples with from ≤ t_k ≤ to.
    let range = |from: f64, to: f64| {
        let k0 = (from / h - 1e-9).ceil() as usize;
        let k1 = (to / h + 1e-9).floor() as usize;
        k0..=k1
    };
    let peak = |y: &[f64], r: std::ops::RangeInclusive<usize>| {
        y[r].iter().fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let trapezoid = |z: &[f64]| z.iter().sum::<f64>() - 0.5 * (z[0] + z[z.len() - 1]);
    let rms = |y: &[f64], r: std::ops::RangeInclusive<usize>| {
        let z: Vec<f64> = y[r].iter().map(|v| v * v).collect();
        (trapezoid(&z) / (z.len() - 1) as f64).sqrt()
    };
    let vdv = |y: &[f64], r: std::ops::RangeInclusive<usize>| {
        let z: Vec<f64> = y[r].iter().map(|v| v.powi(4)).collect();
        (h * trapezoid(&z)).powf(0.25)
    };
    let mtvv = |y: &[f64], r: std::ops::RangeInclusive<usize>| {
        let (k0, k1) = (*r.start(), *r.end());
        let n = 1000;
        (k0..=k1)
            .map(|k| {
                let lo = k.saturating_sub(n - 1).max(k0);
                (y[lo..=k].iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt()
            })
            .fold(0.0, f64::max)
    };
    let weighted = |w: Weighting, y: &[f64]| -> Vec<f64> {
        let mut f = w.discretise(h).unwrap();
        y.iter().map(|&v| f.push(v)).collect()
    };
    let all = range(0.25, stop);
    let late = range(0.5, stop);
    let wk_a1 = weighted(Weighting::Wk, a1);
    let want = [
        ("peak(a1, from=0.5)", peak(a1, late.clone())),
        ("rms(x1)", rms(x1, all.clone())),
        ("vdv(a_se, to=4)", vdv(a_se, range(0.25, 4.0))),
        (
            "crest(a1, from=1.25, to=3.5)",
            peak(a1, range(1.25, 3.5)) / rms(a1, range(1.25, 3.5)),
        ),
        ("mtvv(a_se)", mtvv(a_se, all.clone())),
        ("rms(wk(a1), from=0.5)", rms(&wk_a1, late.clone())),
        (
            "seat(a_se, from=0.5)",
            100.0 * rms(&weighted(Weighting::Wk, a_se), late.clone())
                / rms(&weighted(Weighting::Wk, &floor.a), late.clone()),
        ),
        (
            "vdv(wk(exc.a))",
            vdv(&weighted(Weighting::Wk, &floor.a), all.clone()),
        ),
        ("peak(exc.v)", peak(&floor.v, all.clone())),
        (
            "rms(wd(x1))",
            rms(&weighted(Weighting::Wd, x1), all.clone()),
        ),
        ("peak(ssws)", peak(ssws, all.clone())),
    ];
    assert_eq!(
        objective.metric_labels(),
        want.iter().map(|(l, _)| l.to_string()).collect::<Vec<_>>()
    );
    for ((label, v), got) in want.iter().zip(&e.metrics) {
        assert!(
            (got - v).abs() <= 1e-9 * v.abs(),
            "{label}: {got} vs {v} computed from the traces"
        );
    }
    let m = &e.metrics;
    let hand = m[0] + 0.3 * m[1] - m[2] / 7.0
        + m[3]
        + m[4]
        + 2.0 * m[5]
        + m[6]
        + m[7]
        + m[8].max(m[9])
        + m[10].abs().powi(2);
    assert!((e.objective - hand).abs() <= 1e-12 * hand.abs());
    assert_eq!(e.terms.len(), 10);
    assert!((e.terms.iter().sum::<f64>() - e.objective).abs() <= 1e-12 * e.objective.abs());
    assert_eq!(objective.term_labels()[2], "-vdv(a_se, to=4)/7");
    assert!((e.terms[2] + m[2] / 7.0).abs() <= 1e-15 * m[2]);
}

#[test]
fn the_floor_acceleration_is_the_derivative_of_its_velocity() {
    // Analytic a against central differences of the analytic v (error h²/6 · |d³v/dt³|),
    // away from the instants where a jumps (the hump's end, the step's end of rise).
    let h = 1e-3;
    for (spec, jump) in [
        ("sine:a=0.025,d=0.8,v=6.38", None),
        ("hump:a=0.025,d=0.8,v=6.38", Some(0.8 / 6.38)),
        ("step:height=0.02,rise=0.05", Some(0.05)),
    ] {
        let f = Floor::sample(&Excitation::parse(spec).unwrap(), 1.0, h).unwrap();
        let scale = f.a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 1.0, "{spec}");
        for k in 1..f.v.len() - 1 {
            let t = k as f64 * h;
            if jump.is_some_and(|j: f64| (t - j).abs() <= 1.5 * h) {
                continue;
            }
            let d = (f.v[k + 1] - f.v[k - 1]) / (2.0 * h);
            assert!(
                (d - f.a[k]).abs() < 2e-3 * scale,
                "{spec} at t = {t}: {d} vs {}",
                f.a[k]
            );
        }
    }
}

#[test]
fn the_window_comes_from_the_flag_or_the_study_file_and_narrows_every_metric() {
    use optimiser::cli::{Args, Config};
    let config = |window: Option<&str>, file: Option<&str>| {
        let dir = tempfile::tempdir().unwrap();
        let study = file.map(|text| {
            let p = dir.path().join("study.toml");
            std::fs::write(&p, text).unwrap();
            p
        });
        Config::from_args(Args {
            fmu: Some(common::seat_fmu()),
            window: window.map(String::from),
            study,
            ..Default::default()
        })
    };
    let whole = config(None, None).unwrap();
    assert_eq!(
        whole.studies[0].simulation.window,
        Window { from: 0.0, to: 5.0 }
    );
    assert!(whole.studies[0].published.is_some());
    let late = config(Some("0.5.."), None).unwrap();
    assert_eq!(
        late.studies[1].simulation.window,
        Window { from: 0.5, to: 5.0 }
    );
    // Not the paper's study any more: its numbers are over the whole run.
    assert!(late.studies[0].published.is_none());
    let file = config(None, Some("window = \"1..4\"\n")).unwrap();
    assert_eq!(
        file.studies[0].simulation.window,
        Window { from: 1.0, to: 4.0 }
    );
    let both = config(Some("..2"), Some("window = \"1..4\"\n")).unwrap();
    assert_eq!(
        both.studies[0].simulation.window,
        Window { from: 0.0, to: 2.0 }
    );
    let e = config(Some("2..1"), None).unwrap_err().to_string();
    assert!(e.contains("--window \"2..1\": it is empty"), "{e}");

    // Narrowed, the peak of the passive seat's a_se leaves out the kick at t = 0.
    let fmu = Arc::new(Fmu::open(&common::seat_fmu()).unwrap());
    let peak = |study: &optimiser::study::Study| {
        let floor = Floor::sample(
            &study.simulation.excitation,
            study.simulation.stop_time,
            study.step,
        )
        .unwrap();
        let p = Problem::new(
            fmu.clone(),
            &["k_se".to_string(), "c_se".to_string()],
            std::slice::from_ref(&study.objective),
            &[],
            floor,
            &study.drive(),
            study.simulation.window,
            false,
        )
        .unwrap();
        let mut inst = Instance::new(&fmu, "w", false).unwrap();
        p.simulate(&mut inst, &[19600.0, 2156.0]).unwrap().metrics[2]
    };
    let (all, after) = (peak(&whole.studies[0]), peak(&late.studies[0]));
    assert!(all > 80.0 && after < 20.0, "{all} {after}");
}

#[test]
fn a_candidate_of_the_wrong_length_is_refused_by_name_not_by_a_panic() {
    let fmu = Arc::new(Fmu::open(&common::seat_fmu()).unwrap());
    let excitation = Excitation::parse("sine:a=0.013,d=0.7,v=5.1").unwrap();
    let floor = Floor::sample(&excitation, 0.2, 1e-3).unwrap();
    let params = vec!["k_se".to_string(), "c_se".to_string()];
    let problem = Problem::new(
        fmu.clone(),
        &params,
        &[Objective::parse("rms(a1)").unwrap()],
        &[],
        floor,
        &Drive {
            inputs: vec![
                Binding::parse("x_b=x").unwrap(),
                Binding::parse("v_b=v").unwrap(),
            ],
            set: vec![],
            floor: true,
        },
        Window { from: 0.0, to: 0.2 },
        false,
    )
    .unwrap();
    let mut inst = Instance::new(&fmu, "length", false).unwrap();
    for x in [&[17000.0][..], &[17000.0, 1900.0, 3.0][..], &[][..]] {
        let e = problem.simulate(&mut inst, x).unwrap_err();
        assert_eq!(
            e,
            format!("a candidate of {} values for 2 parameters", x.len())
        );
    }
    // The instance is untouched: the right length still simulates.
    assert!(
        problem
            .simulate(&mut inst, &[17000.0, 1900.0])
            .unwrap()
            .objective
            > 0.0
    );
}
