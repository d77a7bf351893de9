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
        "sine:a=0.025,d=0.8,v=6.38",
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

/// The floors' settings are the preset's `[floor]` (read here with the toml crate), the
/// spec's own win, and an FMU without them gets none: a floor named without its settings,
/// or a CSV floor without its columns, is refused naming what is missing.
#[test]
fn a_floors_settings_and_a_csv_floors_columns_come_from_the_preset_or_the_spec() {
    use optimiser::excitation::Excitation;
    let p = preset();
    let floor = p["floor"].as_table().unwrap();
    let num = |kind: &str, key: &str| -> f64 {
        floor[kind]
            .as_str()
            .unwrap()
            .split(',')
            .find_map(|kv| {
                let (k, v) = kv.split_once('=')?;
                (k.trim() == key).then(|| v.trim().parse().unwrap())
            })
            .unwrap()
    };
    let c = seat(Args {
        excitation: vec!["sine".into(), "hump:v=3.3".into(), "step:rise=0.004".into()],
        ..Default::default()
    });
    let e: Vec<&Excitation> = c.studies.iter().map(|s| &s.simulation.excitation).collect();
    assert_eq!(
        *e[0],
        Excitation::Sine {
            a: num("sine", "a"),
            d: num("sine", "d"),
            v: num("sine", "v")
        }
    );
    assert_eq!(
        *e[1],
        Excitation::Hump {
            a: num("hump", "a"),
            d: num("hump", "d"),
            v: 3.3
        }
    );
    assert_eq!(
        *e[2],
        Excitation::Step {
            height: num("step", "height"),
            rise: 0.004
        }
    );

    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("floor.csv");
    std::fs::write(&csv, "time,x_b,h\n0,0,0\n0.5,0.01,0.02\n1,0.03,0.01\n").unwrap();
    // seat.fmu's preset names the columns: x_b, and v_b, a_b where the file has them.
    let cols = floor["csv"].as_str().unwrap();
    assert!(cols.contains("x=x_b"), "{cols}");
    let with = seat(Args {
        excitation: vec![format!("csv:{},x=h", csv.display())],
        ..Default::default()
    });
    let Excitation::Csv { x, .. } = &with.studies[0].simulation.excitation else {
        panic!()
    };
    assert_eq!(
        x,
        &[0.0, 0.02, 0.01],
        "the spec's column wins over the preset's"
    );

    let bare = common::variant(
        dir.path(),
        "bare.fmu",
        |name, bytes| (name != "resources/studies.toml").then_some(bytes),
        &[],
    );
    for (spec, words) in [
        ("sine".to_string(), "no a, d, v given"),
        ("hump:a=0.01,d=1".to_string(), "no v given"),
        ("step".to_string(), "no height given"),
        (
            format!("csv:{}", csv.display()),
            "no column named for the displacement",
        ),
    ] {
        let err = config(Args {
            fmu: Some(bare.clone()),
            excitation: vec![spec.clone()],
            params: vec!["k_se=5000..300000".into()],
            objective: vec!["peak(a1)".into()],
            ..Default::default()
        })
        .unwrap_err();
        assert!(
            err.contains(words) && err.contains("[floor]"),
            "{spec}: {err}"
        );
    }
    let ok = config(Args {
        fmu: Some(bare),
        excitation: vec![format!("csv:{},x=x_b", csv.display())],
        inputs: vec!["x_b=x".into()],
        params: vec!["k_se=5000..300000".into()],
        objective: vec!["peak(a1)".into()],
        ..Default::default()
    })
    .unwrap();
    let Excitation::Csv { x, .. } = &ok.studies[0].simulation.excitation else {
        panic!()
    };
    assert_eq!(x, &[0.0, 0.01, 0.03]);
}

/// The published values are the preset's `[[published]]` tables of the study's floor, for a
/// study made of the preset's own settings only: its reference is the published optimum and
/// its report is made by default. Another objective, a held parameter or a narrower window
/// leaves the comparison out, and with it the reference and the report.
#[test]
fn published_values_belong_to_the_presets_own_studies_only() {
    let p = preset();
    let tables = p["published"].as_array().unwrap();
    let c = seat(Args::default());
    assert!(
        c.report.is_some(),
        "every study has published values: a report"
    );
    for s in &c.studies {
        let table = tables
            .iter()
            .find(|t| t["excitation"].as_str() == Some(s.name.as_str()))
            .unwrap();
        let pb = s
            .published
            .as_ref()
            .unwrap_or_else(|| panic!("{}: none", s.name));
        let peaks = table["peaks"].as_table().unwrap();
        assert_eq!(pb.peaks.len(), peaks.len());
        for (o, v) in peaks {
            let v = v.as_array().unwrap();
            assert_eq!(
                pb.peak(o),
                Some((v[0].as_float().unwrap(), v[1].as_float().unwrap())),
                "{o}"
            );
        }
        let r = s.reference.as_ref().unwrap();
        let optimum = table["optimum"].as_table().unwrap();
        let want: Vec<f64> = s
            .params
            .iter()
            .map(|q| optimum[&q.name].as_float().unwrap())
            .collect();
        assert_eq!(r.params, want);
        assert_eq!(r.label, table["reference"].as_str().unwrap());
    }
    for extra in [
        Args {
            objective: vec!["peak(a1)".into()],
            ..Default::default()
        },
        Args {
            sets: vec!["m1=70".into()],
            ..Default::default()
        },
        Args {
            window: Some("1..".into()),
            ..Default::default()
        },
        Args {
            excitation: vec!["road:class=C".into()],
            ..Default::default()
        },
    ] {
        let what = format!(
            "{:?} {:?} {:?} {:?}",
            extra.objective, extra.sets, extra.window, extra.excitation
        );
        let c = seat(extra);
        for s in &c.studies {
            assert!(
                s.published.is_none() && s.reference.is_none(),
                "{what}: {}",
                s.name
            );
        }
        assert!(c.report.is_none(), "{what}");
    }
    // Bounds and GA settings may differ.
    let c = seat(Args {
        params: vec!["k_se=6000..90000".into(), "c_se=40..900".into()],
        population: Some(8),
        ..Default::default()
    });
    assert!(c.studies.iter().all(|s| s.published.is_some()));
}

/// Any study file may carry published values: here for the decay FMU, which has no preset.
#[test]
fn a_study_file_gives_published_values_to_any_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::c_fmu(dir.path(), "decay", "decay", |x| x);
    let study = dir.path().join("study.toml");
    std::fs::write(
        &study,
        r#"
params = ["k=0.5..3"]
objective = "peak(x)"
excitation = "none"
[[published]]
excitation = "none"
source = "the handbook"
name = "handbook"
heads = ["handbook passive", "handbook best"]
reference = "the handbook's optimum"
passive = { k = 1.0 }
optimum = { k = 2.75 }
peaks = { x = [0.875, 0.375] }
"#,
    )
    .unwrap();
    let c = config(Args {
        fmu: Some(fmu.clone()),
        study: Some(study.clone()),
        ..Default::default()
    })
    .unwrap();
    let s = &c.studies[0];
    let pb = s.published.as_ref().unwrap();
    assert_eq!(pb.peak("x"), Some((0.875, 0.375)));
    assert_eq!(s.reference.as_ref().unwrap().params, [2.75]);
    // The console prints the published columns, with their reduction.
    let out = dir.path().join("out");
    let run = optimiser(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--study",
        study.to_str().unwrap(),
        "--population",
        "4",
        "--elite",
        "1",
        "--generations",
        "1",
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&run.stdout);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        text.contains("handbook passive") && text.contains("handbook best"),
        "{text}"
    );
    assert!(text.contains("ours at handbook best"), "{text}");
    let row = text.lines().find(|l| l.starts_with("peak(x)")).unwrap();
    let red = format!("{:.2} %", 100.0 * (0.875 - 0.375) / 0.875);
    assert!(
        row.contains("0.875") && row.contains("0.375") && row.contains(&red),
        "{row}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("none.json")).unwrap()).unwrap();
    let peak = json["peaks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["output"] == "x")
        .unwrap();
    assert_eq!(peak["published_passive"], 0.875);
    assert_eq!(peak["published_optimum"], 0.375);
}
