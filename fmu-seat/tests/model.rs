//! The model's mathematics, checked against independent computations: the paper's equations
//! typed in again, a static solve, a fine-step RK4 integrator, the semigroup property of the
//! exact step, and a second eigenvalue method; each for Table 1 and for parameter sets with
//! every value its own random number (`test-support/src/paper.rs`: the label of a failure names the
//! seed, and `SEAT_TEST_SEED=N` adds one).

use nalgebra::{DMatrix, SMatrix, SVector};
use paper::{paper_accelerations, param_sets, table1};
use seat::description::start_params;
use seat::model::*;
use test_support::paper;

type V16 = SVector<f64, 16>;

/// The exact step map, which these parameters must always have.
fn discrete(sys: &System, h: f64) -> Discrete {
    Discrete::new(sys, h).expect("the exact discretisation")
}

/// A reproducible spread of values (no RNG crate needed for a handful of numbers).
fn pseudo(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

#[test]
fn start_values_are_the_papers_table_1() {
    assert_eq!(start_params(), table1());
}

#[test]
fn matrices_symmetric_and_positive_definite() {
    for (label, p) in param_sets() {
        for (name, m) in [
            ("M", mass_matrix(&p)),
            ("K", stiffness_matrix(&p)),
            ("C", damping_matrix(&p)),
        ] {
            assert_eq!(m, m.transpose(), "{label}: {name} is not symmetric");
            let eig = m.symmetric_eigen().eigenvalues;
            let min = eig.min();
            // The seat's link to the floor makes K and C definite, not only semidefinite.
            assert!(min > 0.0, "{label}: {name} has eigenvalue {min}");
        }
        // Without the floor link, the free body has exactly one rigid mode (eigenvalue 0).
        let mut free = p;
        free.k_se = 0.0;
        let eig = stiffness_matrix(&free).symmetric_eigen().eigenvalues;
        let zeros = eig.iter().filter(|e| e.abs() < 1e-6 * eig.max()).count();
        assert_eq!(zeros, 1, "{label}: free body stiffness eigenvalues {eig}");
        assert!(eig.min() > -1e-6 * eig.max());
    }
}

#[test]
fn state_space_matches_the_papers_equations() {
    for (label, p) in param_sets() {
        let sys = System::new(&p);
        for seed in 0..20 {
            let r = pseudo(18, seed);
            let x: [f64; 8] = std::array::from_fn(|i| 0.01 * r[i]);
            let v: [f64; 8] = std::array::from_fn(|i| 0.1 * r[8 + i]);
            let (xb, vb) = (0.01 * r[16], 0.1 * r[17]);
            let mut z = V16::zeros();
            for i in 0..8 {
                z[i] = x[i];
                z[8 + i] = v[i];
            }
            let u = InputVec::new(xb, vb);
            let dz = sys.derivative(&z, &u);
            let want = paper_accelerations(&p, &x, &v, xb, vb);
            for i in 0..8 {
                assert!((dz[i] - v[i]).abs() < 1e-15);
                let tol = 1e-12 * want[i].abs().max(1.0);
                assert!(
                    (dz[8 + i] - want[i]).abs() < tol,
                    "{label}: dof {i}: {} vs {}",
                    dz[8 + i],
                    want[i]
                );
                assert!((sys.output(Output::A(i), &z, &u) - want[i]).abs() < tol);
            }
            let ssws = sys.output(Output::Ssws, &z, &u);
            assert!((ssws - (x[0] - xb)).abs() < 1e-15);
            let fb = sys.output(Output::Fb, &z, &u);
            let want_fb = p.k_se * (x[0] - xb) + p.c_se * (v[0] - vb);
            assert!((fb - want_fb).abs() < 1e-9 * want_fb.abs().max(1.0));
        }
    }
}

#[test]
fn constant_floor_displacement_is_carried_by_every_mass() {
    for (label, p) in param_sets() {
        let xb = 0.013;
        // Static solve K x = F_x x_b, by LU, independent of the dynamics.
        let f = input_matrix(&p).column(0) * xb;
        let x = stiffness_matrix(&p).lu().solve(&f).unwrap();
        for i in 0..8 {
            assert!(
                (x[i] - xb).abs() < 1e-14,
                "{label}: static x[{i}] = {}",
                x[i]
            );
        }
        // And dynamically: from rest at 0 the motion settles there.
        let mut seat = Seat::new(p).unwrap();
        seat.set_input(0, xb);
        for _ in 0..3000 {
            seat.step(0.01).unwrap();
        }
        for i in 0..8 {
            assert!(
                (seat.state()[i] - xb).abs() < 1e-12,
                "{label}: x[{i}] = {}",
                seat.state()[i]
            );
            assert!(seat.state()[8 + i].abs() < 1e-10);
            assert!(seat.output(Output::A(i)).abs() < 1e-8);
        }
    }
}

/// Classical RK4 on `ż = A z + B u(t)`, `n` substeps over `h`, with `A`, `B` from the
/// paper's equations as typed here (not the model's matrices).
fn rk4(p: &Params, z: V16, u: impl Fn(f64) -> InputVec, h: f64, n: usize) -> V16 {
    let f = |z: &V16, u: &InputVec| {
        let x: [f64; 8] = std::array::from_fn(|i| z[i]);
        let v: [f64; 8] = std::array::from_fn(|i| z[8 + i]);
        let a = paper_accelerations(p, &x, &v, u[0], u[1]);
        let mut d = V16::zeros();
        for i in 0..8 {
            d[i] = v[i];
            d[8 + i] = a[i];
        }
        d
    };
    let dt = h / n as f64;
    let mut z = z;
    for k in 0..n {
        let t = k as f64 * dt;
        let k1 = f(&z, &u(t));
        let k2 = f(&(z + k1 * (dt / 2.0)), &u(t + dt / 2.0));
        let k3 = f(&(z + k2 * (dt / 2.0)), &u(t + dt / 2.0));
        let k4 = f(&(z + k3 * dt), &u(t + dt));
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    }
    z
}

fn rel_err(a: &V16, b: &V16) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn zero_order_hold_step_agrees_with_fine_rk4() {
    for (label, p) in param_sets() {
        let h = 1e-3;
        let mut seat = Seat::new(p).unwrap();
        let mut z = V16::zeros();
        // A floor held piecewise constant: a sampled sine, as a master gives it.
        for k in 0..200 {
            let t = k as f64 * h;
            let u = InputVec::new(0.025 * (25.0 * t).sin(), 0.625 * (25.0 * t).cos());
            seat.set_input(0, u[0]);
            seat.set_input(1, u[1]);
            seat.step(h).unwrap();
            z = rk4(&p, z, |_| u, h, 200);
            let err = rel_err(seat.state(), &z);
            assert!(err < 1e-8, "{label}: step {k}: relative error {err}");
        }
    }
}

#[test]
fn first_order_hold_step_agrees_with_fine_rk4() {
    for (label, p) in param_sets() {
        let h = 2e-3;
        let mut seat = Seat::new(p).unwrap();
        let mut z = V16::zeros();
        for k in 0..100 {
            let t0 = k as f64 * h;
            // Piecewise-linear floor: value and slope at the start of each step.
            let u0 = InputVec::new(0.02 * (30.0 * t0).sin(), 0.6 * (30.0 * t0).cos());
            let du = InputVec::new(0.6 * (30.0 * t0).cos(), -18.0 * (30.0 * t0).sin());
            seat.set_input(0, u0[0]);
            seat.set_input(1, u0[1]);
            seat.set_input_derivative(0, du[0]);
            seat.set_input_derivative(1, du[1]);
            seat.step(h).unwrap();
            z = rk4(&p, z, |t| u0 + du * t, h, 400);
            let err = rel_err(seat.state(), &z);
            assert!(err < 1e-8, "{label}: step {k}: relative error {err}");
            // The held input has moved along its ramp to the step's end.
            assert!((seat.inputs() - (u0 + du * h)).norm() < 1e-15);
        }
    }
}

#[test]
fn exact_steps_compose_whatever_the_step_size() {
    // An exact discretisation has Φ(a+b) = Φ(a)Φ(b); for a ramp input, two half steps
    // equal one full one. A truncated method would fail at 1e-12.
    for (label, p) in param_sets() {
        let mut z0 = V16::zeros();
        for (i, r) in pseudo(16, 7).into_iter().enumerate() {
            z0[i] = 0.01 * r;
        }
        let (u0, du) = (InputVec::new(0.01, -0.2), InputVec::new(0.3, 4.0));
        let run = |steps: &[f64]| {
            let mut s = Seat::new(p).unwrap();
            s.set_state(z0);
            s.set_input(0, u0[0]);
            s.set_input(1, u0[1]);
            s.set_input_derivative(0, du[0]);
            s.set_input_derivative(1, du[1]);
            for &h in steps {
                s.step(h).unwrap();
            }
            *s.state()
        };
        let one = run(&[0.01]);
        let two = run(&[0.004, 0.006]);
        let many = run(&[0.001; 10]);
        assert!(
            rel_err(&two, &one) < 1e-12,
            "{label}: {}",
            rel_err(&two, &one)
        );
        assert!(
            rel_err(&many, &one) < 1e-12,
            "{label}: {}",
            rel_err(&many, &one)
        );
        // And with held inputs, zero-order hold.
        let d = discrete(&System::new(&p), 0.01);
        let h = discrete(&System::new(&p), 0.005);
        let phi2: SMatrix<f64, 16, 16> = h.phi() * h.phi();
        assert!((phi2 - d.phi()).norm() < 1e-12 * d.phi().norm(), "{label}");
        let g2 = h.phi() * h.gamma0() + h.gamma0();
        assert!(
            (g2 - d.gamma0()).norm() < 1e-12 * d.gamma0().norm(),
            "{label}"
        );
    }
}

/// Undamped natural frequencies (Hz) by det(K - λM) = 0: sign changes of the determinant on
/// a log grid of λ, refined by bisection. Independent of any eigen-solver.
fn natural_frequencies_by_determinant(p: &Params) -> Vec<f64> {
    let k = DMatrix::from_iterator(8, 8, stiffness_matrix(p).iter().copied());
    let m = DMatrix::from_iterator(8, 8, mass_matrix(p).iter().copied());
    let det = |lambda: f64| (&k - &m * lambda).determinant();
    let grid: Vec<f64> = (0..=20000)
        .map(|i| 10f64.powf(-1.0 + 8.0 * i as f64 / 20000.0))
        .collect();
    let mut roots = Vec::new();
    for w in grid.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        if det(a).signum() != det(b).signum() {
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if det(a).signum() == det(mid).signum() {
                    a = mid
                } else {
                    b = mid
                }
            }
            roots.push(0.5 * (a + b));
        }
    }
    roots
        .iter()
        .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

#[test]
fn undamped_natural_frequencies_two_ways() {
    for (label, p) in param_sets() {
        // Method 1: symmetric eigen-solve of M^-1/2 K M^-1/2.
        let m_isqrt = mass_matrix(&p).map_diagonal(|m| 1.0 / m.sqrt());
        let m_isqrt = SMatrix::<f64, 8, 8>::from_diagonal(&m_isqrt);
        let sym = m_isqrt * stiffness_matrix(&p) * m_isqrt;
        let mut f1: Vec<f64> = sym
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .map(|l| l.sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        f1.sort_by(|a, b| a.partial_cmp(b).unwrap());
        // Method 2: roots of the characteristic determinant.
        let f2 = natural_frequencies_by_determinant(&p);
        println!("{label}: undamped natural frequencies of the seated body (Hz):");
        for (a, b) in f1.iter().zip(&f2) {
            println!("  {a:10.4}  (determinant: {b:10.4})");
        }
        assert_eq!(f2.len(), 8, "{label}: found {f2:?}");
        for (a, b) in f1.iter().zip(&f2) {
            assert!((a - b).abs() < 1e-6 * a, "{label}: {a} vs {b}");
        }
        // Whole-body vertical resonance of a seated person lies at a few Hz.
        assert!(
            f1[0] > 1.0 && f1[0] < 8.0,
            "{label}: lowest mode {} Hz",
            f1[0]
        );
    }
}

#[test]
fn outputs_derivatives_follow_the_state() {
    // d/dt x_i = v_i, d/dt v_i = a_i, and second derivatives by finite differences of the
    // exact motion.
    for (label, p) in param_sets() {
        let mut s = Seat::new(p).unwrap();
        s.set_input(0, 0.01);
        s.set_input(1, 0.1);
        for _ in 0..50 {
            s.step(1e-3).unwrap();
        }
        for i in 0..8 {
            assert!(
                (s.output_derivative(Output::X(i), 1) - s.output(Output::V(i))).abs() < 1e-14,
                "{label}"
            );
            assert!(
                (s.output_derivative(Output::V(i), 1) - s.output(Output::A(i))).abs() < 1e-9,
                "{label}"
            );
            assert!(
                (s.output_derivative(Output::X(i), 2) - s.output(Output::A(i))).abs() < 1e-9,
                "{label}"
            );
        }
        let h = 1e-6;
        let before = s.output(Output::A(1));
        let rate = s.output_derivative(Output::A(1), 1);
        let mut s2 = s.clone();
        s2.step(h).unwrap();
        let fd = (s2.output(Output::A(1)) - before) / h;
        assert!(
            (fd - rate).abs() < 1e-3 * rate.abs().max(1.0),
            "{label}: {fd} vs {rate}"
        );
    }
}

#[test]
fn invalid_parameters_are_named() {
    let mut p = table1();
    p.m3 = 0.0;
    let e = Seat::new(p).unwrap_err();
    assert_eq!(e.name, "m3");
    assert!(e.to_string().contains("m3 = 0"), "{e}");
    let mut p = table1();
    p.k5 = -1.0;
    assert_eq!(p.validate().unwrap_err().name, "k5");
    let mut p = table1();
    p.c_se = f64::NAN;
    assert_eq!(p.validate().unwrap_err().name, "c_se");
}

/// The parameters with every mass, stiffness and damping at one end of its declared range.
fn corner(mass: &str, stiffness: &str, damping: &str) -> Params {
    let bound = |name: &str, end: &str| {
        let v = seat::description::by_name(name).unwrap();
        if end == "min" {
            v.min.unwrap()
        } else {
            v.max.unwrap()
        }
    };
    let mut p = table1();
    let mut named = p.named();
    for (name, value) in named.iter_mut() {
        let end = match name.chars().next() {
            Some('m') => mass,
            Some('k') => stiffness,
            _ => damping,
        };
        *value = bound(name, end);
    }
    for (name, value) in named {
        set_named(&mut p, name, value);
    }
    p
}

fn set_named(p: &mut Params, name: &str, value: f64) {
    let field = match name {
        "m_se" => &mut p.m_se,
        "m1" => &mut p.m1,
        "m2" => &mut p.m2,
        "m3" => &mut p.m3,
        "m4" => &mut p.m4,
        "m5" => &mut p.m5,
        "m6" => &mut p.m6,
        "m7" => &mut p.m7,
        "k_se" => &mut p.k_se,
        "k1" => &mut p.k1,
        "k2" => &mut p.k2,
        "k3" => &mut p.k3,
        "k4" => &mut p.k4,
        "k5" => &mut p.k5,
        "k6" => &mut p.k6,
        "k7" => &mut p.k7,
        "k8" => &mut p.k8,
        "c_se" => &mut p.c_se,
        "c1" => &mut p.c1,
        "c2" => &mut p.c2,
        "c3" => &mut p.c3,
        "c4" => &mut p.c4,
        "c5" => &mut p.c5,
        "c6" => &mut p.c6,
        "c7" => &mut p.c7,
        "c8" => &mut p.c8,
        _ => panic!("{name}"),
    };
    *field = value;
}

/// At the corners of the declared parameter ranges and over the step sizes the FMU accepts
/// (up to `MAX_STEP` = 0.1 s), the exact step map is finite and composes over a split that is not a power
/// of two (so scaling and squaring cannot reuse its own squares): `Φ(h) = Φ(0.7h) Φ(0.3h)`,
/// `Γ₀(h) = Φ(0.7h) Γ₀(0.3h) + Γ₀(0.7h)`. An ill-conditioned discretisation fails here.
#[test]
fn discretisation_is_well_conditioned_over_the_declared_ranges() {
    for (mass, stiffness, damping) in [
        ("min", "max", "max"),
        ("min", "max", "min"),
        ("min", "min", "max"),
        ("max", "min", "min"),
        ("max", "max", "max"),
        ("max", "min", "max"),
    ] {
        let p = corner(mass, stiffness, damping);
        p.validate().unwrap();
        let sys = System::new(&p);
        for h in [1e-4, 1e-3, 1e-2, seat::fmu::MAX_STEP] {
            let full = discrete(&sys, h);
            let (a, b) = (discrete(&sys, 0.3 * h), discrete(&sys, 0.7 * h));
            let phi = full.phi();
            assert!(
                phi.iter().all(|v| v.is_finite()),
                "{mass}/{stiffness}/{damping} h {h}"
            );
            let e_phi = (b.phi() * a.phi() - phi).norm() / phi.norm().max(1.0);
            let g = full.gamma0();
            let e_g = (b.phi() * a.gamma0() + b.gamma0() - g).norm() / g.norm().max(1.0);
            println!(
                "masses {mass}, stiffnesses {stiffness}, dampings {damping}, h = {h} s: \
                 composition error Φ {e_phi:.1e}, Γ₀ {e_g:.1e} (|Φ| {:.2e})",
                phi.norm()
            );
            assert!(
                e_phi < 1e-8 && e_g < 1e-8,
                "{mass}/{stiffness}/{damping} h {h}: {e_phi} {e_g}"
            );
        }
    }
}
