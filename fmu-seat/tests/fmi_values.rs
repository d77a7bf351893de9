//! Values through the C API: bad values refused with a message naming the variable and the
//! value, tunable parameters, directional and output derivatives, input interpolation, logging.

use common::*;
use fmi::fmi2::binding as sys;
use fmi::traits::FmiImport;
use test_support::capi as common;

#[test]
fn bad_values_are_refused_named_and_not_applied() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "bad");
    // Before initialisation (parameters settable).
    let cases: [(&[u32], f64, &[&str]); 6] = [
        (&[999], 1.0, &["unknown value reference 999"]),
        (
            &[fmu.vr("m3")],
            0.0,
            &["m3 = 0", "valid range [0.1, 1000] kg"],
        ),
        (&[fmu.vr("m_se")], -15.0, &["m_se = -15"]),
        (
            &[fmu.vr("k5")],
            -1.0,
            &["k5 = -1", "valid range [0, 1e6] N/m"],
        ),
        (&[fmu.vr("c_se")], f64::NAN, &["c_se = NaN", "finite"]),
        (&[fmu.vr("x_b")], f64::INFINITY, &["x_b = inf", "finite"]),
    ];
    for (vr, value, words) in cases {
        assert_eq!(inst.set_vr(vr, &[value]), ERROR, "{words:?}");
        inst.assert_logged(&[&["fmi2SetReal"], words].concat());
    }
    // Nothing was applied, and a set with one bad value applies none of its values.
    assert_eq!(inst.set(&["k_se", "k5"], &[7000.0, -2.0]), ERROR);
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get(&["m3", "k5", "c_se", "x_b", "k_se"]),
        (OK, vec![33.33, 8941.0, 2156.0, 0.0, 19600.0])
    );
    assert_eq!(inst.exit_init(), OK);

    // After initialisation: fixed parameters and outputs cannot be set; tunable ones can.
    assert_eq!(inst.set(&["k1"], &[1.0]), ERROR);
    inst.assert_logged(&["k1 is a fixed parameter", "StepComplete"]);
    assert_eq!(inst.set(&["a1"], &[1.0]), ERROR);
    inst.assert_logged(&["a1 is an output"]);
    assert_eq!(inst.set(&["k_se", "c_se"], &[5014.1, 55.5]), OK);
    assert_eq!(inst.get(&["k_se", "c_se"]), (OK, vec![5014.1, 55.5]));
    assert_eq!(inst.set(&["c_se"], &[-3.0]), ERROR);
    inst.assert_logged(&["c_se = -3"]);
    assert_eq!(inst.get(&["x1"]).0, OK);
    assert_eq!(inst.get_vr(&[4242]).0, ERROR);
    inst.assert_logged(&["fmi2GetReal", "unknown value reference 4242"]);

    // Bad steps.
    for (t, h, words) in [
        (0.0, 0.0, &["communicationStepSize = 0", "> 0"][..]),
        (0.0, -1e-3, &["communicationStepSize = -0.001"]),
        (0.0, f64::NAN, &["communicationStepSize = NaN"]),
        (0.5, 1e-3, &["currentCommunicationPoint = 0.5", "at t = 0"]),
    ] {
        assert_eq!(inst.step(t, h), ERROR);
        inst.assert_logged(&[&["fmi2DoStep"], words].concat());
    }
    // Still usable: it steps on from where it was.
    assert_eq!(inst.step(0.0, 1e-3), OK);

    // Integer, Boolean, String: there are none.
    let vr = [0u32];
    let mut i = 0;
    assert_eq!(
        unsafe { fmu.lib.fmi2GetInteger(inst.c, vr.as_ptr(), 1, &mut i) },
        ERROR
    );
    inst.assert_logged(&["no Integer variable has value reference 0"]);
    assert_eq!(
        unsafe { fmu.lib.fmi2SetBoolean(inst.c, vr.as_ptr(), 1, &1) },
        ERROR
    );
    inst.assert_logged(&["no Boolean variable"]);
    // Null arrays with a length.
    assert_eq!(
        unsafe { fmu.lib.fmi2GetReal(inst.c, std::ptr::null(), 2, &mut 0.0) },
        ERROR
    );
    inst.assert_logged(&["vr is NULL but its length is 2"]);
}

#[test]
fn a_step_that_would_overflow_puts_the_instance_in_error_and_reset_recovers() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "overflow");
    inst.init();
    assert_eq!(inst.set(&["x_b", "v_b"], &[1e308, -1e308]), OK);
    let t = (0..1000)
        .map(|k| k as f64 * 1e-3)
        .find(|&t| inst.step(t, 1e-3) != OK)
        .expect("the state should overflow");
    inst.assert_logged(&["non-finite", "x_b = 100000000"]);
    // In the Error state: outputs can still be read (the last good state), stepping cannot.
    assert!(inst.get1("x1").is_finite());
    assert_eq!(inst.step(t, 1e-3), ERROR);
    inst.assert_logged(&["illegal call sequence", "Error"]);
    assert_eq!(inst.reset(), OK);
    inst.init();
    assert_eq!(inst.step(0.0, 1e-3), OK);
}

#[test]
fn tunable_stiffness_changes_the_dynamics_mid_run() {
    let fmu = Fmu::load();
    let (a, b) = (Inst::new(&fmu, "tune-a"), Inst::new(&fmu, "tune-b"));
    a.init();
    b.init();
    let ra = run(&a, 500, 1e-3, sine, &["a1"]);
    let rb = run(&b, 500, 1e-3, sine, &["a1"]);
    assert_eq!(ra, rb);
    assert_eq!(b.set(&["k_se", "c_se"], &[5014.1, 55.5]), OK);
    let (ra, rb) = (run_from(&a, 500), run_from(&b, 500));
    assert_ne!(ra, rb);
    // The softer seat transmits less to the head (the paper's point).
    let peak = |r: &Vec<Vec<f64>>| r.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
    assert!(peak(&rb) < peak(&ra));
}

fn run_from(inst: &Inst, n: usize) -> Vec<Vec<f64>> {
    let (xb, a1) = (inst.vrs(&["x_b", "v_b"]), inst.vrs(&["a1"]));
    let mut rows = vec![];
    let mut t = 0.5;
    for k in 0..n {
        t = 0.5 + k as f64 * 1e-3;
        let (x, v) = sine(t);
        assert_eq!(inst.set_vr(&xb, &[x, v]), OK);
        assert_eq!(inst.step(t, 1e-3), OK);
        let (s, y) = inst.get_vr(&a1);
        assert_eq!(s, OK);
        rows.push(y);
    }
    let _ = t;
    rows
}

#[test]
fn directional_derivatives_match_finite_differences_and_the_model_structure() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "dirder");
    inst.init();
    run(&inst, 300, 1e-3, sine, &["x1"]);
    let md = fmu.import.model_description();
    let inputs = ["x_b", "v_b"];
    let outputs: Vec<String> = md
        .get_model_variables()
        .filter(|v| format!("{:?}", v.causality) == "Output")
        .map(|v| v.name.clone())
        .collect();
    assert_eq!(outputs.len(), 27);
    let vars = &md.model_variables.variables;
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).unwrap() as u32 + 1;
    let structure = &md.model_structure.outputs.unknowns;
    for name in &outputs {
        let names: Vec<&str> = vec![name.as_str()];
        let vu = inst.vrs(&names);
        for input in inputs {
            let vk = inst.vrs(&[input]);
            let mut d = 0.0;
            assert_eq!(
                unsafe {
                    fmu.lib.fmi2GetDirectionalDerivative(
                        inst.c,
                        vu.as_ptr(),
                        1,
                        vk.as_ptr(),
                        1,
                        &1.0,
                        &mut d,
                    )
                },
                OK
            );
            // Finite difference: outputs are linear in the inputs, so a central difference
            // is exact up to rounding.
            let u0 = inst.get1(input);
            let e = 1e-3;
            assert_eq!(inst.set(&[input], &[u0 + e]), OK);
            let yp = inst.get1(name);
            assert_eq!(inst.set(&[input], &[u0 - e]), OK);
            let ym = inst.get1(name);
            assert_eq!(inst.set(&[input], &[u0]), OK);
            let fd = (yp - ym) / (2.0 * e);
            assert!(
                (d - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                "d{name}/d{input}: {d} vs {fd}"
            );
            // The model description declares exactly the direct dependencies there are.
            let unknown = structure
                .iter()
                .find(|u| u.index == index_of(name))
                .unwrap();
            let declared = unknown.dependencies.contains(&index_of(input));
            assert_eq!(
                declared,
                fd != 0.0,
                "{name} on {input}: declared {declared}, d = {fd}"
            );
        }
    }
}

#[test]
fn output_derivatives() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "outder");
    inst.init();
    run(&inst, 200, 1e-3, sine, &["x1"]);
    let (s, d) = inst.output_derivatives(&["x1", "v1", "x_se", "x1"], &[1, 1, 1, 2]);
    assert_eq!(s, OK);
    let (s, y) = inst.get(&["v1", "a1", "v_se", "a1"]);
    assert_eq!(s, OK);
    for (a, b) in d.iter().zip(&y) {
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    }
    assert_eq!(inst.output_derivatives(&["a1"], &[3]).0, ERROR);
    inst.assert_logged(&["order 3 for a1", "1 or 2"]);
    assert_eq!(inst.output_derivatives(&["x_b"], &[1]).0, ERROR);
    inst.assert_logged(&["x_b", "not an output"]);
}

/// A floor rising at a constant rate: with its derivatives given, the FMU's first-order hold
/// is exact, so 10 ms steps land where 1 ms steps do. Held inputs (zero-order hold) do not.
#[test]
fn input_derivatives_make_large_steps_exact() {
    let fmu = Fmu::load();
    let rate = 0.05; // m/s
    let go = |name: &str, h: f64, foh: bool| {
        let inst = Inst::new(&fmu, name);
        inst.init();
        let n = (0.5 / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            assert_eq!(inst.set(&["x_b", "v_b"], &[rate * t, rate]), OK);
            if foh {
                assert_eq!(
                    inst.set_input_derivatives(&["x_b", "v_b"], &[1, 1], &[rate, 0.0]),
                    OK
                );
            }
            assert_eq!(inst.step(t, h), OK);
        }
        let (s, y) = inst.get(&["x1", "a1", "ssws"]);
        assert_eq!(s, OK);
        y
    };
    let fine = go("foh-fine", 1e-3, true);
    let coarse = go("foh-coarse", 1e-2, true);
    let held = go("zoh-coarse", 1e-2, false);
    // a1 (≈ 2 mm/s²) is a sum of terms of ≈ 2.5e3 m/s² (k/m·x at x ≈ 25 mm): one rounding
    // of those is 2.3e-13 m/s², so its tolerance has a floor of 1e-12 m/s².
    let floor = [1e-3, 1e-2, 1e-3];
    for j in 0..3 {
        assert!(
            (fine[j] - coarse[j]).abs() < 1e-10 * fine[j].abs().max(floor[j]),
            "{j}: {fine:?} vs {coarse:?}"
        );
    }
    assert!(
        (held[0] - fine[0]).abs() > 1e-6,
        "zero-order hold should differ: {held:?} vs {fine:?}"
    );

    let inst = Inst::new(&fmu, "foh-bad");
    assert_eq!(inst.set_input_derivatives(&["x_b"], &[2], &[1.0]), ERROR);
    inst.assert_logged(&["order 2 for x_b", "expected order 1"]);
    assert_eq!(inst.set_input_derivatives(&["a1"], &[1], &[1.0]), ERROR);
    inst.assert_logged(&["a1", "not an input"]);
    assert_eq!(
        inst.set_input_derivatives(&["v_b"], &[1], &[f64::NAN]),
        ERROR
    );
    inst.assert_logged(&["v_b = NaN"]);
}

#[test]
fn logging_honours_categories_and_always_reports_errors() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "log");
    inst.init();
    // Off: an OK call says nothing, an error is still said.
    assert_eq!(inst.step(0.0, 1e-3), OK);
    assert!(inst.logs().is_empty());
    assert_eq!(inst.step(0.0, 1e-3), ERROR);
    assert_eq!(inst.logs().len(), 1);
    assert_eq!(inst.logs()[0].0, log::Level::Error);
    // logCalls on: every call is traced.
    assert_eq!(inst.set_debug_logging(true, &["logCalls"]), OK);
    assert_eq!(inst.step(1e-3, 1e-3), OK);
    inst.assert_logged(&["fmi2DoStep"]);
    let n = inst.logs().len();
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    assert_eq!(inst.step(2e-3, 1e-3), OK);
    assert_eq!(
        inst.logs().len(),
        n + 1,
        "only the fmi2SetDebugLogging call itself"
    );
    // Unknown category.
    assert_eq!(inst.set_debug_logging(true, &["logEverything"]), ERROR);
    inst.assert_logged(&["unknown log category \"logEverything\"", "logCalls"]);
    // Declared categories are the ones the FMU knows.
    let cats: Vec<String> = fmu
        .import
        .model_description()
        .log_categories
        .as_ref()
        .unwrap()
        .categories
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let names: Vec<&str> = cats.iter().map(|s| s.as_str()).collect();
    assert_eq!(inst.set_debug_logging(true, &names), OK);
}

/// What each of two calls logs: an OK step (category logCalls) and a status query the FMU
/// answers with fmi2Discard (category logStatusDiscard), as the messages each added.
fn logged_by_step_and_discard(inst: &Inst, t: f64) -> (Vec<String>, Vec<String>) {
    let since =
        |n: usize| -> Vec<String> { inst.logs()[n..].iter().map(|(_, m)| m.clone()).collect() };
    let n = inst.logs().len();
    assert_eq!(inst.step(t, 1e-3), OK);
    let step = since(n);
    let n = inst.logs().len();
    let mut s = 0;
    assert_eq!(
        unsafe {
            inst.fmu
                .lib
                .fmi2GetStatus(inst.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s)
        },
        DISCARD
    );
    (step, since(n))
}

#[test]
fn naming_a_log_category_switches_that_one_alone() {
    let fmu = Fmu::load();
    let guid = fmu.guid();
    let cs = sys::fmi2Type_fmi2CoSimulation;
    let inst = Inst::with(&fmu, "cat-off", cs, &guid, false).unwrap();
    inst.init();
    let mut t = 0.0;
    let mut next = |inst: &Inst| {
        t += 1e-3;
        logged_by_step_and_discard(inst, t - 1e-3)
    };
    let discard = |m: &Vec<String>| m.iter().any(|m| m.contains("never fmi2Pending"));
    let calls = |m: &Vec<String>, f: &str| m.iter().any(|m| m == f);
    // Logging off: neither.
    let (step, query) = next(&inst);
    assert!(step.is_empty() && query.is_empty(), "{step:?} {query:?}");
    // logStatusDiscard alone: the discard is said, the calls are not traced.
    assert_eq!(inst.set_debug_logging(true, &["logStatusDiscard"]), OK);
    let (step, query) = next(&inst);
    assert!(step.is_empty(), "logCalls is off: {step:?}");
    assert!(discard(&query) && query.len() == 1, "{query:?}");
    // logCalls alone: calls are traced, the discard is not said.
    assert_eq!(inst.set_debug_logging(false, &["logStatusDiscard"]), OK);
    assert_eq!(inst.set_debug_logging(true, &["logCalls"]), OK);
    let (step, query) = next(&inst);
    assert_eq!(step, ["fmi2DoStep"]);
    assert!(
        calls(&query, "fmi2GetStatus") && !discard(&query),
        "{query:?}"
    );
    // Both, then logCalls switched off by name: the discard stays on.
    assert_eq!(inst.set_debug_logging(true, &["logStatusDiscard"]), OK);
    let (step, query) = next(&inst);
    assert_eq!(step, ["fmi2DoStep"]);
    assert!(
        calls(&query, "fmi2GetStatus") && discard(&query),
        "{query:?}"
    );
    assert_eq!(inst.set_debug_logging(false, &["logCalls"]), OK);
    let (step, query) = next(&inst);
    assert!(step.is_empty(), "{step:?}");
    assert!(discard(&query) && query.len() == 1, "{query:?}");
    // An empty list switches every category.
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    let (step, query) = next(&inst);
    assert!(step.is_empty() && query.is_empty(), "{step:?} {query:?}");
    assert_eq!(inst.set_debug_logging(true, &[]), OK);
    let (step, query) = next(&inst);
    assert_eq!(step, ["fmi2DoStep"]);
    assert!(
        calls(&query, "fmi2GetStatus") && discard(&query),
        "{query:?}"
    );

    // Instantiated with logging on, every category is on; one named off leaves the others.
    let on = Inst::with(&fmu, "cat-on", cs, &guid, true).unwrap();
    on.init();
    let mut t = 0.0;
    let (step, query) = logged_by_step_and_discard(&on, t);
    t += 1e-3;
    assert_eq!(step, ["fmi2DoStep"]);
    assert!(discard(&query), "{query:?}");
    assert_eq!(on.set_debug_logging(false, &["logStatusDiscard"]), OK);
    let (step, query) = logged_by_step_and_discard(&on, t);
    assert_eq!(step, ["fmi2DoStep"]);
    assert!(
        calls(&query, "fmi2GetStatus") && !discard(&query),
        "{query:?}"
    );
}

#[test]
fn status_queries() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "status");
    inst.init();
    run(&inst, 10, 1e-3, sine, &["x1"]);
    let mut t = 0.0;
    assert_eq!(
        unsafe {
            fmu.lib
                .fmi2GetRealStatus(inst.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
        },
        OK
    );
    assert!((t - 0.01).abs() < 1e-12);
    let mut b = 1;
    assert_eq!(
        unsafe {
            fmu.lib
                .fmi2GetBooleanStatus(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut b)
        },
        OK
    );
    assert_eq!(b, 0);
    let mut s = 0;
    assert_eq!(inst.set_debug_logging(true, &["logStatusDiscard"]), OK);
    assert_eq!(
        unsafe {
            fmu.lib
                .fmi2GetStatus(inst.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s)
        },
        DISCARD
    );
    inst.assert_logged(&["never fmi2Pending"]);
    let mut p = std::ptr::null();
    assert_eq!(
        unsafe {
            fmu.lib
                .fmi2GetStringStatus(inst.c, sys::fmi2StatusKind_fmi2PendingStatus, &mut p)
        },
        DISCARD
    );
}
