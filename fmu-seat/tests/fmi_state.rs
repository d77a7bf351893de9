//! FMU state get/set and (de)serialisation round trips, many instances on many threads,
//! and variable communication step sizes.

use common::*;
use test_support::capi as common;

const OUT: [&str; 5] = ["a1", "a_se", "ssws", "x1", "F_b"];

#[test]
fn get_and_set_state_resumes_bit_identically() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "state");
    inst.init();
    run(&inst, 700, 1e-3, sine, &OUT);
    let (s, state) = inst.get_state();
    assert_eq!(s, OK);
    let shifted = |t: f64| sine(t + 0.7);
    let first = run_at(&inst, 0.7, 800, shifted);
    // Back to t = 0.7 s: the same steps give the same numbers, bit for bit.
    assert_eq!(inst.set_state(state), OK);
    let again = run_at(&inst, 0.7, 800, shifted);
    assert_eq!(first, again);
    // Overwriting a state in place (fmi2GetFMUstate on an existing one) then restoring it.
    let mut st = state;
    assert_eq!(unsafe { fmu.lib.fmi2GetFMUstate(inst.c, &mut st) }, OK);
    assert_eq!(st, state);
    assert_eq!(inst.free_state(state), OK);
    assert_eq!(inst.set_state(std::ptr::null_mut()), ERROR);
    inst.assert_logged(&["FMU state is NULL"]);
}

#[test]
fn serialized_state_resumes_bit_identically_in_another_instance() {
    let fmu = Fmu::load();
    let a = Inst::new(&fmu, "ser-a");
    assert_eq!(a.set(&["k_se", "m3"], &[42934.0, 30.0]), OK);
    a.init();
    run(&a, 300, 1e-3, sine, &OUT);
    // Input derivatives are part of the state too.
    assert_eq!(a.set_input_derivatives(&["x_b"], &[1], &[0.3]), OK);
    let (s, state) = a.get_state();
    assert_eq!(s, OK);
    let bytes = a.serialize(state);
    assert_eq!(a.free_state(state), OK);
    let shifted = |t: f64| sine(t + 0.3);
    let mut expected = vec![];
    assert_eq!(a.step(0.3, 1e-3), OK);
    expected.push(get_ok(&a));
    expected.extend(run_at(&a, 0.301, 400, shifted));

    // A fresh instance, never initialised, takes it up: parameters, phase, time and all.
    let b = Inst::new(&fmu, "ser-b");
    let (s, state) = b.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(b.set_state(state), OK);
    assert_eq!(b.get(&["k_se", "m3"]).1, [42934.0, 30.0]);
    let mut got = vec![];
    assert_eq!(b.step(0.3, 1e-3), OK);
    got.push(get_ok(&b));
    got.extend(run_at(&b, 0.301, 400, shifted));
    assert_eq!(expected, got);
    assert_eq!(b.free_state(state), OK);

    // Damaged bytes are refused with a reason.
    let (s, _) = b.deserialize(&bytes[..bytes.len() - 1]);
    assert_eq!(s, ERROR);
    b.assert_logged(&["fmi2DeSerializeFMUstate", "bytes: expected"]);
    let mut other = bytes.clone();
    other[40] ^= 0xff;
    assert_eq!(b.deserialize(&other).0, ERROR);
    b.assert_logged(&["corrupted", "checksum"]);
    // Too small a buffer for serialisation.
    let (s, state) = b.get_state();
    assert_eq!(s, OK);
    let mut small = [0u8; 8];
    assert_eq!(
        unsafe {
            fmu.lib
                .fmi2SerializeFMUstate(b.c, state, small.as_mut_ptr() as _, 8)
        },
        ERROR
    );
    b.assert_logged(&["size = 8 bytes"]);
    assert_eq!(b.free_state(state), OK);
}

/// Steps from `t0` for `n` steps of 1 ms on `floor(t - t0)`.
fn run_at(inst: &Inst, t0: f64, n: usize, floor: impl Fn(f64) -> (f64, f64)) -> Vec<Vec<f64>> {
    let (inputs, outputs) = (inst.vrs(&["x_b", "v_b"]), inst.vrs(&OUT));
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * 1e-3;
            let (x, v) = floor(k as f64 * 1e-3);
            assert_eq!(inst.set_vr(&inputs, &[x, v]), OK);
            assert_eq!(inst.step(t, 1e-3), OK);
            let (s, y) = inst.get_vr(&outputs);
            assert_eq!(s, OK, "get at t = {t}");
            y
        })
        .collect()
}

fn get_ok(inst: &Inst) -> Vec<f64> {
    let (s, y) = inst.get(&OUT);
    assert_eq!(s, OK);
    y
}

/// Each instance its own seat stiffness, so a mixed-up instance would show.
fn simulate(fmu: &Fmu, i: usize) -> Vec<Vec<f64>> {
    let inst = Inst::new(fmu, &format!("par-{i}"));
    assert_eq!(
        inst.set(
            &["k_se", "c_se"],
            &[5000.0 + 1000.0 * i as f64, 50.0 + 10.0 * i as f64]
        ),
        OK
    );
    inst.init();
    run(&inst, 2000, 1e-3, sine, &OUT)
}

#[test]
fn sixty_four_instances_on_eight_threads_match_the_serial_run() {
    let fmu = Fmu::load();
    let serial: Vec<_> = (0..64).map(|i| simulate(&fmu, i)).collect();
    let mut parallel: Vec<Option<Vec<Vec<f64>>>> = vec![None; 64];
    std::thread::scope(|s| {
        for (chunk_id, chunk) in parallel.chunks_mut(8).enumerate() {
            let fmu = &fmu;
            s.spawn(move || {
                // Eight threads, each running its eight instances in turn.
                for (j, slot) in chunk.iter_mut().enumerate() {
                    *slot = Some(simulate(fmu, chunk_id * 8 + j));
                }
            });
        }
    });
    for (i, (a, b)) in serial.iter().zip(&parallel).enumerate() {
        assert_eq!(Some(a), b.as_ref(), "instance {i}");
    }
    assert_ne!(serial[0], serial[1]);
}

#[test]
fn interleaved_instances_do_not_share_state() {
    let fmu = Fmu::load();
    let insts: Vec<Inst> = (0..16)
        .map(|i| Inst::new(&fmu, &format!("ilv-{i}")))
        .collect();
    for (i, inst) in insts.iter().enumerate() {
        assert_eq!(inst.set(&["k_se"], &[5000.0 + 1000.0 * i as f64]), OK);
        inst.init();
    }
    let xb = fmu.vr("x_b");
    let mut rows = vec![vec![]; 16];
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        for (i, inst) in insts.iter().enumerate() {
            assert_eq!(inst.set_vr(&[xb], &[sine(t).0]), OK);
            assert_eq!(inst.step(t, 1e-3), OK, "instance {i} at t = {t}");
            rows[i].push(inst.get1("a1"));
        }
    }
    for (i, r) in rows.iter().enumerate() {
        let inst = Inst::new(&fmu, &format!("ilv-alone-{i}"));
        assert_eq!(inst.set(&["k_se"], &[5000.0 + 1000.0 * i as f64]), OK);
        inst.init();
        let alone: Vec<f64> = (0..500)
            .map(|k| {
                let t = k as f64 * 1e-3;
                assert_eq!(inst.set_vr(&[xb], &[sine(t).0]), OK);
                assert_eq!(inst.step(t, 1e-3), OK);
                inst.get1("a1")
            })
            .collect();
        assert_eq!(r, &alone, "instance {i}");
    }
}

/// The exact solution does not depend on how time is cut into steps: with the floor held at a
/// constant height, irregular steps land where regular ones do.
#[test]
fn variable_step_sizes_land_where_regular_steps_do() {
    let fmu = Fmu::load();
    let go = |name: &str, steps: &[f64]| {
        let inst = Inst::new(&fmu, name);
        assert_eq!(inst.set(&["x_b"], &[0.0]), OK);
        inst.init();
        assert_eq!(inst.set(&["x_b"], &[0.02]), OK); // a step of the floor at t = 0
        let mut t = 0.0;
        for &h in steps {
            assert_eq!(inst.step(t, h), OK, "step {h} at {t}");
            t += h;
        }
        let (s, y) = inst.get(&["x1", "v1", "a1", "ssws", "F_b"]);
        assert_eq!(s, OK);
        (t, y)
    };
    let regular: Vec<f64> = vec![1e-3; 1000];
    let mut irregular = vec![];
    let pattern: [f64; 7] = [0.5e-3, 2.5e-3, 1e-3, 0.25e-3, 0.75e-3, 3e-3, 2e-3];
    let mut total: f64 = 0.0;
    while total < 1.0 - 1e-9 {
        let h = pattern[irregular.len() % pattern.len()].min(1.0 - total);
        irregular.push(h);
        total += h;
    }
    let (ta, a) = go("var-regular", &regular);
    let (tb, b) = go("var-irregular", &irregular);
    assert!((ta - tb).abs() < 1e-12);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "{a:?} vs {b:?}");
    }
    assert!(irregular.len() > 100);
}

/// `stopTime` is part of the state: restored with it, a stop time is enforced where none was
/// set, and a state without one lifts the stop time the instance had.
#[test]
fn a_serialized_state_carries_the_stop_time() {
    let fmu = Fmu::load();
    let serialized = |name: &str, stop: Option<f64>| {
        let inst = Inst::new(&fmu, name);
        assert_eq!(inst.setup(0.0, stop), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), OK);
        run(&inst, 300, 1e-3, sine, &OUT);
        let (s, state) = inst.get_state();
        assert_eq!(s, OK);
        let bytes = inst.serialize(state);
        assert_eq!(inst.free_state(state), OK);
        bytes
    };
    let restored = |name: &str, bytes: &[u8], stop: Option<f64>| {
        let inst = Inst::new(&fmu, name);
        assert_eq!(inst.setup(0.0, stop), OK);
        inst.init();
        let (s, state) = inst.deserialize(bytes);
        assert_eq!(s, OK);
        assert_eq!(inst.set_state(state), OK);
        assert_eq!(inst.free_state(state), OK);
        inst
    };
    // Stepping from t = 0.3 s to 0.4 s in 10 ms steps: how far it gets.
    let reach = |inst: &Inst| {
        let mut t = 0.3;
        while t < 0.4 - 1e-9 {
            if inst.step(t, 0.01) != OK {
                break;
            }
            t += 0.01;
        }
        t
    };
    let with_stop = serialized("stop-a", Some(0.35));
    let b = restored("stop-b", &with_stop, None);
    let end = reach(&b);
    assert!((end - 0.35).abs() < 1e-9, "stopped at {end}");
    b.assert_logged(&["fmi2DoStep", "stopTime = 0.35"]);
    let without = serialized("stop-c", None);
    let d = restored("stop-d", &without, Some(0.32));
    assert!(
        (reach(&d) - 0.4).abs() < 1e-9,
        "the state lifts stopTime 0.32"
    );
}
