//! The floor-acceleration input (`input_mode = 2`), checked against independent
//! computations: the paper's displacement-driven equations with the floor's own `x_b`, `v_b`
//! integrated from the same `a_b` (`test-support/src/paper.rs`'s oracle, its own Taylor exponential:
//! the same motion, another formulation and another method), the floor's integrals in closed
//! form, and the steady-state frequency response `(−ω² M + jω C + K) X = e_se (k_se + jω c_se) X_b`
//! solved here in complex arithmetic.

use paper::{output_names, param_sets, Oracle};
use seat::model::*;
use test_support::paper;

fn output(name: &str) -> Output {
    let dof = |d: &str| match d {
        "_se" => 0,
        d => d.parse::<usize>().unwrap(),
    };
    match name {
        "ssws" => Output::Ssws,
        "F_b" => Output::Fb,
        "F_total" => Output::Ftotal,
        _ => {
            let (q, d) = name.split_at(1);
            match q {
                "x" => Output::X(dof(d)),
                "v" => Output::V(dof(d)),
                _ => Output::A(dof(d)),
            }
        }
    }
}

fn accelerating(p: Params, x_b0: f64, v_b0: f64) -> Seat {
    let mut seat = Seat::new(p).unwrap();
    seat.set_input_mode(InputMode::Acceleration);
    seat.set_input(0, x_b0);
    seat.set_input(1, v_b0);
    seat.settle();
    seat
}

/// A floor moving as `x_b = A sin ωt` given by its exact acceleration `a_b = −Aω² sin ωt`
/// (first-order hold between communication points, from `x_b(0) = 0`, `v_b(0) = Aω`), and a
/// random jolt held over each step: every output at every point equals the
/// displacement-driven equations of the paper fed the same motion, to 1e-9 of its peak.
#[test]
fn acceleration_mode_is_the_displacement_driven_model_for_the_same_motion() {
    let (amp, w, h) = (0.025, std::f64::consts::PI * 6.38 / 0.8, 1e-3);
    let a_b = |t: f64| -amp * w * w * (w * t).sin();
    for (label, p) in param_sets() {
        for ramp in [true, false] {
            let mut seat = accelerating(p, 0.0, amp * w);
            let mut oracle = Oracle::new(p);
            oracle.drive_by_acceleration();
            oracle.set_inputs(0.0, amp * w);
            oracle.settle();
            let names = output_names();
            let mut worst = vec![(0.0f64, 0.0f64); names.len()];
            let mut jolt = 0x2545_f491_4f6c_dd1du64;
            for k in 0..2000 {
                let t = k as f64 * h;
                let (a, rate) = if ramp {
                    (a_b(t), (a_b(t + h) - a_b(t)) / h)
                } else {
                    jolt ^= jolt << 13;
                    jolt ^= jolt >> 7;
                    jolt ^= jolt << 17;
                    ((jolt >> 11) as f64 / (1u64 << 53) as f64 * 40.0 - 20.0, 0.0)
                };
                seat.set_input(2, a);
                seat.set_input_derivative(2, rate);
                oracle.w[18] = a;
                oracle.w[19] = rate;
                seat.step(h).unwrap();
                oracle.step(h);
                for (n, name) in names.iter().enumerate() {
                    let (got, want) = (seat.output(output(name)), oracle.output(name));
                    let linear = if name == "F_total" {
                        got - want + oracle.output("F_b")
                    } else {
                        want
                    };
                    worst[n].0 = worst[n].0.max((got - want).abs());
                    worst[n].1 = worst[n].1.max(linear.abs());
                }
                let floor = seat.floor();
                assert!(
                    (floor[0] - oracle.w[16]).abs() <= 1e-12 * amp
                        && (floor[1] - oracle.w[17]).abs() <= 1e-12 * amp * w,
                    "{label}: floor {floor:?} against {} {} at t = {t}",
                    oracle.w[16],
                    oracle.w[17]
                );
            }
            for (name, (err, peak)) in names.iter().zip(worst) {
                assert!(
                    err <= 1e-9 * peak && peak > 0.0,
                    "{label}, ramp {ramp}: {name} off by {err:e} of its peak {peak:e}"
                );
            }
        }
    }
}

/// The floor's own states against their closed forms: from `x_b(0)`, `v_b(0)`, a held
/// `a_b` gives `x_b + v_b t + a t²/2`, a ramping one adds `ȧ t³/6`, over steps of
/// different sizes.
#[test]
fn the_floors_integrals_are_their_closed_forms() {
    let (x0, v0, a0, j) = (0.0137, -0.211, 3.71, -41.3);
    let mut seat = accelerating(paper::table1(), x0, v0);
    seat.set_input(2, a0);
    seat.set_input_derivative(2, j);
    let mut t = 0.0;
    for (k, h) in [1e-3, 2.5e-4, 7e-3, 1e-3]
        .into_iter()
        .cycle()
        .take(400)
        .enumerate()
    {
        seat.step(h).unwrap();
        t += h;
        let want = [
            x0 + v0 * t + a0 * t * t / 2.0 + j * t * t * t / 6.0,
            v0 + a0 * t + j * t * t / 2.0,
        ];
        let got = seat.floor();
        for q in 0..2 {
            assert!(
                (got[q] - want[q]).abs() <= 1e-12 * (1.0 + want[q].abs()),
                "step {k}, t = {t}: floor[{q}] = {} against {}",
                got[q],
                want[q]
            );
        }
        assert!((seat.input(2) - (a0 + j * t)).abs() <= 1e-12 * (a0 + j * t).abs());
    }
}

/// At steady state under `a_b = −Aω² sin ωt` (first-order hold, fine steps), each
/// acceleration is the floor's times the transmissibility of the frequency response,
/// `a_i/a_b = X_i/X_b`, and `ssws`, `F_b` follow from `X_se − X_b`.
#[test]
fn steady_state_is_the_frequency_response() {
    let p = paper::random_params(29);
    let (amp, w, h) = (0.02, 2.0 * std::f64::consts::PI * 3.7, 2.5e-4);
    let x = response(&p, w);
    let mut seat = accelerating(p, 0.0, amp * w);
    let a_b = |t: f64| -amp * w * w * (w * t).sin();
    let steps = (8.0 / h) as usize;
    let mut worst = [0.0f64; 10];
    let mut peak = [0.0f64; 10];
    for k in 0..steps {
        let t = k as f64 * h;
        seat.set_input(2, a_b(t));
        seat.set_input_derivative(2, (a_b(t + h) - a_b(t)) / h);
        seat.step(h).unwrap();
        let t = t + h;
        if t < 6.0 {
            continue;
        }
        // x_b = Im(A e^{jωt}): each quantity is Im(Q e^{jωt}) for its phasor Q.
        let im = |q: (f64, f64)| amp * (q.0 * (w * t).sin() + q.1 * (w * t).cos());
        let rel = (x[0].0 - 1.0, x[0].1);
        let mut want = [0.0; 10];
        for i in 0..8 {
            want[i] = -w * w * im(x[i]);
        }
        want[8] = im(rel);
        want[9] = p.k_se * im(rel) + p.c_se * w * im((-rel.1, rel.0));
        let got: Vec<f64> = (0..8)
            .map(|i| seat.output(Output::A(i)))
            .chain([seat.output(Output::Ssws), seat.output(Output::Fb)])
            .collect();
        for q in 0..10 {
            worst[q] = worst[q].max((got[q] - want[q]).abs());
            peak[q] = peak[q].max(want[q].abs());
        }
    }
    for q in 0..10 {
        // First-order hold of a sine at ωh = 0.006: 5e-6 of the amplitude.
        assert!(
            worst[q] <= 2e-5 * peak[q],
            "quantity {q}: off by {:e} of its amplitude {:e}",
            worst[q],
            peak[q]
        );
    }
}

/// `X/X_b` of every mass: `(−ω² M + jω C + K) X = e_se (k_se + jω c_se)`, solved by complex
/// Gaussian elimination on the matrices written from the links.
fn response(p: &Params, w: f64) -> [(f64, f64); 8] {
    let (m, k, c) = (mass_matrix(p), stiffness_matrix(p), damping_matrix(p));
    let mut a = [[(0.0, 0.0); 9]; 8];
    for r in 0..8 {
        for col in 0..8 {
            a[r][col] = (k[(r, col)] - w * w * m[(r, col)], w * c[(r, col)]);
        }
    }
    a[0][8] = (p.k_se, w * p.c_se);
    let mul = |x: (f64, f64), y: (f64, f64)| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let div = |x: (f64, f64), y: (f64, f64)| {
        let d = y.0 * y.0 + y.1 * y.1;
        ((x.0 * y.0 + x.1 * y.1) / d, (x.1 * y.0 - x.0 * y.1) / d)
    };
    for piv in 0..8 {
        let pivot_row = a[piv];
        for row in a.iter_mut().skip(piv + 1) {
            let f = div(row[piv], pivot_row[piv]);
            for (x, &p) in row.iter_mut().zip(&pivot_row).skip(piv) {
                let t = mul(f, p);
                *x = (x.0 - t.0, x.1 - t.1);
            }
        }
    }
    let mut x = [(0.0, 0.0); 8];
    for r in (0..8).rev() {
        let mut s = a[r][8];
        for col in r + 1..8 {
            let t = mul(a[r][col], x[col]);
            s = (s.0 - t.0, s.1 - t.1);
        }
        x[r] = div(s, a[r][r]);
    }
    x
}

/// The two modes share the body's dynamics: from rest, a floor that only moves at a constant
/// velocity (`a_b = 0`) leaves every relative quantity at rest and carries every mass with it,
/// as displacement mode does for `x_b = v t`, `v_b = v`.
#[test]
fn a_floor_at_constant_velocity_carries_the_body() {
    let p = paper::random_params(5);
    let v = 0.37;
    let mut acc = accelerating(p, 0.0, v);
    // Masses moving with the floor: relative velocity 0.
    acc.set_state(StateVec::zeros());
    let mut disp = Seat::new(p).unwrap();
    disp.set_input(0, 0.0);
    disp.set_input(1, v);
    disp.settle();
    disp.set_state(StateVec::from_fn(|i, _| if i >= NDOF { v } else { 0.0 }));
    disp.set_input_derivative(0, v);
    for _ in 0..500 {
        acc.step(1e-3).unwrap();
        disp.step(1e-3).unwrap();
    }
    for name in output_names() {
        let o = output(&name);
        let (a, d) = (acc.output(o), disp.output(o));
        // Displacement mode sums terms of size k/m·x ≈ 1e3 that cancel: rounding 1e-12.
        assert!(
            (a - d).abs() <= 1e-9 * (1.0 + d.abs()),
            "{name}: {a} in acceleration mode, {d} in displacement mode"
        );
    }
    assert!((acc.output(Output::X(1)) - 0.5 * v).abs() < 1e-12);
}

/// The output derivatives in acceleration mode are those of the oracle's outputs: `Âⁿ w`.
#[test]
fn output_derivatives_in_acceleration_mode() {
    let p = paper::random_params(41);
    let mut seat = accelerating(p, 0.003, -0.05);
    let mut oracle = Oracle::new(p);
    oracle.drive_by_acceleration();
    oracle.set_inputs(0.003, -0.05);
    oracle.settle();
    for k in 0..300 {
        let a = 2.0 * (k as f64 * 0.05).sin();
        seat.set_input(2, a);
        seat.set_input_derivative(2, 7.5);
        oracle.w[18] = a;
        oracle.w[19] = 7.5;
        seat.step(1e-3).unwrap();
        oracle.step(1e-3);
    }
    for name in output_names() {
        for order in 1..=2 {
            let got = seat.output_derivative(output(&name), order);
            let want = oracle.output_derivative(&name, order);
            let scale = oracle.terms(&name, order).max(1e-300);
            assert!(
                (got - want).abs() <= 1e-9 * scale,
                "{name}, order {order}: {got} against {want}"
            );
        }
    }
}
