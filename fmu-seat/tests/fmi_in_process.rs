//! The FMI layer in process (the rlib, not the built FMU), where the test can see inside:
//! FMU states are freed with the instance, and the hot path (set 2 inputs, step, get 3
//! outputs) allocates nothing, counted by a global allocator.

use fmi::fmi2::binding as sys;
use fmi_export::{abi, live_states};
use seat::description::{vr, GUID};
use seat::fmu::SeatModel;
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use test_support::capi::callbacks;

/// Counts the allocations of the threads that ask for it (not the test harness's).
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNT_HERE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNT_HERE.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The tests share the process-wide counters: one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

const OK: sys::fmi2Status = sys::fmi2Status_fmi2OK;
type M = SeatModel;

fn instantiate(cb: &sys::fmi2CallbackFunctions, name: &str) -> sys::fmi2Component {
    let (name, guid) = (CString::new(name).unwrap(), CString::new(GUID).unwrap());
    let c = unsafe {
        abi::instantiate::<M>(
            name.as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            cb,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(abi::setup_experiment::<M>(c, 0.0, 0, 0.0), OK);
        assert_eq!(abi::enter_initialization_mode::<M>(c), OK);
        assert_eq!(abi::exit_initialization_mode::<M>(c), OK);
    }
    c
}

#[test]
fn fmu_states_are_freed_with_the_instance() {
    let _serial = SERIAL.lock().unwrap();
    let cb = callbacks();
    let before = live_states();
    let c = instantiate(&cb, "held");
    let other = instantiate(&cb, "other");
    let mut held = vec![];
    for k in 0..5 {
        let mut s = std::ptr::null_mut();
        unsafe {
            assert_eq!(abi::do_step::<M>(c, k as f64 * 1e-3, 1e-3), OK);
            assert_eq!(abi::get_fmu_state::<M>(c, &mut s), OK);
        }
        held.push(s);
    }
    // Serialised and read back: one more.
    let mut size = 0;
    let mut bytes = vec![0u8; 4096];
    let mut copy = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            abi::serialized_fmu_state_size::<M>(c, held[0], &mut size),
            OK
        );
        assert_eq!(
            abi::serialize_fmu_state::<M>(c, held[0], bytes.as_mut_ptr() as _, size),
            OK
        );
        assert_eq!(
            abi::deserialize_fmu_state::<M>(c, bytes.as_ptr() as _, size, &mut copy),
            OK
        );
    }
    let mut theirs = std::ptr::null_mut();
    unsafe { assert_eq!(abi::get_fmu_state::<M>(other, &mut theirs), OK) };
    assert_eq!(live_states(), before + 7);
    assert_eq!(unsafe { abi::states_held::<M>(c) }, Some(6));
    // Freeing one: one fewer. A reset keeps the rest (the master may restore one after it).
    let mut first = held[0];
    unsafe {
        assert_eq!(abi::free_fmu_state::<M>(c, &mut first), OK);
        assert_eq!(abi::reset::<M>(c), OK);
    }
    assert!(first.is_null());
    assert_eq!(live_states(), before + 6);
    assert_eq!(unsafe { abi::states_held::<M>(c) }, Some(5));
    // Freeing the instance frees the five it still holds, and not the other's.
    unsafe { abi::free_instance::<M>(c) };
    assert_eq!(live_states(), before + 1);
    unsafe { abi::free_instance::<M>(other) };
    assert_eq!(live_states(), before);
}

#[test]
fn the_hot_path_allocates_nothing() {
    let _serial = SERIAL.lock().unwrap();
    let cb = callbacks();
    let c = instantiate(&cb, "hot");
    let inputs = [vr::X_B, vr::V_B];
    let outputs = [vr::A1, vr::A_SE, vr::SSWS];
    let mut y = [0.0; 3];
    // The first step computes its discretisation (allocating is allowed off the hot path).
    unsafe { assert_eq!(abi::do_step::<M>(c, 0.0, 1e-3), OK) };
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    COUNT_HERE.with(|c| c.set(true));
    for k in 1..1000 {
        let t = k as f64 * 1e-3;
        unsafe {
            assert_eq!(
                abi::set_real::<M>(c, inputs.as_ptr(), 2, [0.01 * t, 0.1].as_ptr()),
                OK
            );
            assert_eq!(abi::do_step::<M>(c, t, 1e-3), OK);
            assert_eq!(
                abi::get_real::<M>(c, outputs.as_ptr(), 3, y.as_mut_ptr()),
                OK
            );
        }
    }
    COUNT_HERE.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert_eq!(after - before, 0, "allocations on the hot path");
    assert!(y.iter().all(|v| v.is_finite() && *v != 0.0));
    // The counter does count: an allocation on this thread shows.
    COUNT_HERE.with(|c| c.set(true));
    let b = std::hint::black_box(Box::new(1.0));
    COUNT_HERE.with(|c| c.set(false));
    drop(b);
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst), after + 1);
    unsafe { abi::free_instance::<M>(c) };
}
