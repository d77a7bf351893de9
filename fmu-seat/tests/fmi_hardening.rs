//! Hostile finite values through the C API: each is refused or caught with fmi2Error and a
//! message, never a hang, a panic (fmi2Fatal) or a non-finite value with fmi2OK; after every
//! fmi2Error, fmi2Reset recovers the instance.

mod common;
use common::*;
use fmi::traits::FmiImport;
use std::time::{Duration, Instant};

/// Every output and calculated parameter by name.
fn readable(fmu: &Fmu) -> Vec<String> {
    fmu.import
        .model_description()
        .get_model_variables()
        .filter(|v| {
            let c = format!("{:?}", v.causality);
            c == "Output" || c == "CalculatedParameter"
        })
        .map(|v| v.name.clone())
        .collect()
}

/// Either an error, or finite values: never a non-finite value with fmi2OK.
fn assert_no_nonfinite_ok(inst: &Inst, names: &[String]) {
    for name in names {
        let (s, v) = inst.get(&[name.as_str()]);
        assert!(
            s == ERROR || (s == OK && v[0].is_finite()),
            "{name}: status {s}, value {}",
            v[0]
        );
        if s == ERROR {
            inst.assert_logged(&[name.as_str(), "not finite"]);
        }
    }
}

/// After an error, fmi2Reset brings back an instance that simulates as a fresh one does.
fn assert_reset_recovers(fmu: &Fmu, inst: &Inst) {
    assert_eq!(inst.reset(), OK, "{:?}", inst.logs());
    inst.init();
    let fresh = Inst::new(fmu, &format!("{}-fresh", inst.name));
    fresh.init();
    let names = ["a1", "a_se", "ssws", "F_total"];
    assert_eq!(
        run(inst, 50, 1e-3, sine, &names),
        run(&fresh, 50, 1e-3, sine, &names)
    );
}

#[test]
fn a_huge_seat_stiffness_is_refused_and_the_step_returns_at_once() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "k_se-1e100");
    inst.init();
    assert_eq!(inst.set(&["k_se"], &[1e100]), ERROR);
    inst.assert_logged(&[
        "fmi2SetReal",
        "k_se = 1e100 N/m",
        "valid range [100, 1e6] N/m",
    ]);
    let t0 = Instant::now();
    assert_eq!(inst.step(0.0, 1e-3), OK);
    assert!(t0.elapsed() < Duration::from_secs(5), "the step hung");
    assert_eq!(inst.get1("k_se"), 19600.0);
    assert_reset_recovers(&fmu, &inst);
}

#[test]
fn a_huge_body_stiffness_is_refused_not_a_panic() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "k5-1e73");
    assert_eq!(inst.set(&["k5"], &[1e73]), ERROR);
    inst.assert_logged(&["k5 = 1e73 N/m", "valid range [0, 1e6] N/m"]);
    inst.init();
    assert_eq!(inst.step(0.0, 1e-3), OK);
    assert_reset_recovers(&fmu, &inst);
}

/// Every parameter just outside each end of its declared range is refused, naming the
/// parameter and the range; at each end exactly, accepted.
#[test]
fn every_parameter_is_checked_against_its_declared_range() {
    let fmu = Fmu::load();
    // The ranges as the XML declares them, read by the project's model-description parser.
    let xml = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../modelDescription/modelDescription.xml"),
    )
    .unwrap();
    let md = model_description::ModelDescription::parse(&xml).unwrap();
    let mut checked = 0;
    for sv in &md.variables {
        if sv.causality != model_description::Causality::Parameter {
            continue;
        }
        let name = sv.name.as_str();
        let (lo, hi) = (sv.min.unwrap(), sv.max.unwrap());
        let inst = Inst::new(&fmu, &format!("range-{name}"));
        for bad in [lo - 1e-9 * lo.abs().max(1.0), hi * (1.0 + 1e-9)] {
            assert_eq!(inst.set(&[name], &[bad]), ERROR, "{name} = {bad}");
            inst.assert_logged(&[&format!("{name} = "), "outside its valid range"]);
        }
        for good in [lo, hi] {
            assert_eq!(inst.set(&[name], &[good]), OK, "{name} = {good}");
        }
        checked += 1;
    }
    assert_eq!(checked, 27);
}

/// `input_mode` takes 1 or 2 only: a value between them is refused by the model, one outside
/// by its declared range, each with fmi2Error and a message; fmi2Reset recovers the instance,
/// and a good value is taken, before initialisation only (a fixed parameter).
#[test]
fn a_bad_input_mode_is_refused_naming_the_modes() {
    let fmu = Fmu::load();
    for (k, (bad, words)) in [
        (
            1.5,
            ["input_mode = 1.5", "expected 1 (the floor's displacement"],
        ),
        (
            1.0 + f64::EPSILON,
            [
                "input_mode = 1.0000000000000002",
                "or 2 (the floor's acceleration",
            ],
        ),
        (3.0, ["input_mode = 3", "outside its valid range [1, 2]"]),
        (0.0, ["input_mode = 0", "outside its valid range [1, 2]"]),
        (f64::NAN, ["input_mode = NaN", "expected a finite value"]),
    ]
    .into_iter()
    .enumerate()
    {
        let inst = Inst::new(&fmu, &format!("input-mode-{k}"));
        assert_eq!(
            inst.set(&["input_mode"], &[bad]),
            ERROR,
            "input_mode = {bad}"
        );
        inst.assert_logged(&["fmi2SetReal", words[0], words[1]]);
        assert_reset_recovers(&fmu, &inst);
    }
    let inst = Inst::new(&fmu, "input-mode-good");
    assert_eq!(inst.set(&["input_mode"], &[2.0]), OK);
    inst.init();
    assert_eq!(inst.get1("input_mode"), 2.0);
    assert_eq!(inst.set(&["input_mode"], &[1.0]), ERROR);
    inst.assert_logged(&["input_mode is a fixed parameter"]);
}

#[test]
fn a_huge_floor_acceleration_never_gives_non_finite_outputs_with_ok() {
    let fmu = Fmu::load();
    let names = readable(&fmu);
    for a in [-1e308, 1e308, 1e300, f64::MAX] {
        let inst = Inst::new(&fmu, &format!("floor-acceleration-{a}"));
        assert_eq!(inst.set(&["input_mode"], &[2.0]), OK);
        inst.init();
        assert_eq!(inst.set(&["a_b"], &[a]), OK);
        for k in 0..100 {
            let s = inst.step(k as f64 * 1e-3, 1e-3);
            if s != OK {
                assert_eq!(s, ERROR);
                inst.assert_logged(&["fmi2DoStep", "non-finite", "a_b = "]);
            }
            assert_no_nonfinite_ok(&inst, &names);
            if s != OK {
                break;
            }
        }
        assert_reset_recovers(&fmu, &inst);
    }
}

#[test]
fn a_huge_floor_displacement_never_gives_non_finite_outputs_with_ok() {
    let fmu = Fmu::load();
    let names = readable(&fmu);
    for (x, v) in [
        (-1e308, 0.0),
        (1e308, -1e308),
        (-1e300, 1e300),
        (1e200, 0.0),
    ] {
        let inst = Inst::new(&fmu, &format!("floor-{x}-{v}"));
        inst.init();
        assert_eq!(inst.set(&["x_b", "v_b"], &[x, v]), OK);
        // Up to 100 steps or the first refusal.
        for k in 0..100 {
            let s = inst.step(k as f64 * 1e-3, 1e-3);
            if s != OK {
                assert_eq!(s, ERROR);
                inst.assert_logged(&["fmi2DoStep", "non-finite"]);
            }
            assert_no_nonfinite_ok(&inst, &names);
            if s != OK {
                break;
            }
        }
        assert_reset_recovers(&fmu, &inst);
    }
}

#[test]
fn steps_beyond_the_largest_are_refused_naming_it() {
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "big-step");
    inst.init();
    for h in [0.2, 1e10, f64::INFINITY, f64::MAX] {
        assert_eq!(inst.step(0.0, h), ERROR, "h = {h}");
        inst.assert_logged(&["communicationStepSize", "<= 0.1 s"]);
    }
    // Still at t = 0 and usable; the largest step itself is taken.
    assert_eq!(inst.step(0.0, 0.1), OK);
    assert!(inst.get1("a1").is_finite());
}

/// Each kind of fmi2Error the FMU can return, then fmi2Reset: the instance recovers.
#[test]
fn reset_recovers_after_every_error() {
    let fmu = Fmu::load();
    type Provoke = fn(&Inst) -> Status;
    let cases: Vec<(&str, Provoke)> = vec![
        ("unknown vr", |i| i.set_vr(&[9999], &[1.0])),
        ("range", |i| i.set(&["m1"], &[0.0])),
        ("NaN", |i| i.set(&["x_b"], &[f64::NAN])),
        ("fixed after init", |i| i.set(&["k1"], &[1.0])),
        ("set an output", |i| i.set(&["F_total"], &[1.0])),
        ("set a calculated parameter", |i| i.set(&["sag"], &[1.0])),
        ("bad step", |i| i.step(0.0, -1.0)),
        ("wrong time", |i| i.step(3.0, 1e-3)),
        ("illegal sequence", |i| i.enter_init()),
        ("overflow", |i| {
            assert_eq!(i.set(&["x_b", "v_b"], &[1e308, -1e308]), OK);
            (0..10)
                .map(|k| i.step(k as f64 * 1e-3, 1e-3))
                .find(|s| *s != OK)
                .unwrap_or(OK)
        }),
        ("non-finite output", |i| {
            assert_eq!(i.set(&["x_b"], &[-1e308]), OK);
            let s = i.step(0.0, 1e-3);
            if s == OK {
                i.get(&["a_se"]).0
            } else {
                s
            }
        }),
        ("bad input derivative", |i| {
            i.set_input_derivatives(&["x_b"], &[3], &[1.0])
        }),
        ("foreign FMU state", |i| {
            i.set_state(std::ptr::without_provenance_mut(0xdead_beef))
        }),
        ("corrupt serialized state", |i| i.deserialize(&[0u8; 40]).0),
        ("unknown log category", |i| {
            i.set_debug_logging(true, &["nope"])
        }),
    ];
    for (what, provoke) in cases {
        let inst = Inst::new(&fmu, &format!("recover-{what}"));
        inst.init();
        run(&inst, 5, 1e-3, sine, &["a1"]);
        assert_eq!(provoke(&inst), ERROR, "{what}");
        assert!(!inst.logs().is_empty(), "{what}: nothing logged");
        assert_reset_recovers(&fmu, &inst);
    }
}
