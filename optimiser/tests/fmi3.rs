//! FMI 3.0 Co-Simulation FMUs in the optimiser: a first-order lag built here from C
//! (`tests/fmus/decay3.c`) optimised against its closed form and, bit for bit, as its FMI 2.0
//! twin (`decay.c`, the same equation without input); its held input against the exact
//! recursion computed here; a system of an FMI 2.0 and an FMI 3.0 component against the
//! coupled recursion; and what the importer refuses (Model Exchange only, a missing binary, a
//! step that asks to terminate, a failing step with its logged message); and the project's
//! FMI 3.0 seat, whose paper study gives the FMI 2.0 seat's optimum bit for bit when both
//! hold the floor over a step (FMI 3.0 Co-Simulation has no input derivatives).

// `j` is the step number of the closed forms as well as an index.
#![allow(clippy::needless_range_loop)]

mod common;
use common::{decay_objective, ok, optimiser};
use optimiser::cli::{Args, Config};
use optimiser::fmu::{Fmu, Instance, Version};
use optimiser::study::Study;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn study(fmu: &Path, f: impl FnOnce(&mut Args)) -> Study {
    let mut args = Args {
        fmu: Some(fmu.to_path_buf()),
        ..Default::default()
    };
    f(&mut args);
    Config::from_args(args).unwrap().studies.remove(0)
}

fn json(dir: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap())
        .unwrap()
}

fn decay3(dir: &Path, file: &str, xml: impl Fn(String) -> String) -> PathBuf {
    common::c_fmu(dir, "decay3", file, xml)
}

#[test]
fn an_fmi3_fmu_is_optimised_to_its_closed_form_and_as_its_fmi2_twin_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fmu3 = decay3(d, "decay3", |x| x);
    let fmu2 = common::c_fmu(d, "decay", "decay", |x| x);
    assert!(Fmu::open(&fmu3).unwrap().system().is_none());
    let (w, h, n) = (0.1, 0.01, 500);
    let mut results = vec![];
    for (fmu, out) in [(&fmu3, d.join("r3")), (&fmu2, d.join("r2"))] {
        ok(&optimiser(&[
            "--fmu",
            fmu.to_str().unwrap(),
            "--excitation",
            "none",
            "--param",
            "k=0.1..10",
            "--objective",
            "0.1*peak(der_x) + 1*rms(x)",
            "--stop-time",
            "5",
            "--step",
            "0.01",
            "--threads",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]));
        results.push(json(&out, "none"));
    }
    let (r3, r2) = (&results[0], &results[1]);
    let k = r3["optimum"]["params"][0]["value"].as_f64().unwrap();
    let got = r3["optimum"]["objective"].as_f64().unwrap();
    let at_k = decay_objective(k, 1.0, w, h, n);
    assert!((got - at_k).abs() < 1e-12 * at_k, "{got} {at_k}");
    let passive = r3["passive"]["objective"].as_f64().unwrap();
    assert!((passive - decay_objective(1.0, 1.0, w, h, n)).abs() < 1e-12);
    // The same equation through FMI 2.0: the same GA, the same bits.
    for key in ["optimum", "passive"] {
        assert_eq!(
            r3[key]["objective"].as_f64().unwrap().to_bits(),
            r2[key]["objective"].as_f64().unwrap().to_bits(),
            "{key}"
        );
    }
    assert_eq!(
        k.to_bits(),
        r2["optimum"]["params"][0]["value"]
            .as_f64()
            .unwrap()
            .to_bits()
    );
}

#[test]
fn an_fmi3_input_is_held_over_each_step() {
    let dir = tempfile::tempdir().unwrap();
    let path = decay3(dir.path(), "decay3", |x| x);
    let fmu = Arc::new(Fmu::open(&path).unwrap());
    assert!(!fmu.description.can_interpolate_inputs);
    let (h, n, k, a, w) = (0.004, 250, 3.7, 0.03, std::f64::consts::PI * 7.1 / 0.9);
    let s = study(&path, |s| {
        s.excitation = strings(&["sine:a=0.03,d=0.9,v=7.1"]);
        s.inputs = strings(&["u=x"]);
        s.params = strings(&["k=0.5..20"]);
        s.objective = vec!["peak(x)".into()];
        s.stop_time = Some(n as f64 * h);
        s.step = Some(h);
    });
    let problem = optimiser::run::problem(&fmu, &s, false).unwrap();
    let mut inst = Instance::new(&fmu, "t", false).unwrap();
    let y = problem
        .trace(&mut inst, &[k], &strings(&["x", "der_x"]))
        .unwrap();
    // The exact step for an input held at its value at the start of the step.
    let (e, mut x) = ((-k * h).exp(), 1.0f64);
    for j in 0..=n {
        let u = a * (w * j as f64 * h).sin();
        assert!(
            (y[0][j] - x).abs() <= 1e-13,
            "x at step {j}: {} {x}",
            y[0][j]
        );
        let dx = -k * x + u;
        assert!(
            (y[1][j] - dx).abs() <= 1e-12,
            "der_x at step {j}: {} {dx}",
            y[1][j]
        );
        x = x * e + u * (1.0 - e) / k;
    }
    // A second run on the same instance (reset) gives the same bits.
    let again = problem
        .trace(&mut inst, &[k], &strings(&["x", "der_x"]))
        .unwrap();
    assert_eq!(y, again);
}

/// An SSP of `a` (decay.c, FMI 2.0) feeding `b` (decay3.c, FMI 3.0): `a.x → b.u`.
fn mixed_system(dir: &Path) -> PathBuf {
    let a = common::c_fmu(dir, "decay", "a", |x| x);
    let b = decay3(dir, "b", |x| x);
    let ssd = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="mixed">
  <ssd:System name="mixed">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/a.fmu"/>
      <ssd:Component name="b" source="resources/b.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>"#;
    let path = dir.join("mixed.ssp");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    z.start_file("SystemStructure.ssd", opts).unwrap();
    z.write_all(ssd.as_bytes()).unwrap();
    for (name, f) in [("a", &a), ("b", &b)] {
        z.start_file(format!("resources/{name}.fmu"), opts).unwrap();
        z.write_all(&std::fs::read(f).unwrap()).unwrap();
    }
    z.finish().unwrap();
    path
}

#[test]
fn a_system_of_an_fmi2_and_an_fmi3_component_is_coupled_as_the_recursion() {
    let dir = tempfile::tempdir().unwrap();
    let path = mixed_system(dir.path());
    let fmu = Arc::new(Fmu::open(&path).unwrap());
    let sys = fmu.system().unwrap();
    let versions: Vec<Version> = sys.components.iter().map(|c| c.unit.version).collect();
    assert_eq!(versions, [Version::Fmi2, Version::Fmi3]);
    let (h, n, ka, kb) = (0.01, 200, 1.9, 4.3);
    let s = study(&path, |s| {
        s.excitation = strings(&["none"]);
        s.params = strings(&["a.k=0.5..5", "b.k=0.5..9"]);
        s.objective = vec!["peak(b.x)".into()];
        s.stop_time = Some(n as f64 * h);
        s.step = Some(h);
    });
    let problem = optimiser::run::problem(&fmu, &s, false).unwrap();
    let mut inst = Instance::new(&fmu, "t", false).unwrap();
    let y = problem
        .trace(&mut inst, &[ka, kb], &strings(&["a.x", "b.x", "b.u"]))
        .unwrap();
    // Every component steps from the values exchanged at the start of the step (so b.u,
    // read after a step, is a.x from the start of that step).
    let (ea, eb) = ((-ka * h).exp(), (-kb * h).exp());
    let (mut xa, mut xb, mut ub) = (1.0f64, 1.0f64, 1.0f64);
    for j in 0..=n {
        assert!((y[0][j] - xa).abs() <= 1e-13, "a.x at step {j}");
        assert!(
            (y[1][j] - xb).abs() <= 1e-13,
            "b.x at step {j}: {} {xb}",
            y[1][j]
        );
        assert!(
            (y[2][j] - ub).abs() <= 1e-13,
            "b.u at step {j}: {} {ub}",
            y[2][j]
        );
        ub = xa;
        xb = xb * eb + xa * (1.0 - eb) / kb;
        xa *= ea;
    }
    // Without the coupling b would have decayed to e^(-kb T), 50 times less.
    assert!(xb > 10.0 * (-kb * n as f64 * h).exp(), "b feels a: {xb}");
}

#[test]
fn what_the_fmi3_importer_cannot_do_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let run = |fmu: &Path, extra: &[&str]| {
        let mut args = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--excitation",
            "none",
            "--param",
            "k=0.5..5",
            "--objective",
            "peak(x)",
            "--generations",
            "2",
            "--stop-time",
            "1",
            "--out",
        ];
        let out = d.join("out");
        let out = out.to_str().unwrap().to_string();
        let out: &'static str = Box::leak(out.into_boxed_str());
        args.push(out);
        args.extend(extra);
        let o = optimiser(&args);
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let me = decay3(d, "me", |x| {
        x.replace(
            "<CoSimulation modelIdentifier=\"decay3\"",
            "<ModelExchange modelIdentifier=\"decay3\"",
        )
    });
    let (code, err) = run(&me, &[]);
    assert_eq!(code, Some(2), "{err}");
    for w in [
        "only Model Exchange",
        "<ModelExchange modelIdentifier=\"decay3\">",
        "no <CoSimulation> element",
        "not supported",
    ] {
        assert!(err.contains(w), "{w:?}: {err}");
    }

    // The FMI 2.0 folder name in an FMI 3.0 archive is not this platform's FMI 3.0 binary.
    let f = decay3(d, "decay3", |x| x);
    let wrong = common::variant_of(&f, d, "wrong.fmu", |name, b| {
        Some((name.replace("x86_64-linux", "linux64"), b))
    });
    let (code, err) = run(&wrong, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("binaries/x86_64-linux/decay3.so"), "{err}");

    // A step that asks to terminate, and a failing step, fail the candidate with what the FMU
    // said; evaluated here directly (the study's passive design fails alike).
    let fmu = Arc::new(Fmu::open(&f).unwrap());
    for (set, wanted) in [
        (
            "stop_at=0.25",
            &["fmi3DoStep", "terminateSimulation = true", "t = 0.25"][..],
        ),
        (
            "fail_at=0.5",
            &[
                "fmi3DoStep returned fmi3Error",
                "fail_at = 0.5: refusing the step from t = 0.5",
            ][..],
        ),
    ] {
        let s = study(&f, |s| {
            s.excitation = strings(&["none"]);
            s.params = strings(&["k=0.5..5"]);
            s.sets = strings(&[set]);
            s.objective = vec!["peak(x)".into()];
            s.stop_time = Some(1.0);
            s.step = Some(0.01);
        });
        let problem = optimiser::run::problem(&fmu, &s, false).unwrap();
        let mut inst = Instance::new(&fmu, "t", false).unwrap();
        let e = problem
            .trace(&mut inst, &[2.0], &strings(&["x"]))
            .unwrap_err();
        for w in wanted {
            assert!(e.contains(w), "{set}: {w:?}: {e}");
        }
    }
}

/// The project's FMI 3.0 seat: `fmi3/seat.fmu` beside `SEAT_FMU` when that is set (the shipped
/// archive), else assembled as scripts/build-fmu.sh does it, from this build's seat library and
/// the FMI 3.0 description the model-description crate writes from the FMI 2.0 source.
fn fmi3_seat(dir: &Path) -> PathBuf {
    if std::env::var_os("SEAT_FMU").is_some() {
        return common::seat_fmu().with_file_name("fmi3").join("seat.fmu");
    }
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/modelDescription.xml");
    let md = model_description::ModelDescription::parse(&std::fs::read_to_string(src).unwrap())
        .unwrap()
        .converted(model_description::Version::Fmi3);
    let path = dir.join("seat3.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    z.start_file("modelDescription.xml", opts).unwrap();
    z.write_all(md.to_xml().as_bytes()).unwrap();
    z.start_file("binaries/x86_64-linux/seat.so", opts).unwrap();
    z.write_all(&std::fs::read(common::built_library("seat")).unwrap())
        .unwrap();
    z.finish().unwrap();
    path
}

#[test]
fn the_fmi3_seat_gives_the_fmi2_seats_optimum_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seat3 = fmi3_seat(d);
    assert_eq!(
        Fmu::open(&seat3).unwrap().description.model_identifier,
        "seat"
    );
    // The FMI 2.0 seat holding its inputs too, as FMI 3.0 Co-Simulation must.
    let held = common::variant(
        d,
        "held.fmu",
        common::edit_xml(|x| {
            x.replace(
                "canInterpolateInputs=\"true\"",
                "canInterpolateInputs=\"false\"",
            )
        }),
        &[],
    );
    let fmu2 = common::seat_fmu();
    let run = |fmu: &Path, name: &str| {
        let out = d.join(name);
        ok(&optimiser(&[
            "--fmu",
            fmu.to_str().unwrap(),
            // seat.fmu's default study, spelled out: the FMI 3.0 seat carries none.
            "--excitation",
            "sine:a=0.025,d=0.8,v=6.38",
            "--param",
            "k_se=5000..300000",
            "--param",
            "c_se=50..1000",
            "--objective",
            "1.5*peak(a1) + 1.0*peak(ssws) + 1.1*peak(a_se)",
            "--input",
            "x_b=x",
            "--input",
            "v_b=v",
            "--generations",
            "3",
            "--threads",
            "2",
            "--stop-time",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]));
        json(&out, "sine")
    };
    let (r3, r2, rf) = (run(&seat3, "r3"), run(&held, "r2"), run(&fmu2, "rf"));
    let bits = |r: &serde_json::Value, key: &str| -> Vec<u64> {
        let mut v: Vec<u64> = r[key]["params"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["value"].as_f64().unwrap().to_bits())
            .collect();
        v.push(r[key]["objective"].as_f64().unwrap().to_bits());
        v
    };
    for key in ["optimum", "passive"] {
        assert_eq!(bits(&r3, key), bits(&r2, key), "{key}");
    }
    // The interpolating FMI 2.0 seat sees another floor: the hold is what differs.
    assert_ne!(bits(&rf, "passive"), bits(&r3, "passive"));
}
