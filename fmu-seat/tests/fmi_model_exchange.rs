//! FMI 2.0 Model Exchange through the C API of the same `seat.fmu`: the calling sequence
//! (event mode, continuous-time mode, no events), the state vector and its nominal values,
//! the derivatives against the paper's equations typed in again (`test-support/src/paper.rs`), the
//! directional derivatives over states and inputs against the paper's `A`, `B`, `C`, `D`
//! (built here by differentiating those equations, one unit vector at a time: exact, as they
//! are linear), and the refusals that keep the two interfaces apart.

use common::*;
use fmi::fmi2::binding as sys;
use paper::*;
use test_support::capi as common;
use test_support::paper;

const DOFS: [&str; 8] = ["_se", "1", "2", "3", "4", "5", "6", "7"];

fn states() -> Vec<String> {
    ["x", "v"]
        .iter()
        .flat_map(|q| DOFS.iter().map(move |d| format!("{q}{d}")))
        .collect()
}

/// The continuous states: the body's 16 and the floor's two (read in acceleration mode; 0 and
/// unread in displacement mode, which these tests run).
fn all_states() -> Vec<String> {
    let mut s = states();
    s.extend(["x_floor".to_string(), "v_floor".to_string()]);
    s
}

fn derivatives() -> Vec<String> {
    ["v", "a"]
        .iter()
        .flat_map(|q| DOFS.iter().map(move |d| format!("{q}{d}")))
        .collect()
}

fn me<'a>(fmu: &'a Fmu, name: &str) -> Inst<'a> {
    Inst::with(
        fmu,
        name,
        sys::fmi2Type_fmi2ModelExchange,
        &fmu.guid(),
        true,
    )
    .expect("fmi2Instantiate(fmi2ModelExchange)")
}

/// Through initialisation into continuous-time mode with parameters `p` and floor `xb, vb`.
fn to_continuous_time(inst: &Inst, p: &seat::model::Params, xb: f64, vb: f64) {
    let (n, v): (Vec<&str>, Vec<f64>) = named(p).into_iter().unzip();
    assert_eq!(inst.set(&n, &v), OK);
    assert_eq!(inst.setup(0.0, Some(5.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set(&["x_b", "v_b"], &[xb, vb]), OK);
    assert_eq!(inst.exit_init(), OK);
    let mut info = sys::fmi2EventInfo {
        newDiscreteStatesNeeded: 1,
        terminateSimulation: 1,
        nominalsOfContinuousStatesChanged: 1,
        valuesOfContinuousStatesChanged: 1,
        nextEventTimeDefined: 1,
        nextEventTime: 7.0,
    };
    assert_eq!(
        unsafe { inst.fmu.lib.fmi2NewDiscreteStates(inst.c, &mut info) },
        OK
    );
    assert_eq!(
        (
            info.newDiscreteStatesNeeded,
            info.terminateSimulation,
            info.nominalsOfContinuousStatesChanged,
            info.valuesOfContinuousStatesChanged,
            info.nextEventTimeDefined
        ),
        (0, 0, 0, 0, 0),
        "no events: the event iteration ends at once"
    );
    assert_eq!(
        unsafe { inst.fmu.lib.fmi2EnterContinuousTimeMode(inst.c) },
        OK
    );
}

fn set_states(inst: &Inst, x: &[f64]) -> Status {
    unsafe {
        inst.fmu
            .lib
            .fmi2SetContinuousStates(inst.c, x.as_ptr(), x.len())
    }
}

fn get_states(inst: &Inst, n: usize) -> (Status, Vec<f64>) {
    let mut x = vec![f64::NAN; n];
    let s = unsafe {
        inst.fmu
            .lib
            .fmi2GetContinuousStates(inst.c, x.as_mut_ptr(), n)
    };
    (s, x)
}

fn get_derivatives(inst: &Inst, n: usize) -> (Status, Vec<f64>) {
    let mut dx = vec![f64::NAN; n];
    let s = unsafe { inst.fmu.lib.fmi2GetDerivatives(inst.c, dx.as_mut_ptr(), n) };
    (s, dx)
}

fn directional(inst: &Inst, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> (Status, Vec<f64>) {
    let mut out = vec![f64::NAN; unknowns.len()];
    let s = unsafe {
        inst.fmu.lib.fmi2GetDirectionalDerivative(
            inst.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    (s, out)
}

/// `[v; a]` of the paper's equations at state `z = [x; v]` and floor `xb, vb`.
fn paper_derivative(p: &seat::model::Params, z: &[f64], xb: f64, vb: f64) -> Vec<f64> {
    let x: [f64; 8] = z[..8].try_into().unwrap();
    let v: [f64; 8] = z[8..].try_into().unwrap();
    let a = paper_accelerations(p, &x, &v, xb, vb);
    v.iter().chain(a.iter()).copied().collect()
}

/// Every output of the model as the paper defines it, at `z`, `xb`, `vb`.
fn paper_outputs(p: &seat::model::Params, z: &[f64], xb: f64, vb: f64) -> Vec<f64> {
    let d = paper_derivative(p, z, xb, vb);
    let mut y: Vec<f64> = z.to_vec();
    y.extend_from_slice(&d[8..]);
    let fb = p.k_se * (z[0] - xb) + p.c_se * (z[8] - vb);
    let m_susp = p.m_se + p.m1 + p.m2 + p.m3 + p.m4 + p.m5 + p.m6 + p.m7;
    y.extend([z[0] - xb, fb, fb - m_susp * G]);
    y
}

#[test]
fn model_exchange_gives_the_papers_derivatives_and_jacobians() {
    let fmu = Fmu::load();
    let (sn, dn) = (states(), derivatives());
    let (sv, dv) = (fmu_vrs(&fmu, &sn), fmu_vrs(&fmu, &dn));
    let outputs = output_names();
    let ov = fmu_vrs(&fmu, &outputs);
    let inputs = fmu_vrs(&fmu, &["x_b".into(), "v_b".into()]);
    for (label, p) in param_sets() {
        let inst = me(&fmu, &format!("me-{label}"));
        let mut rng = Rng::new(label.len() as u64 + 11);
        let (xb, vb) = (0.013, -0.21);
        to_continuous_time(&inst, &p, xb, vb);

        // Starts at rest at equilibrium with the floor.
        let all = all_states();
        let (s, x0) = get_states(&inst, 18);
        assert_eq!(s, OK);
        for (k, x) in x0.iter().enumerate() {
            let want = if k < 8 { xb } else { 0.0 };
            assert_eq!(*x, want, "{label}: {} at start", all[k]);
        }
        let mut nominal = vec![f64::NAN; 18];
        let s = unsafe {
            fmu.lib
                .fmi2GetNominalsOfContinuousStates(inst.c, nominal.as_mut_ptr(), 18)
        };
        assert_eq!(s, OK);
        assert_eq!(
            nominal,
            [&[0.01; 8][..], &[0.1; 8], &[0.01, 0.1]].concat(),
            "{label}: nominals"
        );

        // Random states, inputs and time: the derivatives and every output as the paper says.
        for _ in 0..3 {
            let z: Vec<f64> = (0..18)
                .map(|k| (rng.uniform() - 0.5) * if k < 8 { 0.05 } else { 0.8 })
                .collect();
            let (xb, vb) = ((rng.uniform() - 0.5) * 0.05, (rng.uniform() - 0.5) * 0.8);
            let t = rng.uniform() * 5.0;
            assert_eq!(unsafe { fmu.lib.fmi2SetTime(inst.c, t) }, OK);
            assert_eq!(set_states(&inst, &z), OK);
            assert_eq!(inst.set(&["x_b", "v_b"], &[xb, vb]), OK);
            let (s, back) = get_states(&inst, 18);
            assert_eq!((s, &back), (OK, &z), "{label}: states read back");
            let (s, d) = get_derivatives(&inst, 18);
            assert_eq!(s, OK);
            // The floor's states in displacement mode: der(x_floor) = v_floor, der(v_floor) = 0.
            let mut want = paper_derivative(&p, &z[..16], xb, vb);
            want.extend([z[17], 0.0]);
            let (s, y) = inst.get_vr(&ov);
            assert_eq!(s, OK);
            let want_y = paper_outputs(&p, &z[..16], xb, vb);
            for (k, (got, want)) in d
                .iter()
                .chain(&y)
                .zip(want.iter().chain(&want_y))
                .enumerate()
            {
                let name = if k < 18 {
                    format!("der({})", all[k])
                } else {
                    outputs[k - 18].clone()
                };
                let scale = want.abs().max(1e-3);
                assert!(
                    (got - want).abs() <= 1e-12 * scale.max(1.0) * 1e3,
                    "{label}: {name} = {got}, the paper's equations give {want}"
                );
            }
        }

        // The Jacobians: one unit known at a time, against the paper's equations
        // differentiated the same way (exact: they are linear).
        let z: Vec<f64> = (0..18).map(|k| 0.001 * k as f64).collect();
        let (xb, vb) = (0.002, 0.03);
        assert_eq!(set_states(&inst, &z), OK);
        assert_eq!(inst.set(&["x_b", "v_b"], &[xb, vb]), OK);
        let knowns: Vec<u32> = sv.iter().chain(&inputs).copied().collect();
        for (j, &k) in knowns.iter().enumerate() {
            let (mut z1, mut xb1, mut vb1) = (vec![0.0; 16], 0.0, 0.0);
            match j {
                16 => xb1 = 1.0,
                17 => vb1 = 1.0,
                _ => z1[j] = 1.0,
            }
            let col_d = paper_derivative(&p, &z1, xb1, vb1);
            let col_y = paper_output_column(&p, &z1, xb1, vb1);
            let (s, got_d) = directional(&inst, &dv, &[k], &[1.0]);
            assert_eq!(s, OK, "{label}: d(derivatives)/d known {j}");
            let (s, got_y) = directional(&inst, &ov, &[k], &[1.0]);
            assert_eq!(s, OK, "{label}: d(outputs)/d known {j}");
            for (n, (got, want)) in got_d.iter().zip(&col_d).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{label}: A/B[{}][{j}] = {got}, the paper's {want}",
                    dn[n]
                );
            }
            for (n, (got, want)) in got_y.iter().zip(&col_y).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{label}: C/D[{}][{j}] = {got}, the paper's {want}",
                    outputs[n]
                );
            }
        }
        // A seeded combination is the same linear combination of the columns.
        let seed: Vec<f64> = (0..18).map(|_| rng.uniform() - 0.5).collect();
        let (s, comb) = directional(&inst, &dv, &knowns, &seed);
        assert_eq!(s, OK);
        let want: Vec<f64> = {
            let z1: Vec<f64> = seed[..16].to_vec();
            paper_derivative(&p, &z1, seed[16], seed[17])
        };
        for (n, (got, want)) in comb.iter().zip(&want).enumerate() {
            assert!(
                (got - want).abs() <= 1e-11 * want.abs().max(1.0),
                "{label}: seeded d{} = {got}, the paper's {want}",
                dn[n]
            );
        }
        let mut enter = 1;
        let mut stop = 1;
        let s = unsafe {
            fmu.lib
                .fmi2CompletedIntegratorStep(inst.c, 1, &mut enter, &mut stop)
        };
        assert_eq!((s, enter, stop), (OK, 0, 0), "{label}: no step events");
        assert_eq!(inst.terminate(), OK);
    }
}

/// The outputs' Jacobian column for a unit known (`z1`, `xb`, `vb`) from the paper's
/// equations: they are linear with no constant but F_total's weight, so the column is their
/// value at the unit known less that constant.
fn paper_output_column(p: &seat::model::Params, z1: &[f64], xb: f64, vb: f64) -> Vec<f64> {
    let zero = paper_outputs(p, &[0.0; 16], 0.0, 0.0);
    paper_outputs(p, z1, xb, vb)
        .iter()
        .zip(&zero)
        .map(|(a, b)| a - b)
        .collect()
}

fn fmu_vrs(fmu: &Fmu, names: &[String]) -> Vec<u32> {
    names.iter().map(|n| fmu.vr(n)).collect()
}

/// What Model Exchange refuses, each with a message naming it, the instance left as it was.
#[test]
fn model_exchange_refuses_what_the_standard_or_the_model_forbids() {
    let fmu = Fmu::load();
    let inst = me(&fmu, "me-refusals");
    let p = table1();
    // Before continuous-time mode: no states to set, no step, no time.
    assert_eq!(set_states(&inst, &[0.0; 18]), ERROR);
    inst.assert_logged(&[
        "fmi2SetContinuousStates: illegal call sequence",
        "Instantiated",
    ]);
    to_continuous_time(&inst, &p, 0.0, 0.0);
    assert_eq!(inst.step(0.0, 0.001), ERROR);
    inst.assert_logged(&["fmi2DoStep: illegal call sequence", "ContinuousTimeMode"]);
    assert_eq!(set_states(&inst, &[0.0; 15]), ERROR);
    inst.assert_logged(&["nx = 15: this FMU has 18 continuous states"]);
    let mut z = [0.0; 18];
    z[3] = f64::NAN;
    assert_eq!(set_states(&inst, &z), ERROR);
    inst.assert_logged(&["x3 = NaN: expected a finite value"]);
    assert_eq!(get_derivatives(&inst, 17).0, ERROR);
    inst.assert_logged(&["nx = 17"]);
    let mut ei = [0.0];
    assert_eq!(
        unsafe { fmu.lib.fmi2GetEventIndicators(inst.c, ei.as_mut_ptr(), 1) },
        ERROR
    );
    inst.assert_logged(&["ni = 1: this FMU has no event indicators"]);
    assert_eq!(
        unsafe { fmu.lib.fmi2GetEventIndicators(inst.c, ei.as_mut_ptr(), 0) },
        OK
    );
    assert_eq!(unsafe { fmu.lib.fmi2SetTime(inst.c, -1.0) }, ERROR);
    inst.assert_logged(&["time = -1 s: expected a finite time >= startTime = 0 s"]);
    // A tunable parameter changes at an event, not while the solver integrates.
    assert_eq!(inst.set(&["k_se"], &[30000.0]), ERROR);
    inst.assert_logged(&["k_se is a parameter: in ContinuousTimeMode only inputs can be set"]);
    assert_eq!(unsafe { fmu.lib.fmi2EnterEventMode(inst.c) }, OK);
    assert_eq!(inst.set(&["k_se"], &[30000.0]), OK);
    assert_eq!(inst.get1("k_se"), 30000.0);
    assert_eq!(inst.set(&["m1"], &[5.0]), ERROR);
    inst.assert_logged(&["m1 is a fixed parameter"]);
    // A derivative's known is an input or a state, never another output.
    let (s, _) = directional(&inst, &[fmu.vr("a1")], &[fmu.vr("F_b")], &[1.0]);
    assert_eq!(s, ERROR);
    inst.assert_logged(&[
        "F_b (vr 53) is an output, not a known",
        "inputs and continuous states",
    ]);

    // Co-Simulation: a state is no known, and an FMU state of one interface is refused by
    // the other.
    let cs = Inst::new(&fmu, "cs-refusals");
    cs.init();
    let (s, _) = directional(&cs, &[fmu.vr("a1")], &[fmu.vr("x1")], &[1.0]);
    assert_eq!(s, ERROR);
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    let bytes = inst.serialize(state);
    assert_eq!(cs.deserialize(&bytes).0, ERROR);
    let msg = cs.logs().last().unwrap().1.clone();
    assert!(
        msg.contains("phase EventMode, which a Co-Simulation instance never is"),
        "{msg}"
    );
    // ... and restored into a Model Exchange instance it continues from event mode.
    let other = me(&fmu, "me-restored");
    let (s, restored) = other.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(other.get1("k_se"), 30000.0);
    assert_eq!(unsafe { fmu.lib.fmi2EnterContinuousTimeMode(other.c) }, OK);
}

/// Model Exchange driven by the floor's acceleration (`input_mode` = 2): the 18 states are
/// the body's absolute `[x; v]` and the floor's `[x_floor, v_floor]`, driven by `a_b`. The
/// derivatives, every output and the directional derivatives over all 18 states and `a_b`,
/// against the paper's equations with the floor at `x_floor`, `v_floor` (`der(x_floor) =
/// v_floor`, `der(v_floor) = a_b`), differentiated one unit vector at a time.
#[test]
fn model_exchange_driven_by_the_floors_acceleration_gives_the_papers_jacobians() {
    let fmu = Fmu::load();
    let sv = fmu_vrs(&fmu, &all_states());
    let mut dn = derivatives();
    dn.extend(["v_floor".to_string(), "a_floor".to_string()]);
    let dv = fmu_vrs(&fmu, &dn);
    let outputs = output_names();
    let ov = fmu_vrs(&fmu, &outputs);
    let knowns: Vec<u32> = sv.iter().copied().chain([fmu.vr("a_b")]).collect();
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-12 * want.abs().max(1.0) * 1e3;
    for (label, p) in param_sets() {
        let inst = me(&fmu, &format!("me-accel-{label}"));
        assert_eq!(inst.set(&["input_mode"], &[2.0]), OK);
        to_continuous_time(&inst, &p, 0.004, -0.07);
        let mut rng = Rng::new(label.len() as u64 + 29);
        let z: Vec<f64> = (0..18)
            .map(|k| (rng.uniform() - 0.5) * if k < 8 || k == 16 { 0.05 } else { 0.8 })
            .collect();
        let a_b = (rng.uniform() - 0.5) * 6.0;
        assert_eq!(set_states(&inst, &z), OK);
        assert_eq!(inst.set(&["a_b"], &[a_b]), OK);
        let (s, d) = get_derivatives(&inst, 18);
        assert_eq!(s, OK);
        let mut want = paper_derivative(&p, &z[..16], z[16], z[17]);
        want.extend([z[17], a_b]);
        for (k, (got, want)) in d.iter().zip(&want).enumerate() {
            assert!(
                close(*got, *want),
                "{label}: der of state {k} = {got}, the paper's {want}"
            );
        }
        let (s, y) = inst.get_vr(&ov);
        assert_eq!(s, OK);
        let want_y = paper_outputs(&p, &z[..16], z[16], z[17]);
        for (n, (got, want)) in y.iter().zip(&want_y).enumerate() {
            assert!(
                close(*got, *want),
                "{label}: {} = {got}, the paper's {want}",
                outputs[n]
            );
        }
        for (j, &k) in knowns.iter().enumerate() {
            let (mut z1, mut x_floor, mut v_floor, mut a) = (vec![0.0; 16], 0.0, 0.0, 0.0);
            match j {
                16 => x_floor = 1.0,
                17 => v_floor = 1.0,
                18 => a = 1.0,
                _ => z1[j] = 1.0,
            }
            let mut col_d = paper_derivative(&p, &z1, x_floor, v_floor);
            col_d.extend([v_floor, a]);
            let col_y = paper_output_column(&p, &z1, x_floor, v_floor);
            let (s, got_d) = directional(&inst, &dv, &[k], &[1.0]);
            assert_eq!(s, OK, "{label}: d(derivatives)/d known {j}");
            for (n, (got, want)) in got_d.iter().zip(&col_d).enumerate() {
                assert!(
                    close(*got, *want),
                    "{label}: d {}/d known {j} = {got}, the paper's {want}",
                    dn[n]
                );
            }
            let (s, got_y) = directional(&inst, &ov, &[k], &[1.0]);
            assert_eq!(s, OK, "{label}: d(outputs)/d known {j}");
            for (n, (got, want)) in got_y.iter().zip(&col_y).enumerate() {
                assert!(
                    close(*got, *want),
                    "{label}: d {}/d known {j} = {got}, the paper's {want}",
                    outputs[n]
                );
            }
        }
        assert_eq!(inst.terminate(), OK);
    }
}
