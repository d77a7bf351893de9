//! The GA, alone, on functions whose optimum is known: a sphere, the 2-D Rastrigin function
//! (many local minima), and a function whose optimum lies on a bound. Over 20 seeds each.
//!
//! With the paper's settings (MATLAB's uniform mutation rate 0.01) the population often
//! collapses before a smooth interior optimum is pinned down to 1e-3; the sphere and
//! Rastrigin runs therefore use a larger population and mutation rate, with the same operators.

use optimiser::ga::{minimise, Algorithm, Bounds, Fitness, Ga, Outcome, Settings};

fn run(
    f: impl Fn(&[f64]) -> f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    seed: u64,
    settings: Settings,
) -> Outcome {
    let ga = Ga::new(settings, Bounds::new(lo, hi).unwrap(), seed).unwrap();
    minimise(ga, |batch| batch.iter().map(|x| f(x)).collect(), |_| {})
}

/// Same operators as the paper's, more exploration.
fn exploring() -> Settings {
    Settings {
        population: 100,
        elite: 10,
        mutation_rate: 0.3,
        generations: 200,
        ..Settings::default()
    }
}

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

#[test]
fn sphere_reaches_its_minimum() {
    let mut worst: f64 = 0.0;
    for seed in 0..20 {
        let o = run(sphere, vec![-5.0; 3], vec![5.0; 3], seed, exploring());
        worst = worst.max(o.score);
        for v in &o.best {
            assert!((v - 1.0).abs() < 1e-3, "seed {seed}: {:?}", o.best);
        }
    }
    println!("sphere: worst best score over 20 seeds {worst:e}");
}

#[test]
fn rastrigin_finds_the_global_basin() {
    let mut hits = 0;
    for seed in 0..20 {
        let o = run(rastrigin, vec![-5.12; 2], vec![5.12; 2], seed, exploring());
        if o.score < 1e-3 && o.best.iter().all(|v| v.abs() < 1e-3) {
            hits += 1;
        }
    }
    assert_eq!(hits, 20, "global minimum found for {hits} of 20 seeds");
}

#[test]
fn optimum_on_a_bound_is_reached_exactly() {
    // Unconstrained minimum at (10, -3); inside [-5, 5]² it is (5, -3), on the bound x = 5.
    let f = |x: &[f64]| (x[0] - 10.0).powi(2) + (x[1] + 3.0).powi(2);
    for seed in 0..20 {
        let o = run(f, vec![-5.0; 2], vec![5.0; 2], seed, Settings::default());
        assert_eq!(o.best[0], 5.0, "seed {seed}: {:?}", o.best);
        assert!((o.best[1] + 3.0).abs() < 1e-3, "seed {seed}: {:?}", o.best);
    }
}

#[test]
fn same_seed_same_result_different_seed_different_path() {
    let a = run(
        rastrigin,
        vec![-5.12; 2],
        vec![5.12; 2],
        7,
        Settings::default(),
    );
    let b = run(
        rastrigin,
        vec![-5.12; 2],
        vec![5.12; 2],
        7,
        Settings::default(),
    );
    assert_eq!(a.best, b.best);
    assert_eq!(
        a.records.iter().map(|r| r.best).collect::<Vec<_>>(),
        b.records.iter().map(|r| r.best).collect::<Vec<_>>()
    );
    let c = run(
        rastrigin,
        vec![-5.12; 2],
        vec![5.12; 2],
        8,
        Settings::default(),
    );
    assert_ne!(a.records[1].mean, c.records[1].mean);
}

#[test]
fn counts_and_termination() {
    let s = Settings {
        stall_generations: 1000,
        ..Settings::default()
    };
    let o = run(sphere, vec![-5.0; 2], vec![5.0; 2], 1, s);
    // 50 initial, then 45 children a generation for 100 generations.
    assert_eq!(o.evaluations, 50 + 100 * 45);
    assert_eq!(o.generations, 100);
    assert_eq!(o.records.len(), 101);
    assert!(o.termination.to_string().contains("generation limit (100)"));
    // The best never gets worse: the elite survive.
    for w in o.records.windows(2) {
        assert!(w[1].best <= w[0].best);
    }
    // A flat function stalls after the stall window.
    let o = run(|_| 1.0, vec![0.0], vec![1.0], 1, Settings::default());
    assert_eq!(o.generations, 50);
    assert!(
        o.termination.to_string().contains("stalled"),
        "{}",
        o.termination
    );
}

#[test]
fn failed_candidates_score_infinity_and_the_run_goes_on() {
    let f = |x: &[f64]| if x[0] > 0.0 { f64::NAN } else { sphere(x) };
    let o = run(f, vec![-5.0, -5.0], vec![5.0, 5.0], 3, Settings::default());
    assert!(o.score.is_finite());
    assert!(o.best[0] <= 0.0);
}

#[test]
fn elitism_keeps_the_best_individuals() {
    let bounds = Bounds::new(vec![-5.0; 2], vec![5.0; 2]).unwrap();
    let mut ga = Ga::new(Settings::default(), bounds, 4).unwrap();
    let pop = ga.ask();
    let scores: Vec<f64> = pop.iter().map(|x| sphere(x)).collect();
    ga.tell(scores.iter().map(|&s| Fitness::of(s)).collect());
    let mut order: Vec<usize> = (0..50).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let children = ga.ask();
    assert_eq!(children.len(), 45);
    assert!(children.iter().all(|c| ga.bounds().contains(c)));
    ga.tell(children.iter().map(|x| Fitness::of(sphere(x))).collect());
    let (next, _) = ga.population();
    for (k, &i) in order[..5].iter().enumerate() {
        assert_eq!(next[k], pop[i], "elite {k}");
    }
}

#[test]
fn settings_are_checked_by_name() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    for (s, words) in [
        (
            Settings {
                elite: 50,
                ..Settings::default()
            },
            "elite = 50",
        ),
        (
            Settings {
                population: 1,
                ..Settings::default()
            },
            "population = 1",
        ),
        (
            Settings {
                crossover_fraction: 1.5,
                ..Settings::default()
            },
            "crossover-fraction = 1.5",
        ),
        (
            Settings {
                mutation_rate: -0.1,
                ..Settings::default()
            },
            "mutation-rate = -0.1",
        ),
    ] {
        let e = Ga::new(s, bounds.clone(), 1).err().unwrap().to_string();
        assert!(e.contains(words), "{e}");
    }
    let e = Bounds::new(vec![2.0], vec![1.0]).unwrap_err().to_string();
    assert!(e.contains("2..1"), "{e}");
}
