//! One communication step as a master does it, through the FMI C API of the built seat.so
//! (set x_b, v_b; fmi2DoStep of 1 ms; get a1, a_se, ssws), the same through FMI 3.0
//! (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64, the same library), beside the bare in-process model
//! step, so the FMI overhead shows, and the step's matrix–vector product alone, beside the
//! serial form it replaced. Measures `SEAT_FMU` (e.g. target/fmu/seat.fmu, scripts/build-fmu.sh),
//! else this build's own library.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use seat::description::start_params;
use seat::model::{Output, Seat};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "bench");
    inst.init();
    let inputs = inst.vrs(&["x_b", "v_b"]);
    let outputs = inst.vrs(&["a1", "a_se", "ssws"]);
    let lib = &fmu.lib;
    let mut t = 0.0;
    let mut y = [0.0; 3];
    c.bench_function(
        "fmi: set x_b v_b + fmi2DoStep 1 ms + get a1 a_se ssws",
        |b| {
            b.iter(|| unsafe {
                let u = [black_box(0.01), black_box(0.1)];
                lib.fmi2SetReal(inst.c, inputs.as_ptr(), 2, u.as_ptr());
                lib.fmi2DoStep(inst.c, t, 1e-3, 1);
                t += 1e-3;
                lib.fmi2GetReal(inst.c, outputs.as_ptr(), 3, y.as_mut_ptr());
                black_box(y)
            })
        },
    );

    // The same step through FMI 3.0 (the same library exports fmi3*), in the same run.
    // The floor's acceleration as the input (input_mode = 2): the same product, plus the
    // floor's own two states.
    let acc = Inst::new(&fmu, "bench-acceleration");
    assert_eq!(acc.set(&["input_mode"], &[2.0]), OK);
    acc.init();
    let a_b = acc.vrs(&["a_b"]);
    let mut ta = 0.0;
    c.bench_function(
        "fmi: input_mode 2, set a_b + fmi2DoStep 1 ms + get a1 a_se ssws",
        |b| {
            b.iter(|| unsafe {
                let u = [black_box(0.3)];
                lib.fmi2SetReal(acc.c, a_b.as_ptr(), 1, u.as_ptr());
                lib.fmi2DoStep(acc.c, ta, 1e-3, 1);
                ta += 1e-3;
                lib.fmi2GetReal(acc.c, outputs.as_ptr(), 3, y.as_mut_ptr());
                black_box(y)
            })
        },
    );

    let lib3 = unsafe { fmi_export::fmi_sys::fmi3::Fmi3Binding::new(fmu.library_path()).unwrap() };
    let token = std::ffi::CString::new(fmu.guid()).unwrap();
    let c3 = unsafe {
        lib3.fmi3InstantiateCoSimulation(
            c"bench3".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!c3.is_null());
    unsafe {
        lib3.fmi3EnterInitializationMode(c3, false, 0.0, 0.0, false, 0.0);
        lib3.fmi3ExitInitializationMode(c3);
    }
    let mut t3 = 0.0;
    let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
    c.bench_function(
        "fmi3: set x_b v_b + fmi3DoStep 1 ms + get a1 a_se ssws",
        |b| {
            b.iter(|| unsafe {
                let u = [black_box(0.01), black_box(0.1)];
                lib3.fmi3SetFloat64(c3, inputs.as_ptr(), 2, u.as_ptr(), 2);
                lib3.fmi3DoStep(
                    c3, t3, 1e-3, true, &mut event, &mut stop, &mut early, &mut last,
                );
                t3 += 1e-3;
                lib3.fmi3GetFloat64(c3, outputs.as_ptr(), 3, y.as_mut_ptr(), 3);
                black_box(y)
            })
        },
    );
    unsafe { lib3.fmi3FreeInstance(c3) };

    let orders = [1, 1];
    c.bench_function(
        "fmi: as above, with input derivatives (first-order hold)",
        |b| {
            b.iter(|| unsafe {
                let u = [black_box(0.01), black_box(0.1)];
                lib.fmi2SetReal(inst.c, inputs.as_ptr(), 2, u.as_ptr());
                lib.fmi2SetRealInputDerivatives(
                    inst.c,
                    inputs.as_ptr(),
                    2,
                    orders.as_ptr(),
                    [0.1, -0.5].as_ptr(),
                );
                lib.fmi2DoStep(inst.c, t, 1e-3, 1);
                t += 1e-3;
                lib.fmi2GetReal(inst.c, outputs.as_ptr(), 3, y.as_mut_ptr());
                black_box(y)
            })
        },
    );

    let system = seat::model::System::new(&start_params());
    c.bench_function(
        "model: exact discretisation for a new h or parameter (expm 20x20)",
        |b| b.iter(|| black_box(seat::model::Discrete::new(&system, black_box(1e-3)))),
    );

    let d = seat::model::Discrete::new(&system, 1e-3).unwrap();
    let mut z = seat::model::StateVec::from_fn(|i, _| 1e-3 * (i as f64 - 7.5));
    let u = seat::model::InputVec::new(0.01, 0.1);
    c.bench_function(
        "model: step product [Φ Γ₀]·[z; u], 4 partial sums",
        |b| {
            b.iter(|| {
                d.advance(&mut z, black_box(&u), None);
                black_box(&z);
            })
        },
    );
    let (phi, gamma0) = (d.phi(), d.gamma0());
    let (phi, gamma0) = (phi.as_slice(), gamma0.as_slice());
    let mut z = seat::model::StateVec::from_fn(|i, _| 1e-3 * (i as f64 - 7.5));
    c.bench_function(
        "model: the same product, one serial sum per row (the previous kernel)",
        |b| {
            b.iter(|| {
                let next = serial(phi, z.as_slice(), gamma0, black_box(u.as_slice()));
                z.copy_from_slice(&next);
                black_box(&z);
            })
        },
    );

    let mut seat = Seat::new(start_params()).unwrap();
    c.bench_function(
        "model: set inputs + step 1 ms + a1 a_se ssws (in process)",
        |b| {
            b.iter(|| {
                seat.set_input(0, black_box(0.01));
                seat.set_input(1, black_box(0.1));
                seat.step(1e-3).unwrap();
                black_box([
                    seat.output(Output::A(1)),
                    seat.output(Output::A(0)),
                    seat.output(Output::Ssws),
                ])
            })
        },
    );

    c.bench_function(
        "fmi: 5 s of simulated time (5000 steps of 1 ms, sine floor)",
        |b| {
            b.iter(|| {
                let inst = Inst::new(&fmu, "bench-5s");
                inst.init();
                for k in 0..5000 {
                    let tk = k as f64 * 1e-3;
                    let (x, v) = sine(tk);
                    unsafe {
                        lib.fmi2SetReal(inst.c, inputs.as_ptr(), 2, [x, v].as_ptr());
                        lib.fmi2DoStep(inst.c, tk, 1e-3, 1);
                        lib.fmi2GetReal(inst.c, outputs.as_ptr(), 3, y.as_mut_ptr());
                    }
                }
                black_box(y)
            })
        },
    );
}

/// The product as it was before the partial sums: every row accumulates its 18 products
/// one after another, multiversioned the same way, for comparison.
#[multiversion::multiversion(targets("x86_64+avx512f", "x86_64+avx2"))]
fn serial(phi: &[f64], z: &[f64], g0: &[f64], u: &[f64]) -> [f64; 16] {
    let mut next = [0.0; 16];
    for (cols, w) in [(phi, z), (g0, u)] {
        for (col, &wj) in cols.chunks_exact(16).zip(w) {
            for (y, c) in next.iter_mut().zip(col) {
                *y += c * wj;
            }
        }
    }
    next
}

criterion_group!(benches, bench);
criterion_main!(benches);
