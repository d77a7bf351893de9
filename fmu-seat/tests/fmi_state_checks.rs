//! FMU states the master cannot abuse: the registry refuses foreign, freed and other
//! instances' pointers without touching them, and deserialisation refuses every corruption
//! (checksum, and each field with a valid checksum) with a named error, leaving the instance
//! as it was. The byte layout is the one documented in fmi-export's `states` module; the
//! CRC-32 is computed here independently (bitwise, IEEE polynomial).

mod common;
use common::*;
use fmi::fmi2::binding as sys;

const OUT: [&str; 4] = ["a1", "a_se", "ssws", "F_total"];

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Offsets of the fields in a serialised state.
struct Layout {
    guid: usize,
    phase: usize,
    start: usize,
    time: usize,
    flag: usize,
    stop: usize,
    n_params: usize,
    params: usize,
    n_state: usize,
    state: usize,
}

fn layout(bytes: &[u8]) -> Layout {
    let g = u32::from_le_bytes(bytes[20..24].try_into().unwrap()) as usize;
    let phase = 24 + g;
    let n_params = phase + 4 + 8 + 8 + 1 + 8;
    let p = u32::from_le_bytes(bytes[n_params..n_params + 4].try_into().unwrap()) as usize;
    let n_state = n_params + 4 + 8 * p;
    Layout {
        guid: 24,
        phase,
        start: phase + 4,
        time: phase + 12,
        flag: phase + 20,
        stop: phase + 21,
        n_params,
        params: n_params + 4,
        n_state,
        state: n_state + 4,
    }
}

/// Recomputes the trailing checksum, so that only the field under test is wrong.
fn reseal(mut b: Vec<u8>) -> Vec<u8> {
    let n = b.len() - 4;
    let crc = crc32(&b[..n]);
    b[n..].copy_from_slice(&crc.to_le_bytes());
    b
}

fn put_f64(b: &mut [u8], at: usize, v: f64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

fn put_u32(b: &mut [u8], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// Every readable value (parameters, inputs, outputs, calculated parameters), by vr.
fn everything(inst: &Inst) -> Vec<f64> {
    let vrs: Vec<u32> = (0..57).collect();
    let (s, v) = inst.get_vr(&vrs);
    assert_eq!(s, OK);
    v
}

#[test]
fn the_layout_is_as_documented_and_the_checksum_is_crc32() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "layout");
    inst.init();
    run(&inst, 10, 1e-3, sine, &OUT);
    let (s, st) = inst.get_state();
    assert_eq!(s, OK);
    let b = inst.serialize(st);
    assert_eq!(&b[..8], b"FMI2XST\0");
    assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), 1);
    assert_eq!(
        u64::from_le_bytes(b[12..20].try_into().unwrap()),
        b.len() as u64
    );
    let l = layout(&b);
    assert_eq!(&b[l.guid..l.phase], fmu.guid().as_bytes());
    assert_eq!(
        u32::from_le_bytes(b[l.phase..l.phase + 4].try_into().unwrap()),
        1 << 2
    ); // StepComplete
    let time = f64::from_le_bytes(b[l.time..l.time + 8].try_into().unwrap());
    assert!((time - 0.01).abs() < 1e-12);
    assert_eq!(
        u32::from_le_bytes(b[l.n_params..l.params].try_into().unwrap()),
        27
    );
    assert_eq!(
        u32::from_le_bytes(b[l.n_state..l.state].try_into().unwrap()),
        24
    );
    assert_eq!(l.state + 24 * 8 + 4, b.len());
    let n = b.len() - 4;
    assert_eq!(
        crc32(&b[..n]),
        u32::from_le_bytes(b[n..].try_into().unwrap())
    );
    assert_eq!(inst.free_state(st), OK);
}

#[test]
fn every_corruption_is_refused_by_name_and_leaves_the_instance_unchanged() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "corrupt");
    assert_eq!(inst.setup(0.0, Some(4.0)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    run(&inst, 100, 1e-3, sine, &OUT);
    let (s, st) = inst.get_state();
    assert_eq!(s, OK);
    let good = inst.serialize(st);
    let l = layout(&good);
    let before = everything(&inst);

    type Edit = Box<dyn Fn(&mut Vec<u8>)>;
    let f64_at = |at: usize, v: f64| -> Edit { Box::new(move |b| put_f64(b, at, v)) };
    let u32_at = |at: usize, v: u32| -> Edit { Box::new(move |b| put_u32(b, at, v)) };
    let k_se = l.params; // vr 0
    let m3 = l.params + 8 * 5;
    let c1 = l.params + 8 * 18;
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        ("version", u32_at(8, 2), &["format version 2", "expected 1"]),
        ("length", Box::new(|b| b[12] ^= 1), &["says its length is"]),
        ("magic", Box::new(|b| b[0] = b'X'), &["magic"]),
        (
            "GUID",
            Box::new(move |b| b[l.guid + 3] ^= 0x01),
            &["GUID", "expected"],
        ),
        (
            "phase Fatal",
            u32_at(l.phase, 1 << 7),
            &["phase = 128 (Fatal)"],
        ),
        (
            "phase StepCanceled",
            u32_at(l.phase, 1 << 4),
            &["phase = 16 (StepCanceled)"],
        ),
        (
            "phase StepFailed",
            u32_at(l.phase, 1 << 3),
            &["phase = 8 (StepFailed)"],
        ),
        (
            "phase unknown",
            u32_at(l.phase, 3),
            &["phase = 3 (unknown)"],
        ),
        (
            "startTime NaN",
            f64_at(l.start, f64::NAN),
            &["startTime = NaN"],
        ),
        ("time inf", f64_at(l.time, f64::INFINITY), &["time = inf"]),
        (
            "time before start",
            f64_at(l.time, -1.0),
            &["time = -1 s is before startTime"],
        ),
        (
            "stop flag 2",
            Box::new(move |b| b[l.flag] = 2),
            &["stop-time flag = 2", "0 or 1"],
        ),
        (
            "stopTime NaN",
            f64_at(l.stop, f64::NAN),
            &["stopTime = NaN"],
        ),
        (
            "stopTime -inf",
            f64_at(l.stop, f64::NEG_INFINITY),
            &["stopTime = -inf"],
        ),
        (
            "stop before time",
            f64_at(l.stop, 0.05),
            &["times out of order"],
        ),
        (
            "stop without flag",
            Box::new(move |b| b[l.flag] = 0),
            &["stopTime = 4 s with the stop-time flag 0"],
        ),
        (
            "parameter count",
            u32_at(l.n_params, 26),
            &["26 parameters: expected 27"],
        ),
        (
            "state count",
            u32_at(l.n_state, 25),
            &["25 state values: expected 24"],
        ),
        (
            // The 27th parameter in value-reference order (vr 57).
            "input_mode 1.5",
            f64_at(l.params + 26 * 8, 1.5),
            &["input_mode = 1.5: expected 1"],
        ),
        (
            "k_se 1e100",
            f64_at(k_se, 1e100),
            &["k_se = 1e100 N/m", "valid range [100, 1e6]"],
        ),
        (
            "m3 negative",
            f64_at(m3, -1.0),
            &["m3 = -1 kg", "valid range"],
        ),
        ("c1 NaN", f64_at(c1, f64::NAN), &["c1 = NaN", "finite"]),
        (
            "state NaN",
            f64_at(l.state + 8 * 3, f64::NAN),
            &["state value 3 = NaN"],
        ),
        (
            "input inf",
            f64_at(l.state + 8 * 16, f64::INFINITY),
            &["state value 16 = inf"],
        ),
    ];
    for (what, edit, words) in &cases {
        let mut b = good.clone();
        edit(&mut b);
        // Unsealed, the checksum catches it (but for fields checked before it).
        let (s, fresh) = inst.deserialize(&b);
        assert_eq!(s, ERROR, "{what} unsealed");
        assert!(fresh.is_null());
        // Sealed with a valid checksum, the field's own check names it.
        let b = reseal(b);
        let (s, fresh) = inst.deserialize(&b);
        assert_eq!(s, ERROR, "{what}");
        assert!(fresh.is_null(), "{what}: a state was handed out");
        inst.assert_logged(&[&["fmi2DeSerializeFMUstate"], *words].concat());
        // Into an existing state: refused, and that state is left as it was.
        let mut target = st;
        let s = unsafe {
            fmu.lib
                .fmi2DeSerializeFMUstate(inst.c, b.as_ptr() as _, b.len(), &mut target)
        };
        assert_eq!(s, ERROR, "{what} into a state");
        assert_eq!(target, st);
        assert_eq!(everything(&inst), before, "{what}: the instance changed");
    }
    // A flipped byte anywhere past the header: the checksum.
    for at in [
        l.guid + 1,
        l.phase,
        l.time + 7,
        l.params + 100,
        l.state + 50,
        good.len() - 1,
    ] {
        let mut b = good.clone();
        b[at] ^= 0x10;
        assert_eq!(inst.deserialize(&b).0, ERROR, "byte {at}");
        inst.assert_logged(&["corrupted", "checksum", "CRC-32"]);
    }
    assert_eq!(everything(&inst), before);
    // The untouched bytes still load; the instance and the state it had go on as before.
    let (s, copy) = inst.deserialize(&good);
    assert_eq!(s, OK);
    let twin = Inst::new(&fmu, "corrupt-twin");
    assert_eq!(twin.deserialize(&good).0, OK);
    let ahead = run_from(&inst, 0.1, 50);
    assert_eq!(inst.set_state(copy), OK);
    assert_eq!(run_from(&inst, 0.1, 50), ahead);
    assert_eq!(inst.set_state(st), OK);
    assert_eq!(run_from(&inst, 0.1, 50), ahead);
    // Terminate is legal from the restored StepComplete, as it must be.
    assert_eq!(inst.terminate(), OK);
    for s in [st, copy] {
        assert_eq!(inst.free_state(s), OK);
    }
}

fn run_from(inst: &Inst, t0: f64, n: usize) -> Vec<Vec<f64>> {
    let (inputs, outputs) = (inst.vrs(&["x_b", "v_b"]), inst.vrs(&OUT));
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * 1e-3;
            let (x, v) = sine(t);
            assert_eq!(inst.set_vr(&inputs, &[x, v]), OK);
            assert_eq!(inst.step(t, 1e-3), OK, "{:?}", inst.logs());
            let (s, y) = inst.get_vr(&outputs);
            assert_eq!(s, OK);
            y
        })
        .collect()
}

/// Calls that take an FMU state, each with `s`; all must refuse a state that is not the
/// instance's own.
fn uses(inst: &Inst, s: sys::fmi2FMUstate) -> Vec<(&'static str, Status)> {
    let lib = &inst.fmu.lib;
    let mut size = 0usize;
    let mut buf = [0u8; 4096];
    let mut over = s;
    let mut freed = s;
    unsafe {
        vec![
            ("fmi2SetFMUstate", lib.fmi2SetFMUstate(inst.c, s)),
            (
                "fmi2SerializedFMUstateSize",
                lib.fmi2SerializedFMUstateSize(inst.c, s, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                lib.fmi2SerializeFMUstate(inst.c, s, buf.as_mut_ptr() as _, buf.len()),
            ),
            ("fmi2GetFMUstate", lib.fmi2GetFMUstate(inst.c, &mut over)),
            ("fmi2FreeFMUstate", lib.fmi2FreeFMUstate(inst.c, &mut freed)),
        ]
    }
}

fn assert_refused(inst: &Inst, s: sys::fmi2FMUstate, what: &str) {
    let calls = uses(inst, s);
    let logs = inst.logs();
    let logs = &logs[logs.len() - calls.len()..];
    for ((func, status), (_, msg)) in calls.iter().zip(logs) {
        assert_eq!(*status, ERROR, "{func} with {what}");
        assert!(
            msg.contains(func) && msg.contains("is not one this instance holds"),
            "{what}: {msg}"
        );
    }
}

#[test]
fn the_registry_refuses_foreign_freed_and_other_instances_states() {
    let fmu = Fmu::load();
    let a = Inst::new(&fmu, "reg-a");
    let b = Inst::new(&fmu, "reg-b");
    a.init();
    b.init();
    run(&a, 20, 1e-3, sine, &OUT);
    // Foreign pointers: to the stack, to the heap, to nowhere, to unmapped memory. None is
    // ever read (a read of the last would crash the test).
    let mut local = [0u64; 64];
    let heap = Box::into_raw(Box::new([0x5345_4154_5354_4154u64; 64]));
    for (what, p) in [
        ("a stack pointer", local.as_mut_ptr() as sys::fmi2FMUstate),
        ("a heap pointer", heap as sys::fmi2FMUstate),
        ("an unmapped address", std::ptr::without_provenance_mut(8)),
        ("the instance itself", a.c),
    ] {
        assert_refused(&a, p, what);
    }
    drop(unsafe { Box::from_raw(heap) });
    assert!(local.iter().all(|&v| v == 0));
    // Another instance's state.
    let (s, sb) = b.get_state();
    assert_eq!(s, OK);
    assert_refused(&a, sb, "b's state");
    // ...which stays valid for b.
    assert_eq!(b.set_state(sb), OK);
    // A freed state.
    let (s, sa) = a.get_state();
    assert_eq!(s, OK);
    let expect = run_from(&a, 0.02, 10);
    assert_eq!(a.set_state(sa), OK);
    assert_eq!(run_from(&a, 0.02, 10), expect);
    assert_eq!(a.free_state(sa), OK);
    assert_refused(&a, sa, "a freed state");
    // A new state never reuses a freed handle.
    let (s, again) = a.get_state();
    assert_eq!(s, OK);
    assert_ne!(again, sa);
    // NULL is refused where a state is needed, and freeing NULL is a no-op.
    assert_eq!(a.set_state(std::ptr::null_mut()), ERROR);
    a.assert_logged(&["FMU state is NULL"]);
    assert_eq!(a.free_state(std::ptr::null_mut()), OK);
    // The instance is unharmed: it still simulates.
    assert_eq!(a.step(0.03, 1e-3), OK);
    assert_eq!(a.free_state(again), OK);
    assert_eq!(b.free_state(sb), OK);
}
