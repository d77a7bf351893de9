//! The optimiser on the built seat.fmu, checked against a brute-force scan done here and
//! against the paper's published optima, and on an objective whose interior optimum is known
//! in closed form; determinism across thread counts; failures counted. (The scan runs the
//! same simulation as the GA; tests/test_optimiser_reference.py checks that simulation, and
//! the paper studies' optima, against an independent exact solution.)

mod common;
use optimiser::cli::{Args, Config};
use optimiser::evaluate::Pool;
use optimiser::fmu::Fmu;
use optimiser::run::{run_study, StudyResult};
use optimiser::study::Study;
use std::sync::Arc;

fn paper_studies(extra: impl FnOnce(&mut Args)) -> (Arc<Fmu>, Vec<Study>) {
    let mut args = Args {
        fmu: Some(common::seat_fmu()),
        ..Default::default()
    };
    extra(&mut args);
    let config = Config::from_args(args).unwrap();
    (Arc::new(Fmu::open(&config.fmu).unwrap()), config.studies)
}

/// The objective over a grid of (k_se, c_se), refined twice around the best cell.
fn brute_force(fmu: &Arc<Fmu>, study: &Study) -> (f64, Vec<f64>) {
    let problem = optimiser::run::problem(fmu, study, false).unwrap();
    let mut pool = Pool::new(Arc::new(problem), 2);
    let (mut lo, mut hi) = (
        study.params.iter().map(|p| p.lo).collect::<Vec<_>>(),
        study.params.iter().map(|p| p.hi).collect::<Vec<_>>(),
    );
    let (bounds_lo, bounds_hi) = (lo.clone(), hi.clone());
    let mut best = (f64::INFINITY, vec![]);
    for n in [30, 15, 15] {
        let axis = |k: usize| {
            (0..=n)
                .map(move |i| i as f64 / n as f64)
                .map(move |f| (k, f))
        };
        let mut grid = vec![];
        for (_, a) in axis(0) {
            for (_, b) in axis(1) {
                grid.push(vec![
                    lo[0] + a * (hi[0] - lo[0]),
                    lo[1] + b * (hi[1] - lo[1]),
                ]);
            }
        }
        for (x, r) in grid.iter().zip(pool.evaluate(&grid)) {
            let f = r.unwrap().objective;
            if f < best.0 {
                best = (f, x.clone());
            }
        }
        // The next grid spans the cells around the best point, inside the bounds.
        for k in 0..2 {
            let cell = (hi[k] - lo[k]) / n as f64;
            lo[k] = (best.1[k] - cell).max(bounds_lo[k]);
            hi[k] = (best.1[k] + cell).min(bounds_hi[k]);
        }
    }
    best
}

fn check_against_brute_force_and_paper(r: &StudyResult, fmu: &Arc<Fmu>, study: &Study) {
    let (brute, at) = brute_force(fmu, study);
    let ga = r.optimum.objective;
    let paper = r.reference.as_ref().unwrap().objective;
    println!(
        "{}: GA {ga:.6} at {:?}; brute force {brute:.6} at {at:?}; paper's optimum {paper:.6}; {} simulations",
        study.name,
        r.optimum.params.iter().map(|p| p.value).collect::<Vec<_>>(),
        r.simulations
    );
    assert!(
        ga <= brute * 1.005,
        "{}: GA {ga} is more than 0.5 % above brute force {brute}",
        study.name
    );
    assert!(
        ga < paper,
        "{}: GA {ga} is not below the paper's optimum {paper}",
        study.name
    );
    // The optimum is inside the bounds.
    for (p, v) in study.params.iter().zip(&r.optimum.params) {
        assert!((p.lo..=p.hi).contains(&v.value));
    }
}

#[test]
fn paper_studies_beat_brute_force_within_half_a_percent_and_the_papers_optimum() {
    let (fmu, studies) = paper_studies(|_| {});
    assert_eq!(
        studies.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
        ["sine", "step"]
    );
    for study in &studies {
        let r = run_study(fmu.clone(), study, 2, false, |_| {}).unwrap();
        assert_eq!(r.failures, 0);
        check_against_brute_force_and_paper(&r, &fmu, study);
        // The passive seat is the FMU's start values.
        let passive = r.passive.as_ref().unwrap();
        assert_eq!(passive.params[0].value, 19600.0);
        assert!(r.optimum.objective < passive.objective);
    }
}

/// Beside the paper's studies, whose optima lie on a corner of the bounds: an objective whose
/// minimiser is inside the bounds and known in closed form, through the FMU and the
/// expression language. `sag = m_susp g / k_se` is a calculated parameter of seat.fmu and
/// `c_se` a parameter, so `(peak(sag)/0.04 - 1)^2 + (peak(c_se)/300 - 1)^2` is 0 exactly at
/// `k_se = m_susp g / 0.04`, `c_se = 300`, with `m_susp` the sum of Table 1's masses. The
/// paper's GA settings, 10 seeds: each within 1e-3 (relative) of it. A search no better than
/// its 3500 or so random draws would land there with a probability of about 4e-4.
#[test]
fn the_ga_finds_an_interior_optimum_known_in_closed_form() {
    let (fmu, studies) = paper_studies(|a| {
        a.excitation = vec!["sine".into()];
        a.objective = vec!["(peak(sag)/0.04 - 1)^2 + (peak(c_se)/300 - 1)^2".into()];
        a.stop_time = Some(0.01);
    });
    let m_susp = 15.0 + 5.55 + 6.94 + 33.33 + 1.389 + 0.4629 + 6.02 + 27.7;
    let (k_star, c_star) = (m_susp * 9.80665 / 0.04, 300.0);
    for seed in 1..=10 {
        let mut study = studies[0].clone();
        study.seed = seed;
        let r = run_study(fmu.clone(), &study, 2, false, |_| {}).unwrap();
        let (k, c) = (r.optimum.params[0].value, r.optimum.params[1].value);
        println!(
            "seed {seed}: k_se {k} ({:+.1e}), c_se {c} ({:+.1e}), objective {:.1e}, {} simulations",
            k / k_star - 1.0,
            c / c_star - 1.0,
            r.optimum.objective,
            r.simulations
        );
        assert!(
            (k / k_star - 1.0).abs() < 1e-3 && (c / c_star - 1.0).abs() < 1e-3,
            "seed {seed}: ({k}, {c}), the optimum is ({k_star}, {c_star})"
        );
        assert!(r.on_bounds.is_empty(), "{:?}", r.on_bounds);
    }
}

#[test]
fn same_seed_same_result_whatever_the_thread_count() {
    let (fmu, studies) = paper_studies(|a| {
        a.excitation = vec!["hump".into()];
        a.mutation_rate = Some(0.3);
        a.generations = Some(30);
    });
    let run = |threads| run_study(fmu.clone(), &studies[0], threads, false, |_| {}).unwrap();
    let (one, two, four) = (run(1), run(2), run(4));
    for other in [&two, &four] {
        assert_eq!(
            one.optimum
                .params
                .iter()
                .map(|p| p.value.to_bits())
                .collect::<Vec<_>>(),
            other
                .optimum
                .params
                .iter()
                .map(|p| p.value.to_bits())
                .collect::<Vec<_>>()
        );
        assert_eq!(
            one.optimum.objective.to_bits(),
            other.optimum.objective.to_bits()
        );
        let bests = |r: &StudyResult| {
            r.records
                .iter()
                .map(|g| (g.best.to_bits(), g.mean.to_bits()))
                .collect::<Vec<_>>()
        };
        assert_eq!(bests(&one), bests(other));
        assert_eq!(one.simulations, other.simulations);
    }
    // And another seed goes another way.
    let mut s = studies[0].clone();
    s.seed = 2;
    let other = run_study(fmu.clone(), &s, 2, false, |_| {}).unwrap();
    assert_ne!(one.records[1].mean, other.records[1].mean);
}

#[test]
fn failed_evaluations_are_counted_and_the_run_goes_on() {
    // Negative masses are refused by the FMU (fmi2SetReal returns fmi2Error).
    let (fmu, studies) = paper_studies(|a| {
        a.excitation = vec!["sine".into()];
        a.params = vec!["m_se=-5..30".into(), "c_se=50..1000".into()];
        a.generations = Some(10);
        a.mutation_rate = Some(0.3);
    });
    let r = run_study(fmu, &studies[0], 2, false, |_| {}).unwrap();
    assert!(r.failures > 0, "some candidates have m_se <= 0");
    assert!(
        r.failure_examples[0].contains("fmi2SetReal returned fmi2Error"),
        "{:?}",
        r.failure_examples
    );
    assert!(
        r.failure_examples[0].contains("m_se = -"),
        "{:?}",
        r.failure_examples
    );
    assert!(r.optimum.objective.is_finite());
    assert!(r.optimum.params[0].value > 0.0);
}

/// A pool of threads hands back each candidate's own outcome, in candidate order, batch
/// after batch (of every size, empty and with repeats), whichever thread ran it: against the
/// same simulations run one after the other on one instance made here.
#[test]
fn a_pools_outcomes_are_each_candidates_own_in_order_batch_after_batch() {
    let (fmu, studies) = paper_studies(|a| a.stop_time = Some(0.3));
    let problem = Arc::new(optimiser::run::problem(&fmu, &studies[0], false).unwrap());
    let mut inst = optimiser::fmu::Instance::new(&fmu, "alone", false).unwrap();
    let mut alone = |x: &[f64]| {
        let r = problem.simulate(&mut inst, x);
        inst.reset().unwrap();
        r
    };
    let mut pool = Pool::new(problem.clone(), 3);
    let design = |i: usize| vec![6000.0 + 2900.0 * i as f64, 77.0 + 9.5 * i as f64];
    let batches: Vec<Vec<Vec<f64>>> = vec![
        (0..7).map(design).collect(),
        vec![],
        vec![design(11)],
        // Repeats, and a candidate of the wrong length (its error in its place).
        vec![design(3), vec![1.0], design(12), design(3), design(0)],
    ];
    for batch in &batches {
        let got = pool.evaluate(batch);
        assert_eq!(got.len(), batch.len());
        for (x, g) in batch.iter().zip(got) {
            assert_eq!(g, alone(x), "at {x:?}");
        }
    }
}
