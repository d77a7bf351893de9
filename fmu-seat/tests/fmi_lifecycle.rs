//! The FMU through its C API as a master loads it: a whole simulation, the calling-sequence
//! state machine, instantiation refusals and reset.

mod common;
#[path = "common/paper.rs"]
mod paper;
use common::*;
use fmi::fmi2::binding as sys;
use fmi::traits::FmiImport;

#[test]
fn full_simulation_of_the_passive_seat_on_the_sine_floor() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "full");
    assert_eq!(inst.setup(0.0, Some(5.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    // In initialisation mode the body rests at equilibrium with the floor.
    assert_eq!(inst.get1("x1"), 0.0);
    assert_eq!(inst.exit_init(), OK);
    let rows = run(&inst, 5000, 1e-3, sine, &["a1", "a_se", "ssws", "x1"]);
    let peak = |j: usize| rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
    println!("passive seat, sine floor, 0-5 s: peak |a1| = {:.4} m/s2 (paper 8.7921), peak |a_se| = {:.4}, peak |ssws| = {:.5} m, peak |x1| = {:.5} m",
        peak(0), peak(1), peak(2), peak(3));
    // The peaks are those of the exact solution of the paper's equations, to rounding.
    let mut oracle = paper::Oracle::new(paper::table1());
    let mut exact = [0.0f64; 4];
    for k in 0..5000 {
        let (x, v) = sine(k as f64 * 1e-3);
        oracle.set_inputs(x, v);
        oracle.step(1e-3);
        for (j, name) in ["a1", "a_se", "ssws", "x1"].iter().enumerate() {
            exact[j] = exact[j].max(oracle.output(name).abs());
        }
    }
    for (j, e) in exact.iter().enumerate() {
        assert!(
            (peak(j) - e).abs() <= 1e-10 * e,
            "peak {j}: {} vs exactly {e}",
            peak(j)
        );
    }
    // The paper's Table 6 gives 8.7921 m/s²; ours (8.7107) is within 1 % of it (docs/optimiser.md).
    assert!((peak(0) - 8.7921).abs() / 8.7921 < 0.01);
    // The same through the in-process model: the FMI shell adds nothing to the numbers.
    let mut seat = seat::model::Seat::new(seat::description::start_params()).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let (x, v) = sine(k as f64 * 1e-3);
        seat.set_input(0, x);
        seat.set_input(1, v);
        seat.step(1e-3).unwrap();
        assert_eq!(row[0], seat.output(seat::model::Output::A(1)));
    }
    // Past stopTime is refused.
    assert_eq!(inst.step(5.0, 1e-3), ERROR);
    inst.assert_logged(&["stopTime = 5"]);
    assert_eq!(inst.terminate(), OK);
}

/// Each illegal call in each state it is illegal in: fmi2Error, a message naming the call and
/// the state, and the instance still usable afterwards.
#[test]
fn illegal_call_sequences_are_refused_and_logged() {
    let fmu = Fmu::load();
    let x1 = [fmu.vr("x1")];
    let x_b = [fmu.vr("x_b")];
    type Call = fn(&Inst, &[u32], &[u32]) -> Status;
    let calls: Vec<(&str, Call)> = vec![
        ("fmi2SetupExperiment", |i, _, _| i.setup(0.0, None)),
        ("fmi2EnterInitializationMode", |i, _, _| i.enter_init()),
        ("fmi2ExitInitializationMode", |i, _, _| i.exit_init()),
        ("fmi2DoStep", |i, _, _| i.step(0.0, 1e-3)),
        ("fmi2Terminate", |i, _, _| i.terminate()),
        ("fmi2GetReal", |i, x1, _| i.get_vr(x1).0),
        ("fmi2SetReal", |i, _, xb| i.set_vr(xb, &[0.0])),
        ("fmi2SetRealInputDerivatives", |i, _, _| {
            i.set_input_derivatives(&["x_b"], &[1], &[0.0])
        }),
        ("fmi2GetRealOutputDerivatives", |i, _, _| {
            i.output_derivatives(&["x1"], &[1]).0
        }),
        ("fmi2CancelStep", |i, _, _| unsafe {
            i.fmu.lib.fmi2CancelStep(i.c)
        }),
        ("fmi2GetRealStatus", |i, _, _| {
            let mut t = 0.0;
            unsafe {
                i.fmu
                    .lib
                    .fmi2GetRealStatus(i.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)
            }
        }),
        ("fmi2GetDirectionalDerivative", |i, x1, xb| {
            let mut out = 0.0;
            unsafe {
                i.fmu.lib.fmi2GetDirectionalDerivative(
                    i.c,
                    x1.as_ptr(),
                    1,
                    xb.as_ptr(),
                    1,
                    &1.0,
                    &mut out,
                )
            }
        }),
    ];
    // The states, each reached by a legal sequence; per state, which calls are illegal there,
    // and the legal way on from it (which must still work after the illegal call).
    type Way = fn(&Inst);
    let states: [(&str, Way, &[&str], Way); 4] = [
        (
            "Instantiated",
            |_| {},
            &[
                "fmi2ExitInitializationMode",
                "fmi2DoStep",
                "fmi2Terminate",
                "fmi2GetReal",
                "fmi2GetRealOutputDerivatives",
                "fmi2CancelStep",
                "fmi2GetRealStatus",
                "fmi2GetDirectionalDerivative",
            ],
            |i| i.init(),
        ),
        (
            "InitializationMode",
            |i| {
                assert_eq!(i.setup(0.0, None), OK);
                assert_eq!(i.enter_init(), OK);
            },
            &[
                "fmi2SetupExperiment",
                "fmi2EnterInitializationMode",
                "fmi2DoStep",
                "fmi2Terminate",
                "fmi2GetRealOutputDerivatives",
                "fmi2CancelStep",
                "fmi2GetRealStatus",
            ],
            |i| assert_eq!(i.exit_init(), OK),
        ),
        (
            "StepComplete",
            |i| i.init(),
            &[
                "fmi2SetupExperiment",
                "fmi2EnterInitializationMode",
                "fmi2ExitInitializationMode",
                "fmi2CancelStep",
            ],
            |_| {},
        ),
        (
            "Terminated",
            |i| {
                i.init();
                assert_eq!(i.terminate(), OK);
            },
            &[
                "fmi2SetupExperiment",
                "fmi2EnterInitializationMode",
                "fmi2ExitInitializationMode",
                "fmi2DoStep",
                "fmi2Terminate",
                "fmi2SetReal",
                "fmi2SetRealInputDerivatives",
                "fmi2CancelStep",
            ],
            |i| {
                assert_eq!(i.reset(), OK);
                i.init();
            },
        ),
    ];
    let mut checked = 0;
    for (state, reach, illegal, onward) in states {
        for (name, call) in &calls {
            let inst = Inst::new(&fmu, &format!("seq-{state}-{name}"));
            reach(&inst);
            let status = call(&inst, &x1, &x_b);
            if illegal.contains(name) {
                assert_eq!(status, ERROR, "{name} in {state}");
                inst.assert_logged(&[name, "illegal call sequence", state]);
                checked += 1;
                // Still in the same state, and usable: the legal way on works.
                onward(&inst);
                assert_eq!(
                    inst.step(0.0, 1e-3),
                    OK,
                    "{name} in {state}: {:?}",
                    inst.logs()
                );
            } else {
                assert_ne!(status, ERROR, "{name} in {state}: {:?}", inst.logs());
            }
        }
    }
    assert_eq!(checked, 27);
}

#[test]
fn null_instance_is_an_error_not_a_crash() {
    let fmu = Fmu::load();
    let null = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmu.lib.fmi2DoStep(null, 0.0, 1e-3, 0), ERROR);
        assert_eq!(fmu.lib.fmi2Reset(null), ERROR);
        assert_eq!(
            fmu.lib
                .fmi2SetReal(null, std::ptr::null(), 0, std::ptr::null()),
            ERROR
        );
        fmu.lib.fmi2FreeInstance(null);
    }
}

#[test]
fn instantiate_refuses_what_it_cannot_be() {
    let fmu = Fmu::load();
    let cs = sys::fmi2Type_fmi2CoSimulation;
    assert!(Inst::with(
        &fmu,
        "wrong-guid",
        cs,
        "{00000000-0000-0000-0000-000000000000}",
        false
    )
    .is_none());
    let msg = &logs("wrong-guid")[0].1;
    assert!(
        msg.contains("fmuGUID = {00000000-0000-0000-0000-000000000000}")
            && msg.contains(&fmu.guid()),
        "{msg}"
    );

    // Model Exchange is offered beside Co-Simulation; a type that is neither is refused.
    assert!(Inst::with(
        &fmu,
        "model-exchange",
        sys::fmi2Type_fmi2ModelExchange,
        &fmu.guid(),
        false
    )
    .is_some());
    assert!(Inst::with(&fmu, "no-type", 7, &fmu.guid(), false).is_none());
    let msg = &logs("no-type")[0].1;
    assert!(
        msg.contains("fmuType = 7: expected fmi2ModelExchange (0) or fmi2CoSimulation (1)"),
        "{msg}"
    );

    // No logger: refused (and said on stderr, as there is nowhere else to say it).
    let mut cb = callbacks();
    cb.logger = None;
    let guid = std::ffi::CString::new(fmu.guid()).unwrap();
    let c = unsafe {
        fmu.lib.fmi2Instantiate(
            c"no-logger".as_ptr(),
            cs,
            guid.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    let c = unsafe {
        fmu.lib.fmi2Instantiate(
            c"no-callbacks".as_ptr(),
            cs,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    // No instance name.
    let cb = callbacks();
    let c = unsafe {
        fmu.lib.fmi2Instantiate(
            std::ptr::null(),
            cs,
            guid.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn version_and_platform() {
    let fmu = Fmu::load();
    assert_eq!(cstr(unsafe { fmu.lib.fmi2GetVersion() }), "2.0");
    assert_eq!(cstr(unsafe { fmu.lib.fmi2GetTypesPlatform() }), "default");
}

/// Every variable's value.
fn everything(inst: &Inst) -> Vec<f64> {
    let n = inst
        .fmu
        .import
        .model_description()
        .model_variables
        .variables
        .len() as u32;
    let vrs: Vec<u32> = (0..n).collect();
    let (s, v) = inst.get_vr(&vrs);
    assert_eq!(s, OK);
    v
}

/// Every variable's value in initialisation mode, entered from Instantiated.
fn everything_in_init_mode(inst: &Inst) -> Vec<f64> {
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    everything(inst)
}

#[test]
fn reset_returns_to_the_freshly_instantiated_state() {
    let fmu = Fmu::load();
    let fresh = Inst::new(&fmu, "reset-fresh");
    let start = everything_in_init_mode(&fresh);
    let inst = Inst::new(&fmu, "reset");
    // Every parameter and input away from its start value, and input derivatives set.
    let p = paper::random_params(11);
    let (names, values): (Vec<&str>, Vec<f64>) = paper::named(&p).into_iter().unzip();
    assert_eq!(inst.set(&names, &values), OK);
    assert_eq!(inst.set(&["x_b", "v_b"], &[0.01, 0.2]), OK);
    // Acceleration mode, so that the floor's own states move too.
    assert_eq!(inst.set(&["input_mode", "a_b"], &[2.0, 0.5]), OK);
    inst.init();
    let rows = run(&inst, 100, 1e-3, sine, &["a1"]);
    assert_eq!(
        inst.set_input_derivatives(&["x_b", "v_b"], &[1, 1], &[0.3, -2.0]),
        OK
    );
    assert_eq!(inst.step(0.1, 1e-3), OK);
    let before = everything(&inst);
    assert_eq!(inst.reset(), OK);
    // Illegal again before initialisation, as after fmi2Instantiate.
    assert_eq!(inst.step(0.101, 1e-3), ERROR);
    // Every start value is back.
    let after = everything_in_init_mode(&inst);
    for (k, (a, b)) in before.iter().zip(&start).enumerate() {
        let vars = &inst
            .fmu
            .import
            .model_description()
            .model_variables
            .variables;
        let name = &vars
            .iter()
            .find(|v| v.value_reference == k as u32)
            .unwrap()
            .name;
        assert_ne!(a, b, "{name} was never away from its start value");
    }
    assert_eq!(after, start, "after fmi2Reset");
    // Fixed parameters can be set again, and a second reset undoes that too.
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set(&["k1", "m3"], &[p.k1, p.m3]), OK);
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        everything_in_init_mode(&inst),
        start,
        "after a second fmi2Reset"
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(fresh.reset(), OK);
    inst.init();
    fresh.init();
    // The input derivatives are gone too: the runs are the same, bit for bit.
    let names = paper::output_names();
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    assert_eq!(
        run(&inst, 100, 1e-3, sine, &names),
        run(&fresh, 100, 1e-3, sine, &names)
    );
    // The parameters set before the reset did change the response.
    let other = Inst::new(&fmu, "reset-other");
    other.init();
    assert_ne!(rows, run(&other, 100, 1e-3, sine, &["a1"]));
}

/// The archives the tests assemble (`target/tmp/fmus/<pid>/`) are removed once their process
/// has ended, by the next test run's sweep; a running process's stay.
#[test]
fn archives_of_ended_test_processes_are_swept() {
    if std::env::var_os("SEAT_FMU").is_some() {
        return; // the shipped FMU: nothing assembled
    }
    let ours = fmu_path();
    let root = ours.parent().unwrap().parent().unwrap().to_path_buf();
    assert!(root.ends_with("fmus"), "{}", ours.display());
    // A process that has ended: its folder and its lock file, the lock free.
    let ended = root.join(u32::MAX.to_string());
    std::fs::create_dir_all(&ended).unwrap();
    std::fs::write(ended.join("seat-old.fmu"), b"stale").unwrap();
    std::fs::write(ended.with_extension("lock"), b"").unwrap();
    sweep(&root);
    assert!(!ended.exists() && !ended.with_extension("lock").exists());
    assert!(ours.is_file(), "this process's archive was swept");
    // Ours stays locked: another sweep, as a concurrent test run's, leaves it.
    sweep(&root);
    assert!(ours.is_file());
}
