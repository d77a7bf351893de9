//! The layer on a model of its own: a first-order lag `τ ẏ = u - y` (exact step
//! `y(t+h) = u + (y - u) e^{-h/τ}`), described by XML that the build-time generator reads.
//! Through the generic C functions: the calling sequence against the FMI 2.0 table written
//! out here, range checks from the XML, capabilities the XML does not declare, the state
//! registry, serialisation corruption, a panicking model (fmi2Fatal), and the generator's
//! refusals.

use fmi_export::build;
use fmi_export::fmi_sys::fmi2 as sys;
use fmi_export::lifecycle::{self as allowed, Phase};
use fmi_export::{abi, live_states, Capabilities, Causality, Description, Model, Outcome};
use fmi_export::{SetRule, Stage, Variability, Variable};
use std::ffi::CString;
use std::sync::{Mutex, OnceLock};

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="lag" guid="{lag-0001}">
  <CoSimulation modelIdentifier="lag" canGetAndSetFMUstate="true" canSerializeFMUstate="true"
    maxOutputDerivativeOrder="1"/>
  <LogCategories>
    <Category name="logStatusError"/><Category name="logStatusWarning"/>
    <Category name="logStatusDiscard"/><Category name="logCalls"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="tau" valueReference="0" causality="parameter" variability="fixed">
      <Real unit="s" start="0.5" min="0.001" max="100"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous">
      <Real/></ScalarVariable>
    <ScalarVariable name="rate" valueReference="3" causality="calculatedParameter" variability="fixed">
      <Real unit="1/s"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

/// What the generator makes of [`XML`], written by hand: the test below checks they agree.
const VARIABLES: [Variable; 4] = [
    Variable {
        name: "tau",
        vr: 0,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        unit: "s",
        start: Some(0.5),
        min: Some(0.001),
        max: Some(100.0),
        nominal: None,
    },
    Variable {
        name: "u",
        vr: 1,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "",
        start: Some(0.0),
        min: None,
        max: None,
        nominal: None,
    },
    Variable {
        name: "y",
        vr: 2,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "",
        start: None,
        min: None,
        max: None,
        nominal: None,
    },
    Variable {
        name: "rate",
        vr: 3,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        unit: "1/s",
        start: None,
        min: None,
        max: None,
        nominal: None,
    },
];
const CATEGORIES: [&str; 4] = [
    "logStatusError",
    "logStatusWarning",
    "logStatusDiscard",
    "logCalls",
];
const DESCRIPTION: &Description = &Description {
    guid: "{lag-0001}",
    model_identifier: "lag",
    log_categories: &CATEGORIES,
    variables: &VARIABLES,
    set_rules: &SetRule::table(&VARIABLES),
    states: &[],
    derivatives: &[],
    capabilities: Capabilities {
        can_interpolate_inputs: false,
        max_output_derivative_order: 1,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
        can_handle_variable_communication_step_size: false,
        model_exchange: false,
    },
};

#[derive(Clone)]
struct Lag {
    tau: f64,
    u: f64,
    y: f64,
}

impl Model for Lag {
    const DESCRIPTION: &'static Description = DESCRIPTION;
    const STATE_LEN: usize = 2;
    const MAX_STEP: f64 = 10.0;

    fn new() -> Outcome<Self> {
        Ok(Lag {
            tau: 0.5,
            u: 0.0,
            y: 0.0,
        })
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome {
        for (&vr, &v) in vrs.iter().zip(values) {
            match vr {
                0 => self.tau = v,
                1 if v == 666.0 => panic!("the number of the beast"),
                1 => self.u = v,
                _ => return Err(format!("vr {vr} cannot be set")),
            }
        }
        if stage == Stage::Initialization {
            self.y = self.u;
        }
        Ok(())
    }
    fn get_real(&self, vr: u32, _: Stage) -> Outcome<f64> {
        Ok([self.tau, self.u, self.y, 1.0 / self.tau][vr as usize])
    }
    fn do_step(&mut self, h: f64) -> Outcome {
        self.y = self.u + (self.y - self.u) * (-h / self.tau).exp();
        Ok(())
    }
    fn get_output_derivatives(&self, _: &[u32], _: &[i32], values: &mut [f64]) -> Outcome {
        values[0] = (self.u - self.y) / self.tau;
        Ok(())
    }
    fn save_state(&self, out: &mut [f64]) {
        out.copy_from_slice(&[self.u, self.y]);
    }
    fn load_state(&mut self, s: &[f64]) -> Outcome {
        (self.u, self.y) = (s[0], s[1]);
        Ok(())
    }
}

fmi_export::export_fmu!(Lag);

// ---- a small master ----------------------------------------------------------------------

const OK: sys::fmi2Status = sys::fmi2Status_fmi2OK;
const ERROR: sys::fmi2Status = sys::fmi2Status_fmi2Error;
const FATAL: sys::fmi2Status = sys::fmi2Status_fmi2Fatal;

struct Capture;
static LOGS: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        let mut logs = LOGS.lock().unwrap();
        logs.push((r.target().to_string(), r.args().to_string()));
    }
    fn flush(&self) {}
}

struct Inst {
    c: sys::fmi2Component,
    name: String,
    _cb: Box<sys::fmi2CallbackFunctions>,
}

impl Inst {
    fn new(name: &str) -> Inst {
        static ONCE: OnceLock<()> = OnceLock::new();
        ONCE.get_or_init(|| {
            log::set_logger(&Capture).unwrap();
            log::set_max_level(log::LevelFilter::Trace);
        });
        let cb = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let (n, g) = (
            CString::new(name).unwrap(),
            CString::new("{lag-0001}").unwrap(),
        );
        let c = unsafe {
            abi::instantiate::<Lag>(
                n.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                g.as_ptr(),
                &*cb,
                0,
            )
        };
        assert!(!c.is_null());
        Inst {
            c,
            name: name.into(),
            _cb: cb,
        }
    }
    fn last_log(&self) -> String {
        let logs = LOGS.lock().unwrap();
        logs.iter()
            .rev()
            .find(|(n, _)| *n == self.name)
            .map(|(_, m)| m.clone())
            .unwrap_or_default()
    }
    fn set(&self, vr: u32, v: f64) -> sys::fmi2Status {
        unsafe { abi::set_real::<Lag>(self.c, &vr, 1, &v) }
    }
    fn get(&self, vr: u32) -> (sys::fmi2Status, f64) {
        let mut v = f64::NAN;
        (unsafe { abi::get_real::<Lag>(self.c, &vr, 1, &mut v) }, v)
    }
    fn step(&self, t: f64, h: f64) -> sys::fmi2Status {
        unsafe { abi::do_step::<Lag>(self.c, t, h) }
    }
    fn init(&self) {
        unsafe {
            assert_eq!(abi::setup_experiment::<Lag>(self.c, 0.0, 0, 0.0), OK);
            assert_eq!(abi::enter_initialization_mode::<Lag>(self.c), OK);
            assert_eq!(abi::exit_initialization_mode::<Lag>(self.c), OK);
        }
    }
    fn get_state(&self) -> sys::fmi2FMUstate {
        let mut s = std::ptr::null_mut();
        assert_eq!(unsafe { abi::get_fmu_state::<Lag>(self.c, &mut s) }, OK);
        s
    }
    fn serialize(&self, s: sys::fmi2FMUstate) -> Vec<u8> {
        let mut n = 0;
        assert_eq!(
            unsafe { abi::serialized_fmu_state_size::<Lag>(self.c, s, &mut n) },
            OK
        );
        let mut b = vec![0u8; n];
        assert_eq!(
            unsafe { abi::serialize_fmu_state::<Lag>(self.c, s, b.as_mut_ptr() as _, n) },
            OK
        );
        b
    }
    fn deserialize(&self, b: &[u8]) -> (sys::fmi2Status, sys::fmi2FMUstate) {
        let mut s = std::ptr::null_mut();
        let st =
            unsafe { abi::deserialize_fmu_state::<Lag>(self.c, b.as_ptr() as _, b.len(), &mut s) };
        (st, s)
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { abi::free_instance::<Lag>(self.c) }
    }
}

// ---- tests -------------------------------------------------------------------------------

#[test]
fn the_generator_reads_the_xml_as_written_by_hand() {
    let md = build::parse(XML).unwrap();
    assert_eq!(md.guid, DESCRIPTION.guid);
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.model_identifier, "lag");
    let categories: Vec<&str> = md.log_categories.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(categories, CATEGORIES);
    assert!(cs.can_get_and_set_fmu_state && !cs.can_interpolate_inputs);
    assert_eq!(cs.max_output_derivative_order, 1);
    for (spec, v) in md.variables.iter().zip(&VARIABLES) {
        assert_eq!(spec.name, v.name);
        assert_eq!(spec.value_reference, v.vr);
        assert_eq!((spec.start, spec.min, spec.max), (v.start, v.min, v.max));
        assert_eq!(spec.unit.as_deref().unwrap_or(""), v.unit);
    }
    let rust = build::rust(&md);
    for line in [
        "pub const GUID: &str = \"{lag-0001}\";",
        "pub const TAU: u32 = 0;",
        "pub const RATE: u32 = 3;",
        "causality: ::fmi_export::Causality::CalculatedParameter",
        "min: Some(0.001), max: Some(100.0)",
        "max_output_derivative_order: 1,",
    ] {
        assert!(rust.contains(line), "{line} not in\n{rust}");
    }
}

#[test]
fn the_generator_refuses_what_the_layer_cannot_serve() {
    let cases = [
        (
            XML.replace("valueReference=\"2\"", "valueReference=\"7\""),
            "must be 0, 1, 2",
        ),
        (
            XML.replace("<Category name=\"logCalls\"/>", ""),
            "\"logCalls\"",
        ),
        (XML.replace("<Real/>", "<Integer/>"), "y: only Real"),
        (
            XML.replace("start=\"0.5\"", "start=\"500\""),
            "tau: start = 500 is outside",
        ),
        (
            XML.replace("min=\"0.001\"", "min=\"1000\""),
            "tau: min = 1000 > max = 100",
        ),
        (
            XML.replace("name=\"rate\"", "name=\"TAU\""),
            "constant name TAU",
        ),
        (
            XML.replace("<Real start=\"0\"/>", "<Real/>"),
            "input u: a parameter or input needs a start",
        ),
        (
            XML.replace("causality=\"output\"", "causality=\"outlet\""),
            "causality=\"outlet\"",
        ),
        (
            XML.replace("<CoSimulation", "<ModelExchange"),
            "no <CoSimulation>",
        ),
        (
            XML.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\""),
            "fmiVersion \"1.0\" is not supported",
        ),
    ];
    for (xml, words) in cases {
        let e = build::parse(&xml).unwrap_err();
        assert!(e.contains(words), "{e:?} does not mention {words:?}");
    }
}

/// The FMI 2.0 Co-Simulation calling-sequence table (FMI 2.0.4 §4.2.4), typed in from the
/// standard function by function: the states in which each is allowed.
#[test]
fn the_masks_are_the_standards_table() {
    use Phase::*;
    let every = [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
        Fatal,
    ];
    let table: [(&str, allowed::Mask, &[Phase]); 10] = [
        (
            "fmi2SetupExperiment",
            allowed::SETUP_EXPERIMENT,
            &[Instantiated],
        ),
        (
            "fmi2EnterInitializationMode",
            allowed::ENTER_INITIALIZATION_MODE,
            &[Instantiated],
        ),
        (
            "fmi2ExitInitializationMode",
            allowed::EXIT_INITIALIZATION_MODE,
            &[InitializationMode],
        ),
        (
            "fmi2Terminate",
            allowed::TERMINATE,
            &[StepComplete, StepFailed],
        ),
        (
            "fmi2Reset",
            allowed::RESET,
            &[
                Instantiated,
                InitializationMode,
                StepComplete,
                StepFailed,
                StepCanceled,
                Terminated,
                Error,
            ],
        ),
        (
            "fmi2GetReal",
            allowed::GET,
            &[
                InitializationMode,
                StepComplete,
                StepFailed,
                StepCanceled,
                Terminated,
                Error,
            ],
        ),
        (
            "fmi2SetReal",
            allowed::SET,
            &[Instantiated, InitializationMode, StepComplete],
        ),
        ("fmi2DoStep", allowed::DO_STEP, &[StepComplete]),
        (
            "fmi2GetRealOutputDerivatives",
            allowed::GET_REAL_OUTPUT_DERIVATIVES,
            &[StepComplete, StepFailed, StepCanceled, Terminated, Error],
        ),
        (
            "fmi2GetFMUstate",
            allowed::FMU_STATE,
            &[
                Instantiated,
                InitializationMode,
                StepComplete,
                StepFailed,
                StepCanceled,
                Terminated,
                Error,
            ],
        ),
    ];
    for (func, mask, phases) in table {
        for p in every {
            assert_eq!(
                mask.allows(p),
                phases.contains(&p),
                "{func} in {}",
                p.name()
            );
        }
    }
    // A state can hold only the phases this layer can be in when one is taken.
    for p in every {
        let expected = matches!(
            p,
            Instantiated | InitializationMode | StepComplete | Terminated | Error
        );
        assert_eq!(allowed::STATE_PHASES.allows(p), expected, "{}", p.name());
    }
}

#[test]
fn the_lag_steps_exactly_and_values_are_checked_against_the_description() {
    let i = Inst::new("lag-values");
    assert_eq!(i.set(0, 2.0), OK);
    assert_eq!(i.set(0, 1e-4), ERROR);
    assert!(
        i.last_log()
            .contains("tau = 0.0001 s is outside its valid range [0.001, 100] s"),
        "{}",
        i.last_log()
    );
    assert_eq!(i.set(1, 1.0), OK);
    assert_eq!(i.set(3, 1.0), ERROR);
    assert!(
        i.last_log()
            .contains("rate is a calculated parameter: it cannot be set"),
        "{}",
        i.last_log()
    );
    assert_eq!(i.set(2, 1.0), ERROR);
    assert!(i.last_log().contains("y is an output"));
    assert_eq!(i.set(9, 1.0), ERROR);
    assert!(i
        .last_log()
        .contains("unknown value reference 9: this FMU's Real variables are 0..=3"));
    i.init();
    assert_eq!(i.get(3), (OK, 0.5));
    assert_eq!(i.set(0, 3.0), ERROR);
    assert!(i.last_log().contains("tau is a fixed parameter"));
    // From y = 1 (settled on u), u = 0: y = e^{-t/τ}, steps of varying size.
    assert_eq!(i.set(1, 0.0), OK);
    let mut t = 0.0;
    for h in [0.1, 0.25, 0.05, 1.0] {
        assert_eq!(i.step(t, h), OK);
        t += h;
        let (s, y) = i.get(2);
        assert_eq!(s, OK);
        assert!((y - (-t / 2.0f64).exp()).abs() < 1e-15, "{y} at {t}");
    }
    assert_eq!(i.step(t, 11.0), ERROR);
    assert!(i.last_log().contains("<= 10 s"), "{}", i.last_log());
    // Capabilities the description does not declare are refused.
    let (vr, order, v) = (1u32, 1i32, 1.0f64);
    assert_eq!(
        unsafe { abi::set_real_input_derivatives::<Lag>(i.c, &vr, 1, &order, &v) },
        ERROR
    );
    assert!(i.last_log().contains("canInterpolateInputs"));
    let mut d = 0.0;
    assert_eq!(
        unsafe { abi::get_directional_derivative::<Lag>(i.c, &2, 1, &1, 1, &1.0, &mut d) },
        ERROR
    );
    assert!(i.last_log().contains("providesDirectionalDerivative"));
    let (order2, mut dv) = (2i32, 0.0);
    assert_eq!(
        unsafe { abi::get_real_output_derivatives::<Lag>(i.c, &2, 1, &order2, &mut dv) },
        ERROR
    );
    assert!(
        i.last_log().contains("order 2 for y: expected 1"),
        "{}",
        i.last_log()
    );
}

#[test]
fn a_panicking_model_is_fatal_not_an_unwind() {
    let i = Inst::new("lag-panic");
    i.init();
    assert_eq!(i.set(1, 666.0), FATAL);
    assert!(i
        .last_log()
        .contains("internal error: the number of the beast"));
    // Fatal: nothing but fmi2FreeInstance (in Drop) is allowed.
    assert_eq!(unsafe { abi::reset::<Lag>(i.c) }, ERROR);
    assert_eq!(i.get(2).0, ERROR);
}

#[test]
fn states_registry_and_serialisation_of_the_lag() {
    let live = live_states();
    {
        let a = Inst::new("lag-a");
        let b = Inst::new("lag-b");
        a.init();
        b.init();
        assert_eq!(a.set(1, 1.0), OK);
        assert_eq!(a.step(0.0, 0.3), OK);
        let s = a.get_state();
        assert_eq!(a.step(0.3, 0.3), OK);
        let y_then = a.get(2).1;
        // b does not know a's state; a does.
        assert_eq!(unsafe { abi::set_fmu_state::<Lag>(b.c, s) }, ERROR);
        assert!(b.last_log().contains("is not one this instance holds"));
        assert_eq!(unsafe { abi::set_fmu_state::<Lag>(a.c, s) }, OK);
        assert_eq!(a.step(0.3, 0.3), OK);
        assert_eq!(a.get(2).1, y_then);
        // Serialised, into b: the same continuation.
        let bytes = a.serialize(s);
        let (st, sb) = b.deserialize(&bytes);
        assert_eq!(st, OK);
        assert_eq!(unsafe { abi::set_fmu_state::<Lag>(b.c, sb) }, OK);
        assert_eq!(b.step(0.3, 0.3), OK);
        assert_eq!(b.get(2).1, y_then);
        // A flipped byte, and a tau out of range under a valid checksum.
        let mut bad = bytes.clone();
        bad[30] ^= 4;
        assert_eq!(b.deserialize(&bad).0, ERROR);
        assert!(b.last_log().contains("checksum"));
        let n = bytes.len();
        let tau_at = n - 4 - 2 * 8 - 4 - 8;
        let mut bad = bytes.clone();
        bad[tau_at..tau_at + 8].copy_from_slice(&1e6f64.to_le_bytes());
        let crc = crc32fast::hash(&bad[..n - 4]);
        bad[n - 4..].copy_from_slice(&crc.to_le_bytes());
        assert_eq!(b.deserialize(&bad).0, ERROR);
        assert!(
            b.last_log().contains("tau = 1e6 s is outside"),
            "{}",
            b.last_log()
        );
        assert!(live_states() >= live + 2);
        // Both instances dropped here, holding their states.
    }
    // No other test here takes states: every one is gone with its instance.
    assert_eq!(live_states(), live);
}

#[test]
fn the_experiments_start_and_stop_times_bound_the_steps() {
    let i = Inst::new("lag-times");
    let setup = |start: f64, defined: i32, stop: f64| unsafe {
        abi::setup_experiment::<Lag>(i.c, start, defined, stop)
    };
    // A stop before the start, or not finite, is refused; the instance keeps its clock.
    assert_eq!(setup(1.0, 1, 0.5), ERROR);
    assert!(
        i.last_log()
            .contains("stopTime = 0.5 s: expected a finite time >= startTime = 1 s"),
        "{}",
        i.last_log()
    );
    assert_eq!(setup(1.0, 1, f64::INFINITY), ERROR);
    // Undefined, the stop time is not read at all.
    assert_eq!(setup(1.0, 0, 0.5), OK);
    // A stop equal to the start is an empty experiment, and legal.
    assert_eq!(setup(1.0, 1, 1.0), OK);
    assert_eq!(setup(1.0, 1, 1.25), OK);
    unsafe {
        assert_eq!(abi::enter_initialization_mode::<Lag>(i.c), OK);
        assert_eq!(abi::exit_initialization_mode::<Lag>(i.c), OK);
    }
    // The clock starts at startTime: a step from 0 is refused, from 1 taken.
    assert_eq!(i.step(0.0, 0.125), ERROR);
    assert!(
        i.last_log()
            .contains("currentCommunicationPoint = 0 s, but the FMU is at t = 1 s"),
        "{}",
        i.last_log()
    );
    // From y = 0, u = 1 after initialisation.
    assert_eq!(i.set(1, 1.0), OK);
    assert_eq!(i.step(1.0, 0.125), OK);
    // Up to the stop time exactly, and not past it.
    assert_eq!(i.step(1.125, 0.125), OK);
    assert_eq!(i.step(1.25, 0.125), ERROR);
    assert!(
        i.last_log()
            .contains("step from t = 1.25 s by 0.125 s would pass stopTime = 1.25 s"),
        "{}",
        i.last_log()
    );
    // Two exact steps of the lag (τ = 0.5 s), and none for the refused ones.
    let (status, y) = i.get(2);
    assert_eq!(status, OK);
    let want = 1.0 - (-0.25f64 / 0.5).exp();
    assert!((y - want).abs() < 1e-15, "{y} against {want}");
}

#[test]
fn a_non_finite_value_is_named_among_several_read_at_once() {
    let i = Inst::new("lag-overflow");
    unsafe {
        assert_eq!(abi::setup_experiment::<Lag>(i.c, 0.0, 0, 0.0), OK);
        assert_eq!(abi::enter_initialization_mode::<Lag>(i.c), OK);
    }
    // y starts at u = -1e308; then u = +1e308, and one step overflows y − u to −inf.
    assert_eq!(i.set(1, -1e308), OK);
    unsafe { assert_eq!(abi::exit_initialization_mode::<Lag>(i.c), OK) };
    assert_eq!(i.set(1, 1e308), OK);
    assert_eq!(i.step(0.0, 0.125), OK);
    let vrs = [0, 1, 2];
    let mut v = [0.0; 3];
    let status = unsafe { abi::get_real::<Lag>(i.c, vrs.as_ptr(), 3, v.as_mut_ptr()) };
    assert_eq!(status, ERROR);
    let log = i.last_log();
    assert!(
        log.contains("y = -inf at t = 0.125 s: the value is not finite"),
        "{log}"
    );
}

#[test]
fn a_discard_is_logged_only_when_its_category_is_on() {
    let i = Inst::new("lag-discard");
    i.init();
    let discard = |what: &str| {
        let s = unsafe {
            abi::get_integer_status::<Lag>(i.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime)
        };
        assert_eq!(s, sys::fmi2Status_fmi2Discard, "{what}");
    };
    let logging = |on: i32, categories: &[&str]| {
        let names: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<sys::fmi2String> = names.iter().map(|c| c.as_ptr()).collect();
        let s = unsafe { abi::set_debug_logging::<Lag>(i.c, on, ptrs.len(), ptrs.as_ptr()) };
        assert_eq!(s, OK);
    };
    let said = || i.last_log().contains("FMI 2.0 defines no Integer status");
    // Logging off (as instantiated): a discard, unlike an error, is not logged.
    discard("logging off");
    assert!(!said(), "{}", i.last_log());
    // Another category on: still not.
    logging(1, &["logStatusWarning"]);
    discard("warnings on");
    assert!(!said(), "{}", i.last_log());
    // Its own category on: logged.
    logging(1, &["logStatusDiscard"]);
    discard("discards on");
    assert!(said(), "{}", i.last_log());
}

#[test]
fn a_serialized_state_carries_the_stop_time() {
    let i = Inst::new("lag-stop-state");
    unsafe {
        assert_eq!(abi::setup_experiment::<Lag>(i.c, 0.0, 1, 0.5), OK);
        assert_eq!(abi::enter_initialization_mode::<Lag>(i.c), OK);
        assert_eq!(abi::exit_initialization_mode::<Lag>(i.c), OK);
    }
    assert_eq!(i.set(1, 1.0), OK);
    assert_eq!(i.step(0.0, 0.25), OK);
    let bytes = i.serialize(i.get_state());
    // Into a second instance with no stop time, one step short of its stop.
    let j = Inst::new("lag-stop-state-2");
    j.init();
    let (status, mut s) = j.deserialize(&bytes);
    assert_eq!(status, OK, "{}", j.last_log());
    assert_eq!(unsafe { abi::set_fmu_state::<Lag>(j.c, s) }, OK);
    assert_eq!(unsafe { abi::free_fmu_state::<Lag>(j.c, &mut s) }, OK);
    let (status, y) = j.get(2);
    assert_eq!(status, OK);
    assert!((y - (1.0 - (-0.5f64).exp())).abs() < 1e-15, "{y}");
    // The stop time came with it: up to 0.5 s, not past.
    assert_eq!(j.step(0.25, 0.25), OK);
    assert_eq!(j.step(0.5, 0.25), ERROR);
    assert!(
        j.last_log().contains("would pass stopTime = 0.5 s"),
        "{}",
        j.last_log()
    );
}

/// A state serialized at the stop time itself (the end of a simulation, the usual moment to
/// save one) deserializes, also when the steps reached the stop time only to rounding
/// (`0.1 + 0.1 + 0.1 > 0.3`); restored, it continues as the original: no step past the stop.
#[test]
fn a_state_serialized_at_the_stop_time_deserializes() {
    for (stop, h, steps) in [(0.5, 0.25, 2), (0.3, 0.1, 3)] {
        let i = Inst::new("lag-at-stop");
        unsafe {
            assert_eq!(abi::setup_experiment::<Lag>(i.c, 0.0, 1, stop), OK);
            assert_eq!(abi::enter_initialization_mode::<Lag>(i.c), OK);
            assert_eq!(abi::exit_initialization_mode::<Lag>(i.c), OK);
        }
        assert_eq!(i.set(1, 1.0), OK);
        let mut t = 0.0;
        for _ in 0..steps {
            assert_eq!(i.step(t, h), OK, "{}", i.last_log());
            t += h;
        }
        let (_, y_end) = i.get(2);
        let bytes = i.serialize(i.get_state());
        let j = Inst::new("lag-at-stop-2");
        j.init();
        let (status, mut s) = j.deserialize(&bytes);
        assert_eq!(status, OK, "stop {stop}: {}", j.last_log());
        assert_eq!(unsafe { abi::set_fmu_state::<Lag>(j.c, s) }, OK);
        assert_eq!(unsafe { abi::free_fmu_state::<Lag>(j.c, &mut s) }, OK);
        assert_eq!(j.get(2), (OK, y_end));
        assert_eq!(
            j.step(t, h),
            ERROR,
            "stop {stop}: a step past the stop time"
        );
    }
}

/// A master's communication point may be off by the rounding of its own sums: `fmi2DoStep`
/// takes one within 1e-9 s × (1 + |t|) of the FMU's time (at t = 0 too, where the scale is
/// 1 s) and refuses one further off, naming both times.
#[test]
fn a_communication_point_off_by_rounding_is_taken_and_one_further_off_refused() {
    let i = Inst::new("lag-tolerance");
    i.init();
    // At t = 0 the tolerance is 1e-9 s.
    assert_eq!(i.step(4e-10, 0.125), OK, "{}", i.last_log());
    // The FMU's time is the master's point plus the step: 4e-10 s ahead of 0.125 here.
    assert_eq!(i.step(0.125, 0.125), OK, "{}", i.last_log());
    // Past 1 s it grows with |t|: 1.5e-9 s off at t = 1.25 is inside 2.25e-9 s.
    for k in 2..10 {
        assert_eq!(i.step(0.125 * k as f64, 0.125), OK, "{}", i.last_log());
    }
    assert_eq!(i.step(1.25 + 1.5e-9, 0.125), OK, "{}", i.last_log());
    let now = 1.25 + 1.5e-9 + 0.125;
    assert_eq!(i.step(now + 3e-9, 0.125), ERROR);
    assert!(
        i.last_log().contains(&format!(
            "currentCommunicationPoint = {} s, but the FMU is at t = {now} s",
            now + 3e-9
        )),
        "{}",
        i.last_log()
    );
    let fresh = Inst::new("lag-tolerance-0");
    fresh.init();
    assert_eq!(fresh.step(2e-9, 0.125), ERROR, "2e-9 s off at t = 0");
}
