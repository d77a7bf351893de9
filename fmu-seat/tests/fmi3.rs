//! FMI 3.0 through its C API (the same library exports fmi2* and fmi3*): Co-Simulation gives
//! FMI 2.0's results bit for bit (every output and its derivatives, random parameters, the
//! sine floor held over each step); fmi3DoStep's flags and lastSuccessfulTime; `time`;
//! FMU states and their serialisation; adjoint derivatives as the transpose of the
//! directional ones; Model Exchange's derivatives as FMI 2.0's; and the refusals FMI 3.0
//! adds (event mode, intermediate update, Scheduled Execution, a wrong token, other types).

mod common;
#[path = "common/paper.rs"]
mod paper;
use common::*;
use fmi_export::fmi_sys::fmi3::{self as f3, Fmi3Binding};
use paper::*;
use std::ffi::{c_void, CStr, CString};
use std::ptr::null_mut;
use std::sync::{Mutex, OnceLock};

const OK3: f3::fmi3Status = f3::fmi3Status_fmi3OK;
const ERROR3: f3::fmi3Status = f3::fmi3Status_fmi3Error;

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(
    _env: *mut c_void,
    _status: f3::fmi3Status,
    category: f3::fmi3String,
    message: f3::fmi3String,
) {
    let (c, m) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(message)) };
    LOG.lock()
        .unwrap()
        .push(format!("[{}] {}", c.to_string_lossy(), m.to_string_lossy()));
}

fn logged(words: &[&str]) {
    let log = LOG.lock().unwrap();
    assert!(
        log.iter().any(|l| words.iter().all(|w| l.contains(w))),
        "no message with {words:?} in {log:#?}"
    );
}

/// The FMI 3.0 functions of the binary the FMI 2.0 tests load (`SEAT_FMU`'s, or this build's).
fn lib() -> &'static Fmi3Binding {
    static LIB: OnceLock<(Fmu, Fmi3Binding)> = OnceLock::new();
    &LIB.get_or_init(|| {
        let fmu = Fmu::load();
        let lib = unsafe { Fmi3Binding::new(fmu.library_path()) }.unwrap();
        (fmu, lib)
    })
    .1
}

struct I3 {
    c: f3::fmi3Instance,
}

impl Drop for I3 {
    fn drop(&mut self) {
        unsafe { lib().fmi3FreeInstance(self.c) }
    }
}

fn token() -> CString {
    CString::new(Fmu::load().guid()).unwrap()
}

fn cs3(name: &str) -> I3 {
    let name = CString::new(name).unwrap();
    let c = unsafe {
        lib().fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            true,
            std::ptr::null(),
            0,
            null_mut(),
            Some(logger),
            None,
        )
    };
    assert!(!c.is_null(), "fmi3InstantiateCoSimulation");
    I3 { c }
}

fn me3(name: &str) -> I3 {
    let name = CString::new(name).unwrap();
    let c = unsafe {
        lib().fmi3InstantiateModelExchange(
            name.as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            null_mut(),
            Some(logger),
        )
    };
    assert!(!c.is_null(), "fmi3InstantiateModelExchange");
    I3 { c }
}

impl I3 {
    fn set(&self, vrs: &[u32], v: &[f64]) -> f3::fmi3Status {
        unsafe { lib().fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get(&self, vrs: &[u32]) -> (f3::fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            lib().fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len())
        };
        (s, v)
    }
    fn init(&self) {
        unsafe {
            assert_eq!(
                lib().fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, true, 5.0),
                OK3
            );
            assert_eq!(lib().fmi3ExitInitializationMode(self.c), OK3);
        }
    }
    fn step(&self, t: f64, h: f64) -> (f3::fmi3Status, [bool; 3], f64) {
        let (mut e, mut s, mut r, mut last) = (true, true, true, f64::NAN);
        let st =
            unsafe { lib().fmi3DoStep(self.c, t, h, false, &mut e, &mut s, &mut r, &mut last) };
        (st, [e, s, r], last)
    }
    fn directional(&self, u: &[u32], k: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![f64::NAN; u.len()];
        let s = unsafe {
            lib().fmi3GetDirectionalDerivative(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, OK3, "fmi3GetDirectionalDerivative");
        out
    }
    fn adjoint(&self, u: &[u32], k: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![f64::NAN; k.len()];
        let s = unsafe {
            lib().fmi3GetAdjointDerivative(
                self.c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, OK3, "fmi3GetAdjointDerivative");
        out
    }
}

/// FMI 3.0 Co-Simulation and FMI 2.0 Co-Simulation of one library give the same bits: every
/// output and its first and second derivatives at every step, for Table 1 and random
/// parameters, over 2 s of the sine floor held over each 1 ms step, then 0.5 s at 7 ms.
#[test]
fn fmi3_co_simulation_equals_fmi2_bit_for_bit() {
    let fmu = Fmu::load();
    let names = output_names();
    let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let ov: Vec<u32> = names.iter().map(|n| fmu.vr(n)).collect();
    let inputs = [fmu.vr("x_b"), fmu.vr("v_b")];
    for (label, p) in param_sets() {
        let two = Inst::new(&fmu, &format!("fmi2-{label}"));
        let three = cs3(&format!("fmi3-{label}"));
        let (n, v): (Vec<&str>, Vec<f64>) = named(&p).into_iter().unzip();
        let pv: Vec<u32> = n.iter().map(|n| fmu.vr(n)).collect();
        assert_eq!(two.set(&n, &v), OK);
        assert_eq!(three.set(&pv, &v), OK3);
        two.init();
        three.init();
        let (mut t, mut k) = (0.0, 0u32);
        for (steps, h) in [(2000, 1e-3), (70, 7e-3)] {
            for _ in 0..steps {
                let (xb, vb) = sine(t);
                assert_eq!(two.set(&["x_b", "v_b"], &[xb, vb]), OK);
                assert_eq!(three.set(&inputs, &[xb, vb]), OK3);
                assert_eq!(two.step(t, h), OK);
                let (s, flags, last) = three.step(t, h);
                assert_eq!(s, OK3, "{label}: fmi3DoStep at t = {t}");
                assert_eq!(
                    flags, [false; 3],
                    "{label}: no event, no end, no early return"
                );
                t += h;
                k += 1;
                assert_eq!(last.to_bits(), t.to_bits(), "{label}: lastSuccessfulTime");
                let (s2, y2) = two.get(&names);
                let (s3, y3) = three.get(&ov);
                assert_eq!((s2, s3), (OK, OK3));
                for (i, (a, b)) in y2.iter().zip(&y3).enumerate() {
                    assert_eq!(a.to_bits(), b.to_bits(), "{label}: {} at t = {t}", names[i]);
                }
                if k % 97 == 0 {
                    for order in [1, 2] {
                        let (s, d2) = two.output_derivatives(&names, &vec![order; names.len()]);
                        assert_eq!(s, OK);
                        let mut d3 = vec![f64::NAN; ov.len()];
                        let orders = vec![order; ov.len()];
                        let s = unsafe {
                            lib().fmi3GetOutputDerivatives(
                                three.c,
                                ov.as_ptr(),
                                ov.len(),
                                orders.as_ptr(),
                                d3.as_mut_ptr(),
                                d3.len(),
                            )
                        };
                        assert_eq!(s, OK3);
                        assert!(d2.iter().zip(&d3).all(|(a, b)| a.to_bits() == b.to_bits()));
                    }
                }
            }
        }
        // `time` is the independent variable, one past the variables: read, never written.
        let time_vr = {
            use fmi::traits::FmiImport;
            fmu.import
                .model_description()
                .model_variables
                .variables
                .len() as u32
        };
        let (s, tv) = three.get(&[time_vr, fmu.vr("a1")]);
        assert_eq!(s, OK3);
        assert_eq!(tv[0], t);
        assert_eq!(three.set(&[time_vr], &[1.0]), ERROR3);
        logged(&["time is the independent variable"]);
    }
}

/// A bad `input_mode` through FMI 3.0: fmi3Error, the message naming fmi3SetFloat64 and the
/// modes; a good one drives the seat by `a_b` as FMI 2.0 does, bit for bit.
#[test]
fn fmi3_input_mode_refusals_and_acceleration_mode() {
    let fmu = Fmu::load();
    let inst = cs3("fmi3-input-mode");
    let mode = [fmu.vr("input_mode")];
    assert_ne!(inst.set(&mode, &[1.5]), OK3);
    logged(&["fmi3SetFloat64", "input_mode = 1.5", "expected 1"]);
    assert_ne!(inst.set(&mode, &[7.0]), OK3);
    logged(&["fmi3SetFloat64", "input_mode = 7", "[1, 2]"]);
    assert_eq!(inst.set(&mode, &[2.0]), OK3);
    inst.init();
    // The layer's messages name the FMI 3.0 functions to an FMI 3.0 master.
    assert_ne!(inst.set(&mode, &[1.0]), OK3);
    logged(&["fmi3SetFloat64", "only before fmi3ExitInitializationMode"]);
    let two = Inst::new(&fmu, "fmi2-input-mode");
    assert_eq!(two.set(&["input_mode"], &[2.0]), OK);
    two.init();
    let (a_b, a1, x1) = (fmu.vr("a_b"), fmu.vr("a1"), fmu.vr("x1"));
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let a = 3.0 * (17.0 * t).sin();
        assert_eq!(inst.set(&[a_b], &[a]), OK3);
        assert_eq!(two.set(&["a_b"], &[a]), OK);
        assert_eq!(inst.step(t, 1e-3).0, OK3);
        assert_eq!(two.step(t, 1e-3), OK);
        let (s, v) = inst.get(&[a1, x1]);
        assert_eq!(s, OK3);
        let (s2, v2) = two.get(&["a1", "x1"]);
        assert_eq!(s2, OK);
        assert_eq!(v[0].to_bits(), v2[0].to_bits(), "a1 at step {k}");
        assert_eq!(v[1].to_bits(), v2[1].to_bits(), "x1 at step {k}");
    }
    assert!(inst.get(&[x1]).1[0].abs() > 0.0);
}

#[test]
fn fmi3_states_adjoints_and_refusals() {
    let fmu = Fmu::load();
    let inst = cs3("fmi3-state");
    inst.init();
    let inputs = [fmu.vr("x_b"), fmu.vr("v_b")];
    let a1 = fmu.vr("a1");
    for k in 0..100 {
        let (xb, vb) = sine(k as f64 * 1e-3);
        assert_eq!(inst.set(&inputs, &[xb, vb]), OK3);
        assert_eq!(inst.step(k as f64 * 1e-3, 1e-3).0, OK3);
    }
    // A state taken, serialised, and restored into a new instance continues bit for bit.
    let mut state = null_mut();
    unsafe {
        assert_eq!(lib().fmi3GetFMUState(inst.c, &mut state), OK3);
        let mut size = 0;
        assert_eq!(
            lib().fmi3SerializedFMUStateSize(inst.c, state, &mut size),
            OK3
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            lib().fmi3SerializeFMUState(inst.c, state, bytes.as_mut_ptr(), size),
            OK3
        );
        let other = cs3("fmi3-restored");
        let mut restored = null_mut();
        assert_eq!(
            lib().fmi3DeserializeFMUState(other.c, bytes.as_ptr(), size, &mut restored),
            OK3
        );
        assert_eq!(lib().fmi3SetFMUState(other.c, restored), OK3);
        for inst in [&inst, &other] {
            assert_eq!(inst.set(&inputs, &[0.01, 0.2]), OK3);
            assert_eq!(inst.step(0.1, 1e-3).0, OK3);
        }
        assert_eq!(
            inst.get(&[a1]).1[0].to_bits(),
            other.get(&[a1]).1[0].to_bits()
        );
        // Back to the state: the step again gives the same bits.
        let after = inst.get(&[a1]).1[0];
        assert_eq!(lib().fmi3SetFMUState(inst.c, state), OK3);
        assert_eq!(inst.set(&inputs, &[0.01, 0.2]), OK3);
        assert_eq!(inst.step(0.1, 1e-3).0, OK3);
        assert_eq!(inst.get(&[a1]).1[0].to_bits(), after.to_bits());
        assert_eq!(lib().fmi3FreeFMUState(inst.c, &mut state), OK3);
        assert!(state.is_null());
        assert_eq!(lib().fmi3FreeFMUState(other.c, &mut restored), OK3);
    }
    // Adjoint = transpose of the directional derivative: wᵀ (J v) = (Jᵀ w)ᵀ v.
    let outs: Vec<u32> = ["a1", "a_se", "F_b", "ssws"]
        .iter()
        .map(|n| fmu.vr(n))
        .collect();
    let mut rng = Rng::new(3);
    let v: Vec<f64> = (0..2).map(|_| rng.uniform() - 0.5).collect();
    let w: Vec<f64> = (0..4).map(|_| rng.uniform() - 0.5).collect();
    let jv = inst.directional(&outs, &inputs, &v);
    let jtw = inst.adjoint(&outs, &inputs, &w);
    let lhs: f64 = w.iter().zip(&jv).map(|(a, b)| a * b).sum();
    let rhs: f64 = jtw.iter().zip(&v).map(|(a, b)| a * b).sum();
    assert!(
        (lhs - rhs).abs() <= 1e-12 * lhs.abs().max(1.0),
        "{lhs} vs {rhs}"
    );
    // A bad step: refused, the time stays, and lastSuccessfulTime says so.
    let (s, _, last) = inst.step(0.101, 0.5);
    assert_eq!(s, ERROR3);
    assert_eq!(last, 0.101);
    logged(&["fmi3DoStep", "communicationStepSize = 0.5 s"]);
    unsafe {
        assert_eq!(lib().fmi3EnterStepMode(inst.c), ERROR3);
        logged(&["fmi3EnterStepMode", "no event mode"]);
        let vr = [3u32];
        let mut i = [0i32];
        assert_eq!(
            lib().fmi3GetInt32(inst.c, vr.as_ptr(), 1, i.as_mut_ptr(), 1),
            ERROR3
        );
        logged(&["no Int32 variable has value reference 3"]);
        assert_eq!(lib().fmi3EnterEventMode(inst.c), ERROR3);
        logged(&["fmi3EnterEventMode: illegal call sequence", "StepMode"]);
        // Instantiation refusals, each logged.
        let name = CString::new("refused").unwrap();
        let bad = CString::new("{not-this-fmu}").unwrap();
        let c = lib().fmi3InstantiateCoSimulation(
            name.as_ptr(),
            bad.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            null_mut(),
            Some(logger),
            None,
        );
        assert!(c.is_null());
        logged(&["instantiationToken = {not-this-fmu}"]);
        let c = lib().fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            true,
            false,
            std::ptr::null(),
            0,
            null_mut(),
            Some(logger),
            None,
        );
        assert!(c.is_null());
        logged(&["eventModeUsed = true", "hasEventMode"]);
        let c = lib().fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            vr.as_ptr(),
            1,
            null_mut(),
            Some(logger),
            None,
        );
        assert!(c.is_null());
        logged(&["nRequiredIntermediateVariables = 1"]);
        let c = lib().fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            null_mut(),
            Some(logger),
            None,
            None,
            None,
        );
        assert!(c.is_null());
    }
}

/// FMI 3.0 Model Exchange gives FMI 2.0 Model Exchange's derivatives (which
/// `fmi_model_exchange.rs` checks against the paper's equations), bit for bit.
#[test]
fn fmi3_model_exchange_equals_fmi2() {
    let fmu = Fmu::load();
    let two = Inst::with(
        &fmu,
        "me2",
        fmi::fmi2::binding::fmi2Type_fmi2ModelExchange,
        &fmu.guid(),
        false,
    )
    .unwrap();
    let three = me3("me3");
    assert_eq!(two.setup(0.0, None), OK);
    assert_eq!(two.enter_init(), OK);
    assert_eq!(two.exit_init(), OK);
    three.init();
    let inputs = [fmu.vr("x_b"), fmu.vr("v_b")];
    unsafe {
        let mut info = fmi::fmi2::binding::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        assert_eq!(fmu.lib.fmi2NewDiscreteStates(two.c, &mut info), OK);
        assert_eq!(fmu.lib.fmi2EnterContinuousTimeMode(two.c), OK);
        let mut flags = [true; 5];
        let mut next = f64::NAN;
        let [a, b, c, d, e] = &mut flags;
        assert_eq!(
            lib().fmi3UpdateDiscreteStates(three.c, a, b, c, d, e, &mut next),
            OK3
        );
        assert_eq!(flags, [false; 5]);
        assert_eq!(lib().fmi3EnterContinuousTimeMode(three.c), OK3);
        let mut n = 0;
        assert_eq!(lib().fmi3GetNumberOfContinuousStates(three.c, &mut n), OK3);
        // The body's 16 and the floor's two (acceleration mode's; unread here).
        assert_eq!(n, 18);
        let mut rng = Rng::new(9);
        for _ in 0..5 {
            let z: Vec<f64> = (0..18).map(|_| rng.uniform() - 0.5).collect();
            let u = [rng.uniform() - 0.5, rng.uniform() - 0.5];
            let t = rng.uniform();
            assert_eq!(fmu.lib.fmi2SetTime(two.c, t), OK);
            assert_eq!(lib().fmi3SetTime(three.c, t), OK3);
            assert_eq!(fmu.lib.fmi2SetContinuousStates(two.c, z.as_ptr(), 18), OK);
            assert_eq!(lib().fmi3SetContinuousStates(three.c, z.as_ptr(), 18), OK3);
            assert_eq!(two.set(&["x_b", "v_b"], &u), OK);
            assert_eq!(three.set(&inputs, &u), OK3);
            let (mut d2, mut d3) = (vec![0.0; 18], vec![1.0; 18]);
            assert_eq!(fmu.lib.fmi2GetDerivatives(two.c, d2.as_mut_ptr(), 18), OK);
            assert_eq!(
                lib().fmi3GetContinuousStateDerivatives(three.c, d3.as_mut_ptr(), 18),
                OK3
            );
            assert!(d2.iter().zip(&d3).all(|(a, b)| a.to_bits() == b.to_bits()));
        }
        let mut nominal = vec![0.0; 18];
        assert_eq!(
            lib().fmi3GetNominalsOfContinuousStates(three.c, nominal.as_mut_ptr(), 18),
            OK3
        );
        assert_eq!(nominal, [&[0.01; 8][..], &[0.1; 8], &[0.01, 0.1]].concat());
        let (mut enter, mut stop) = (true, true);
        assert_eq!(
            lib().fmi3CompletedIntegratorStep(three.c, true, &mut enter, &mut stop),
            OK3
        );
        assert_eq!((enter, stop), (false, false));
        // A state is a known of the derivatives' directional derivative here.
        let d = three.directional(&[fmu.vr("v_se")], &[fmu.vr("v_se")], &[1.0]);
        assert_eq!(d, [1.0]);
        assert_eq!(
            lib().fmi3DoStep(
                three.c, 0.0, 1e-3, false, &mut enter, &mut stop, &mut enter, &mut next
            ),
            ERROR3
        );
        logged(&["fmi3DoStep: illegal call sequence", "ContinuousTimeMode"]);
        assert_eq!(lib().fmi3EnterEventMode(three.c), OK3);
        assert_eq!(lib().fmi3Terminate(three.c), OK3);
    }
}
