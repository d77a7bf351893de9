//! Every output of the FMU through the C API, its first and second output derivatives and its
//! directional derivatives, against the exact solution of the paper's equations computed
//! here (`test-support/src/paper.rs`, no code shared with the model), at 1e-10 of each quantity's peak
//! (or, for a sum of much larger terms, 1e-13 of those):
//! for Table 1 and for parameter sets with every value its own random number, in
//! initialisation mode and over held inputs, ramped inputs (input derivatives set),
//! tunable parameters changed mid-run and several step sizes.

use common::*;
use paper::*;
use seat::model::Params;
use test_support::capi as common;
use test_support::paper;

/// What an exact method must reach: rounding, summed over a run.
const TOL: f64 = 1e-10;
/// A quantity that is a sum of much larger terms (the second derivative of a light mass's
/// acceleration sums terms 10⁵ times its peak) is rounded at the size of its terms: for those,
/// 1e-13 of the largest sum of the terms' magnitudes (observed: 1e-14).
const ROUNDING: f64 = 1e-13;

/// The floor: `x_b = x0 + A sin ωt` with its exact derivatives.
fn floor(t: f64) -> [f64; 3] {
    let (a, w, x0) = (0.025, 25.05, 0.004);
    [
        x0 + a * (w * t).sin(),
        a * w * (w * t).cos(),
        -a * w * w * (w * t).sin(),
    ]
}

struct Check<'a> {
    label: &'a str,
    names: Vec<String>,
    /// Per output: value, first and second derivative.
    worst: Vec<[Worst; 3]>,
}

impl Check<'_> {
    fn compare(&mut self, inst: &Inst, oracle: &Oracle, t: f64, derivatives: bool) {
        let names: Vec<&str> = self.names.iter().map(|s| s.as_str()).collect();
        let (s, y) = inst.get(&names);
        assert_eq!(s, OK, "{}: fmi2GetReal at t = {t}", self.label);
        let (n1, n2) = (vec![1; names.len()], vec![2; names.len()]);
        let (d1, d2) = if derivatives {
            let (s1, d1) = inst.output_derivatives(&names, &n1);
            let (s2, d2) = inst.output_derivatives(&names, &n2);
            assert_eq!(
                (s1, s2),
                (OK, OK),
                "{}: output derivatives at t = {t}",
                self.label
            );
            (Some(d1), Some(d2))
        } else {
            (None, None)
        };
        for (k, name) in names.iter().enumerate() {
            let terms = |n| oracle.terms(name, n);
            self.worst[k][0].add(y[k], oracle.output(name), terms(0), t);
            if let (Some(d1), Some(d2)) = (&d1, &d2) {
                self.worst[k][1].add(d1[k], oracle.output_derivative(name, 1), terms(1), t);
                self.worst[k][2].add(d2[k], oracle.output_derivative(name, 2), terms(2), t);
            }
        }
    }

    fn assert(&self) {
        let mut failed = vec![];
        for (name, worst) in self.names.iter().zip(&self.worst) {
            for (order, w) in worst.iter().enumerate() {
                let what = ["", "d/dt ", "d²/dt² "][order];
                assert!(w.peak > 0.0, "{}: {what}{name} never moved", self.label);
                if w.err > (TOL * w.peak).max(ROUNDING * w.terms) {
                    failed.push(format!(
                        "{what}{name}: error {:.3e} at t = {} s, {:.2e} of its peak {:.4e} \
                         ({:.2e} of its terms' {:.3e})",
                        w.err,
                        w.at,
                        w.relative(),
                        w.peak,
                        w.err / w.terms,
                        w.terms
                    ));
                }
            }
        }
        assert!(
            failed.is_empty(),
            "{}: the FMU differs from the exact solution of the paper's equations:\n  {}",
            self.label,
            failed.join("\n  ")
        );
    }
}

fn directional(inst: &Inst, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> (Status, Vec<f64>) {
    let mut d = vec![f64::NAN; unknowns.len()];
    let s = unsafe {
        inst.fmu.lib.fmi2GetDirectionalDerivative(
            inst.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            d.as_mut_ptr(),
        )
    };
    (s, d)
}

/// `∂y/∂x_b · s0 + ∂y/∂v_b · s1` of every output against the oracle's, to rounding (these are
/// sums of a few quotients of parameters).
fn check_directional(inst: &Inst, oracle: &Oracle, names: &[String], settled: bool, label: &str) {
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let (unknowns, knowns) = (inst.vrs(&names), inst.vrs(&["x_b", "v_b"]));
    for seed in [[1.0, 0.0], [0.0, 1.0], [0.37, -1.9]] {
        let (s, d) = directional(inst, &unknowns, &knowns, &seed);
        assert_eq!(s, OK, "{label}: fmi2GetDirectionalDerivative");
        for (k, name) in names.iter().enumerate() {
            let want =
                oracle.gain(name, 0, settled) * seed[0] + oracle.gain(name, 1, settled) * seed[1];
            let scale = oracle.term_scale(name);
            assert!(
                (d[k] - want).abs() <= 1e-14 * scale,
                "{label}: ∂{name}/∂u · {seed:?} = {} (settled: {settled}), exactly {want}",
                d[k]
            );
        }
    }
}

/// One run of the FMU beside the oracle. `p` is set through fmi2SetReal unless it is
/// Table 1, which must be the start values.
fn run_against_the_oracle(fmu: &Fmu, label: &str, p: Params, retune: Params) {
    let names = output_names();
    assert_eq!(names.len(), 27);
    let inst = Inst::new(fmu, "oracle");
    if p != table1() {
        let (n, v): (Vec<&str>, Vec<f64>) = named(&p).into_iter().unzip();
        assert_eq!(inst.set(&n, &v), OK, "{label}: setting the parameters");
    }
    let mut check = Check {
        label,
        names: names.clone(),
        worst: (0..names.len()).map(|_| Default::default()).collect(),
    };
    let mut oracle = Oracle::new(p);

    // Initialisation mode: the body rests on the floor wherever it is put.
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    let [x, v, _] = floor(0.0);
    assert_eq!(inst.set(&["x_b", "v_b"], &[x, v]), OK);
    oracle.set_inputs(x, v);
    oracle.settle();
    check.compare(&inst, &oracle, 0.0, false);
    check_directional(&inst, &oracle, &names, true, label);
    assert_eq!(inst.exit_init(), OK);
    check.compare(&inst, &oracle, 0.0, true);
    check_directional(&inst, &oracle, &names, false, label);

    let mut t = 0.0;
    let mut go = |inst: &Inst, oracle: &mut Oracle, n: usize, h: f64, ramp: bool| {
        for _ in 0..n {
            let [x, v, a] = floor(t);
            assert_eq!(inst.set(&["x_b", "v_b"], &[x, v]), OK, "{label}: t = {t}");
            oracle.set_inputs(x, v);
            if ramp {
                assert_eq!(
                    inst.set_input_derivatives(&["x_b", "v_b"], &[1, 1], &[v, a]),
                    OK
                );
                oracle.set_input_rates(v, a);
            }
            assert_eq!(inst.step(t, h), OK, "{label}: step at t = {t}");
            oracle.step(h);
            t += h;
            check.compare(inst, oracle, t, true);
        }
    };
    // Held inputs (zero-order hold), 1 ms.
    go(&inst, &mut oracle, 300, 1e-3, false);
    // Ramped inputs (first-order hold), 1 ms and 2.5 ms.
    go(&inst, &mut oracle, 300, 1e-3, true);
    go(&inst, &mut oracle, 100, 2.5e-3, true);
    // The tunable seat retuned mid-run; the rates still set carry on.
    assert_eq!(inst.set(&["k_se", "c_se"], &[retune.k_se, retune.c_se]), OK);
    let mut q = oracle.p;
    q.k_se = retune.k_se;
    q.c_se = retune.c_se;
    oracle.set_params(q);
    go(&inst, &mut oracle, 200, 1e-3, true);
    // Held again: the rates set back to 0.
    assert_eq!(
        inst.set_input_derivatives(&["x_b", "v_b"], &[1, 1], &[0.0, 0.0]),
        OK
    );
    oracle.set_input_rates(0.0, 0.0);
    go(&inst, &mut oracle, 100, 2e-3, false);
    check_directional(&inst, &oracle, &names, false, label);
    check.assert();
}

#[test]
fn every_output_and_derivative_is_the_exact_solution_of_the_papers_equations() {
    let fmu = Fmu::load();
    for (label, p) in param_sets() {
        let mut rng = Rng::new(p.k1.to_bits());
        let mut retune = p;
        retune.k_se = rng.around(5000.0);
        retune.c_se = rng.around(300.0);
        run_against_the_oracle(&fmu, &label, p, retune);
    }
}

/// The oracle itself, against an independent integration (classical RK4 on the paper's
/// equations, fine steps), so that its own mistakes cannot pass for the FMU's.
#[test]
fn the_oracle_agrees_with_rk4_on_the_papers_equations() {
    for (label, p) in param_sets() {
        let mut oracle = Oracle::new(p);
        oracle.set_inputs(0.01, -0.3);
        oracle.set_input_rates(-0.3, 4.0);
        let w0 = oracle.w;
        oracle.step(0.02);
        let f = |w: &W| {
            let x: [f64; 8] = std::array::from_fn(|i| w[i]);
            let v: [f64; 8] = std::array::from_fn(|i| w[8 + i]);
            let a = paper_accelerations(&p, &x, &v, w[16], w[17]);
            let mut d = W::zeros();
            for i in 0..8 {
                d[i] = v[i];
                d[8 + i] = a[i];
            }
            d[16] = w[18];
            d[17] = w[19];
            d
        };
        let (n, h) = (20000, 0.02 / 20000.0);
        let mut w = w0;
        for _ in 0..n {
            let k1 = f(&w);
            let k2 = f(&(w + k1 * (h / 2.0)));
            let k3 = f(&(w + k2 * (h / 2.0)));
            let k4 = f(&(w + k3 * h));
            w += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        let err = (oracle.w - w).norm() / w.norm();
        assert!(err < 1e-11, "{label}: oracle against RK4: {err:.2e}");
    }
}
