//! An FMU's default studies (`resources/studies.toml`): seat.fmu's are the paper's two, they
//! lie beneath the study file and the flags, and an FMU without them gets no settings of
//! another model: it is refused with what it offers, and nothing is bound by name.

mod common;
use common::optimiser;
use optimiser::cli::{Args, Config};
use std::path::Path;

fn config(args: Args) -> Result<Config, String> {
    Config::from_args(args).map_err(|e| e.0)
}

fn seat(args: Args) -> Config {
    config(Args {
        fmu: Some(common::seat_fmu()),
        ..args
    })
    .unwrap()
}

/// The preset as written in the repository, read here with the toml crate.
fn preset() -> toml::Table {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription/resources/studies.toml");
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn strings(v: &toml::Value) -> Vec<String> {
    match v {
        toml::Value::String(s) => vec![s.clone()],
        toml::Value::Array(a) => a.iter().map(|s| s.as_str().unwrap().to_string()).collect(),
        other => panic!("not a string or list: {other}"),
    }
}

fn inputs(c: &Config, i: usize) -> Vec<String> {
    c.studies[i]
        .simulation
        .inputs
        .iter()
        .map(|b| b.to_string())
        .collect()
}

#[test]
fn seat_fmu_alone_runs_the_studies_it_carries() {
    let p = preset();
    let c = seat(Args::default());
    let names: Vec<&str> = c.studies.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, strings(&p["excitation"]));
    for s in &c.studies {
        let params: Vec<String> = s
            .params
            .iter()
            .map(|r| format!("{}={}..{}", r.name, r.lo, r.hi))
            .collect();
        assert_eq!(params, strings(&p["params"]));
        let inputs: Vec<String> = s.simulation.inputs.iter().map(|b| b.to_string()).collect();
        assert_eq!(inputs, strings(&p["input"]));
        let own = optimiser::objective::Objective::parse(p["objective"].as_str().unwrap()).unwrap();
        assert_eq!(s.objective, own);
        // The window and step are the optimiser's defaults.
        assert_eq!((s.simulation.stop_time, s.step), (5.0, 0.001));
    }
}

#[test]
fn flags_override_the_fmus_default_studies_setting_by_setting() {
    let c = seat(Args {
        excitation: vec!["road:class=C,speed=20".into()],
        objective: vec!["rms(wk(a1))".into()],
        inputs: vec!["x_b=a".into()],
        ..Default::default()
    });
    assert_eq!(c.studies.len(), 1);
    assert_eq!(c.studies[0].name, "road-C");
    assert_eq!(c.studies[0].objective.to_string(), "rms(wk(a1))");
    let names: Vec<&str> = c.studies[0]
        .params
        .iter()
        .map(|r| r.name.as_str())
        .collect();
    assert_eq!(
        names,
        ["k_se", "c_se"],
        "the parameters are still the FMU's"
    );
    // x_b as given, v_b from the FMU's bindings.
    assert_eq!(inputs(&c, 0), ["x_b=a", "v_b=v"]);
    // Without a floor the FMU's bindings (all to the floor) do not apply.
    let c = seat(Args {
        excitation: vec!["none".into()],
        ..Default::default()
    });
    assert!(inputs(&c, 0).is_empty(), "{:?}", inputs(&c, 0));
}

/// The variable names of a model description by causality, read with plain string search.
fn names_by_causality(xml: &str, causality: &str) -> Vec<String> {
    xml.split("<ScalarVariable")
        .skip(1)
        .filter(|sv| sv.contains(&format!("causality=\"{causality}\"")))
        .map(|sv| {
            sv.split("name=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap()
                .to_string()
        })
        .collect()
}

#[test]
fn an_fmu_without_default_studies_is_refused_with_what_it_offers() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::c_fmu(dir.path(), "decay", "decay", |x| x);
    let fmu = fmu.to_str().unwrap();
    let xml =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fmus/decay.xml"))
            .unwrap();
    let out = dir.path().join("results");
    let out = out.to_str().unwrap();
    for (args, missing) in [
        (vec![], "no --param or --objective"),
        (vec!["--param", "k=0.5..2"], "no --objective"),
        (vec!["--objective", "peak(x)"], "no --param"),
    ] {
        let mut all = vec!["--fmu", fmu, "--out", out];
        all.extend(args);
        let run = optimiser(&all);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{err}");
        assert!(
            err.contains(missing) && err.contains("resources/studies.toml"),
            "{err}"
        );
        let params = err
            .split("for --param: ")
            .nth(1)
            .unwrap()
            .lines()
            .next()
            .unwrap();
        for p in names_by_causality(&xml, "parameter") {
            assert!(
                params.contains(&format!("{p} (start")),
                "{p} not offered: {err}"
            );
        }
        let outputs = err
            .split("for --objective: ")
            .nth(1)
            .unwrap()
            .lines()
            .next()
            .unwrap();
        let listed: Vec<&str> = outputs.split(", ").map(str::trim).collect();
        assert_eq!(listed, names_by_causality(&xml, "output"), "{err}");
        assert!(!Path::new(out).join("run.json").exists());
    }
    // With both, it runs, and with no --excitation there is no floor.
    let c = config(Args {
        fmu: Some(fmu.into()),
        params: vec!["k=0.5..2".into()],
        objective: vec!["peak(x)".into()],
        ..Default::default()
    })
    .unwrap();
    assert_eq!(c.studies[0].name, "none");
    assert!(c.studies[0].simulation.inputs.is_empty());
}

#[test]
fn without_default_studies_no_input_is_bound_by_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let bare = common::variant(
        dir.path(),
        "bare.fmu",
        |name, bytes| (name != "resources/studies.toml").then_some(bytes),
        &[],
    );
    let bare = bare.to_str().unwrap();
    let run = optimiser(&[
        "--fmu",
        bare,
        "--excitation",
        "sine",
        "--param",
        "k_se=5000..300000",
        "--objective",
        "peak(a1)",
        "--evaluate",
        "k_se=20000",
        "--out",
        dir.path().join("r").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("the floor drives no input"), "{err}");
}

#[test]
fn a_bad_preset_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, words) in [
        (
            "fmu.fmu",
            "fmu = \"other.fmu\"\n",
            "names an FMU or an output folder",
        ),
        ("typo.fmu", "objectiv = \"peak(a1)\"\n", "unknown field"),
        ("input.fmu", "input = [\"x_b\"]\n", "x_b"),
    ] {
        let f = common::variant(
            dir.path(),
            name,
            |n, bytes| (n != "resources/studies.toml").then_some(bytes),
            &[("resources/studies.toml", text.as_bytes())],
        );
        let err = config(Args {
            fmu: Some(f),
            ..Default::default()
        })
        .unwrap_err();
        assert!(
            err.contains("resources/studies.toml") && err.contains(words),
            "{err}"
        );
    }
}
