//! The optimiser binary as a user runs it: every bad input gets a message naming it and exit
//! code 2; a valid FMI 2.0 description with extra attributes and elements still loads.

mod common;
use common::optimiser;
use std::path::{Path, PathBuf};
use std::process::Output;

fn assert_fails(out: &Output, code: i32, words: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "stderr: {err}");
    for w in words {
        assert!(err.contains(w), "stderr does not mention {w:?}: {err}");
    }
    // Notices (e.g. folders left by killed runs, removed) may come first.
    assert!(
        err.lines().any(|l| l.starts_with("optimiser: error: "))
            || code == 2 && err.starts_with("error:"),
        "{err}"
    );
}

#[test]
fn bad_fmus_are_named_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = |p: &Path| p.to_str().unwrap().to_string();

    assert_fails(&optimiser(&[]), 2, &["no FMU given", "--fmu"]);
    assert_fails(
        &optimiser(&["--fmu", "/nonexistent/seat.fmu"]),
        2,
        &["/nonexistent/seat.fmu", "cannot open it"],
    );

    let corrupt = d.join("corrupt.fmu");
    std::fs::write(&corrupt, b"this is not a zip file at all").unwrap();
    assert_fails(
        &optimiser(&["--fmu", &s(&corrupt)]),
        2,
        &["corrupt.fmu", "not a valid FMU (zip) archive"],
    );

    let outside = std::env::temp_dir().join(format!("seat-zip-slip-{}.txt", std::process::id()));
    let slip_name = format!("../{}", outside.file_name().unwrap().to_str().unwrap());
    let slip = common::variant(d, "slip.fmu", |_, b| Some(b), &[(&slip_name, b"escaped")]);
    assert_fails(
        &optimiser(&["--fmu", &s(&slip)]),
        2,
        &["slip.fmu", &slip_name, "outside the extraction folder"],
    );
    assert!(!outside.exists(), "{} was written", outside.display());

    let no_bin = common::variant(
        d,
        "nobin.fmu",
        |n, b| (!n.starts_with("binaries/")).then_some(b),
        &[],
    );
    assert_fails(
        &optimiser(&["--fmu", &s(&no_bin)]),
        2,
        &["no binary for this platform", "binaries/linux64/seat.so"],
    );

    let v1 = common::variant(
        d,
        "v1.fmu",
        common::edit_xml(|x| x.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"")),
        &[],
    );
    assert_fails(
        &optimiser(&["--fmu", &s(&v1)]),
        2,
        &["fmiVersion=\"1.0\"", "expected \"2.0\""],
    );

    let me = common::variant(
        d,
        "me.fmu",
        common::edit_xml(|x| {
            let start = x.find("<CoSimulation").unwrap();
            let end = start + x[start..].find("/>").unwrap() + 2;
            format!(
                "{}<ModelExchange modelIdentifier=\"seat\"/>{}",
                &x[..start],
                &x[end..]
            )
        }),
        &[],
    );
    assert_fails(
        &optimiser(&["--fmu", &s(&me)]),
        2,
        &["no <CoSimulation> element", "Model Exchange"],
    );

    let no_md = common::variant(
        d,
        "nomd.fmu",
        |n, b| (n != "modelDescription.xml").then_some(b),
        &[],
    );
    assert_fails(
        &optimiser(&["--fmu", &s(&no_md)]),
        2,
        &["no modelDescription.xml"],
    );
}

#[test]
fn bad_settings_are_named_with_exit_code_2() {
    let fmu = common::seat_fmu();
    let fmu = fmu.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--param", "nope=1..2"],
            vec!["no Real parameter \"nope\"", "k_se, c_se"],
        ),
        (
            vec!["--param", "k_se=5..1"],
            vec!["lower bound 5 is not below upper bound 1"],
        ),
        (vec!["--param", "k_se:5..1"], vec!["NAME=LO..HI"]),
        (vec!["--param", "a1=0..1"], vec!["no Real parameter \"a1\""]),
        (
            vec!["--objective", "peak(zzz)"],
            vec![
                "no Real output, calculated parameter or parameter \"zzz\"",
                "a1",
            ],
        ),
        (
            vec!["--objective", "peak(a11)"],
            vec!["\"a11\"", "close names: a1", "    peak(a11)\n         ^"],
        ),
        (
            vec!["--objective", "1.5*max(a1)"],
            vec![
                "'a1' is a signal, not a number",
                "    1.5*max(a1)\n            ^",
            ],
        ),
        (
            vec!["--objective", "1.5*rms(a1"],
            vec![
                "--objective: expected ')' after the arguments of rms",
                "    1.5*rms(a1\n              ^",
            ],
        ),
        (
            vec!["--objective", "rms(wk(a1))", "--step", "0.002"],
            vec!["wk at communication step 0.002 s", "at most 1.303e-3 s"],
        ),
        (
            vec!["--objective", "mtvv(a1, from=4.5)"],
            vec!["expected a window of at least 1 s"],
        ),
        (
            vec!["--window", "3..1"],
            vec!["--window \"3..1\"", "it is empty"],
        ),
        (
            vec!["--window", "0..6"],
            vec!["after the run ends at 5 s", "FROM..TO"],
        ),
        (vec!["--window", "0.5"], vec!["no '..'"]),
        (
            vec!["--excitation", "square"],
            vec!["\"square\" is not known"],
        ),
        (
            vec!["--excitation", "csv:/nonexistent/floor.csv"],
            vec!["/nonexistent/floor.csv", "cannot read it"],
        ),
        (
            vec!["--stop-time", "1.0005"],
            vec!["not a whole number of --step"],
        ),
        (vec!["--step", "0"], vec!["--step 0"]),
        (
            vec!["--population", "1"],
            vec!["population = 1", "at least 2"],
        ),
        (vec!["--elite", "60"], vec!["elite = 60"]),
        (vec!["--threads", "0"], vec!["--threads 0"]),
        (
            vec!["--input", "zz=x"],
            vec!["--input zz=x", "no Real input \"zz\"", "x_b, v_b"],
        ),
        (
            vec!["--input", "x_b=y"],
            vec!["signal \"y\" is not x, v, a or a finite number"],
        ),
        (vec!["--input", "x_b"], vec!["--input \"x_b\": no '='"]),
        (
            vec!["--input", "x_b=x", "--input", "x_b=v"],
            vec!["input x_b is bound twice"],
        ),
        (
            vec!["--excitation", "none", "--input", "v_b=v"],
            vec!["--input v_b=v: binds the floor's v, but --excitation none"],
        ),
        (
            vec!["--input", "x_b=0.01", "--input", "v_b=0"],
            vec!["the floor drives no input", "--excitation none"],
        ),
        (
            vec!["--set", "nope=1"],
            vec!["--set nope=1", "no Real parameter \"nope\"", "k_se, c_se"],
        ),
        (
            vec!["--set", "c_se=100"],
            vec!["c_se is also optimised by --param"],
        ),
        (
            vec!["--set", "m1=heavy"],
            vec!["--set m1=heavy: heavy has no value to take"],
        ),
        (
            vec!["--set", "m1=70", "--set", "m1=80"],
            vec!["m1 is set twice"],
        ),
        (
            vec!["--excitation", "road:class=Q"],
            vec!["class = \"Q\": expected an ISO 8608 class A to H"],
        ),
    ];
    for (extra, words) in cases {
        let mut args = vec!["--fmu", fmu, "--out", dir.path().to_str().unwrap()];
        args.extend(&extra);
        assert_fails(&optimiser(&args), 2, &words);
    }
    // A CSV floor: a stop time past its end names the file's last time; its own end must be
    // a whole number of steps; line numbers count blank lines.
    let csv = dir.path().join("short.csv");
    std::fs::write(&csv, "time,x_b,v_b\n0,0,0\n1,0.01,0\n").unwrap();
    let spec = format!("csv:{}", csv.display());
    assert_fails(
        &optimiser(&["--fmu", fmu, "--excitation", &spec, "--stop-time", "5"]),
        2,
        &[
            "--stop-time 5 s is past the end of",
            "short.csv (last time 1 s)",
        ],
    );
    std::fs::write(&csv, "time,x_b\n0,0\n1.0005,0.01\n").unwrap();
    assert_fails(
        &optimiser(&["--fmu", fmu, "--excitation", &spec]),
        2,
        &[
            "ends at 1.0005 s (its last time)",
            "not a whole number of --step 0.001 s",
        ],
    );
    std::fs::write(&csv, "time,x_b\n\n0,0\n\n1,high\n").unwrap();
    assert_fails(
        &optimiser(&["--fmu", fmu, "--excitation", &spec]),
        2,
        &["short.csv: line 5: x_b = \"high\""],
    );
    // Study file with a misspelt key.
    let study = dir.path().join("study.toml");
    std::fs::write(&study, format!("fmu = {fmu:?}\npopulaton = 10\n")).unwrap();
    assert_fails(
        &optimiser(&["--study", study.to_str().unwrap()]),
        2,
        &["study.toml", "populaton"],
    );
    // clap's own usage errors are exit code 2 too.
    assert_eq!(
        optimiser(&["--fmu", fmu, "--seed", "x"]).status.code(),
        Some(2)
    );
    // An output folder that cannot be made: refused before any simulation, exit code 2.
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").unwrap();
    let out = optimiser(&[
        "--fmu",
        fmu,
        "--excitation",
        "sine",
        "--generations",
        "1",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_fails(
        &out,
        2,
        &["cannot write in the output folder", "a-file", "--out"],
    );
    assert!(out.stdout.is_empty(), "no study ran");
}

#[test]
fn csv_and_road_studies_are_named_after_their_floor_and_csv_windows_are_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("other")).unwrap();
    // 1.2 s of a 1 cm bump, one row every 10 ms (and the same floor at half the height).
    for (file, height) in [("bump.csv", 0.01), ("other/bump.csv", 0.005)] {
        let mut text = String::from("time,x_b\n");
        for k in 0..=120 {
            let t = k as f64 * 0.01;
            let x = if (0.1..=0.3).contains(&t) {
                height * (std::f64::consts::PI * (t - 0.1) / 0.2).sin()
            } else {
                0.0
            };
            text += &format!("{t},{x}\n");
        }
        std::fs::write(d.join(file), text).unwrap();
    }
    let out_dir = d.join("results");
    let a = format!("csv:{}", d.join("bump.csv").display());
    let b = format!("csv:{}", d.join("other/bump.csv").display());
    let out = optimiser(&[
        "--fmu",
        common::seat_fmu().to_str().unwrap(),
        "--excitation",
        &a,
        "--excitation",
        &b,
        "--excitation",
        "road:class=C,speed=20,seed=3",
        "--population",
        "6",
        "--generations",
        "1",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    for w in [
        "== study bump ==",
        "== study bump-2 ==",
        "== study road-C ==",
    ] {
        assert!(stdout.contains(w), "stdout lacks {w:?}:\n{stdout}");
    }
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(
            &std::fs::read_to_string(out_dir.join(format!("{name}.json"))).unwrap(),
        )
        .unwrap()
    };
    for name in ["bump", "bump-2"] {
        let j = read(name);
        assert_eq!(j["study"]["stop_time"], 1.2, "{name}");
        assert!(j["study"]["excitation"]
            .as_str()
            .unwrap()
            .contains("bump.csv (v derived"));
    }
    // The smaller bump shakes the seat less.
    assert!(
        read("bump-2")["passive"]["objective"].as_f64().unwrap()
            < read("bump")["passive"]["objective"].as_f64().unwrap()
    );
    let road = read("road-C");
    assert_eq!(road["study"]["stop_time"], 5.0);
    assert!(road["study"]["excitation"]
        .as_str()
        .unwrap()
        .contains("class C"));
}

#[test]
fn extra_attributes_and_elements_of_a_valid_description_load() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::variant(
        dir.path(),
        "extra.fmu",
        common::edit_xml(|x| {
            x.replace(
                "causality=\"parameter\" variability=\"tunable\"",
                "causality=\"parameter\" variability=\"tunable\" canHandleMultipleSetPerTimeInstant=\"true\"",
            )
            .replace(
                "</fmiModelDescription>",
                "  <Annotations><Tool name=\"x\"><anything deep=\"1\"/></Tool></Annotations>\n</fmiModelDescription>",
            )
        }),
        &[],
    );
    let out = optimiser(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "sine:a=0.025,d=0.8,v=6.38",
        "--generations",
        "2",
        "--out",
        dir.path().join("res").to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn paper_study_prints_the_tables_and_writes_json_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("results");
    let out = optimiser(&[
        "--fmu",
        common::seat_fmu().to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    for w in [
        "== study sine ==",
        "== study step ==",
        "paper GA",
        "5014.1",
        "42934.0",
        "8.79210",
        "21.34590",
        "objective",
    ] {
        assert!(stdout.contains(w), "stdout lacks {w:?}:\n{stdout}");
    }
    for name in ["sine", "step"] {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out_dir.join(format!("{name}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(json["study"]["seed"], 1);
        assert_eq!(
            json["fmu"]["guid"],
            "{8c4f1a52-3d6e-4f0b-9a71-2e5b6c7d8e90}"
        );
        assert_eq!(json["study"]["ga"]["population"], 50);
        assert_eq!(json["study"]["window"]["from"], 0.0);
        assert_eq!(json["study"]["window"]["to"], 5.0);
        // Terms are weighted (labelled with their weight), metrics raw.
        let terms = json["optimum"]["terms"].as_array().unwrap();
        let metrics = json["optimum"]["metrics"].as_array().unwrap();
        let value = |v: &serde_json::Value| v["value"].as_f64().unwrap();
        for (i, (w, m)) in [(1.5, "a1"), (1.0, "ssws"), (1.1, "a_se")]
            .iter()
            .enumerate()
        {
            assert_eq!(metrics[i]["name"], format!("peak({m})"));
            assert_eq!(terms[i]["name"], format!("{w}*peak({m})"));
            assert!((value(&terms[i]) - w * value(&metrics[i])).abs() <= 1e-14 * value(&terms[i]));
        }
        let total: f64 = terms.iter().map(value).sum();
        assert!((total - json["optimum"]["objective"].as_f64().unwrap()).abs() < 1e-12);
        if name == "sine" {
            // A fact in closed form: the floor starts moving at v_b(0) = A ω while the seat is
            // at rest, so the seat's acceleration starts at c_se A ω / m_se, and for the
            // passive seat that is its peak (docs/optimiser.md). The passive seat's other
            // numbers are checked against an exact reference in tests/test_optimiser_reference.py.
            let w = std::f64::consts::PI * 6.38 / 0.8;
            let a_se0 = 2156.0 * 0.025 * w / 15.0;
            let passive = &json["passive"]["metrics"][2];
            assert_eq!(passive["name"], "peak(a_se)");
            assert!(
                (value(passive) - a_se0).abs() <= 1e-12 * a_se0,
                "{} vs {a_se0}",
                value(passive)
            );
        }
        assert!(json["evaluations"].as_u64().unwrap() >= 50);
        assert_eq!(json["failures"], 0);
        let csv = std::fs::read_to_string(out_dir.join(format!("{name}-generations.csv"))).unwrap();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("generation,best,mean,worst,evaluations,time_s")
        );
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len() as u64, json["generations"].as_u64().unwrap() + 1);
        assert_eq!(
            rows.last().unwrap()[1],
            json["optimum"]["objective"].as_f64().unwrap()
        );
    }
}

#[test]
fn help_explains_each_setting_with_its_default() {
    let out = optimiser(&["--help"]);
    let help = String::from_utf8(out.stdout).unwrap();
    for w in [
        "--fmu",
        "--param",
        "resources/studies.toml",
        "--excitation",
        "--objective",
        "rms(wk(a1), from=0.5)",
        "--window",
        "vdv",
        "seat",
        "wk(",
        "--stop-time",
        "[default: 5]",
        "--seed",
        "--threads",
        "--population",
        "[default: 50]",
        "--out",
        "--study",
        "--input",
        "NAME=SIGNAL",
        "bindings, for the inputs not bound here",
        "keeps its start value",
        "--set",
        "NAME=VALUE",
        "road:class=C,speed=20,seed=1",
        "none",
    ] {
        assert!(help.contains(w), "--help lacks {w:?}");
    }
}

#[test]
fn the_example_study_file_is_the_default_study() {
    use optimiser::cli::{Args, Config};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let from_file = Config::from_args(Args {
        study: Some(root.join("optimiser/studies/paper.toml")),
        fmu: Some(common::seat_fmu()),
        ..Default::default()
    })
    .unwrap();
    let default = Config::from_args(Args {
        fmu: Some(common::seat_fmu()),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(
        format!("{:?}", from_file.studies),
        format!("{:?}", default.studies)
    );
    // A flag overrides the file.
    let over = Config::from_args(Args {
        study: Some(root.join("optimiser/studies/paper.toml")),
        fmu: Some(common::seat_fmu()),
        seed: Some(9),
        population: Some(20),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(over.studies[0].seed, 9);
    assert_eq!(over.studies[0].ga.population, 20);
    assert_eq!(over.studies[0].ga.generations, 100);
}

#[test]
fn study_files_hold_inputs_and_held_parameters() {
    use optimiser::cli::{Args, Config};
    use optimiser::excitation::Signal;
    let dir = tempfile::tempdir().unwrap();
    let load = |text: &str, args: Args| {
        let path = dir.path().join("s.toml");
        std::fs::write(&path, text).unwrap();
        Config::from_args(Args {
            study: Some(path),
            fmu: Some(common::seat_fmu()),
            ..args
        })
    };
    let c = load(
        "excitation = \"hump\"\ninput = [\"x_b=x\", \"v_b=-0.5\"]\nset = { m1 = 45, k1 = 1.5e5 }\n",
        Args::default(),
    )
    .unwrap();
    let s = &c.studies[0];
    let inputs: Vec<String> = s.simulation.inputs.iter().map(|b| b.to_string()).collect();
    assert_eq!(inputs, ["x_b=x", "v_b=-0.5"]);
    assert_eq!(s.simulation.inputs[1].signal, Signal::Const(-0.5));
    let set: Vec<(&str, f64)> = s
        .simulation
        .set
        .iter()
        .map(|p| (p.name.as_str(), p.value))
        .collect();
    assert_eq!(set, [("k1", 1.5e5), ("m1", 45.0)]);
    assert!(s.published.is_none());
    // A list works too, and flags win over the file.
    let c = load(
        "input = \"x_b=a\"\nset = [\"m2=12.5\"]\n",
        Args {
            sets: vec!["m3=30".into()],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(c.studies[0].simulation.inputs[0].signal, Signal::A);
    assert_eq!(c.studies[0].simulation.set[0].name, "m3");
    let e = load("set = { m1 = true }\n", Args::default()).unwrap_err();
    assert!(
        e.0.contains("s.toml: set: m1 = true is neither a number nor an expression"),
        "{}",
        e.0
    );
}

/// `--evaluate`: designs scored without a search, a failing one reported with its reason,
/// bad designs refused. (Its numbers are checked against an exact reference in
/// tests/test_optimiser_reference.py.)
#[test]
fn evaluate_scores_designs_without_a_search() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("results");
    let fmu = common::seat_fmu();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--excitation",
            "sine",
            "--stop-time",
            "0.5",
            "--out",
            out_dir.to_str().unwrap(),
            "--threads",
            "1",
        ];
        args.extend(extra);
        optimiser(&args)
    };
    // k_se = 2e6 is past the FMU's maximum 1e6: fmi2SetReal refuses it.
    let out = run(&[
        "--evaluate",
        "c_se=55.5,k_se=5014.1",
        "--evaluate",
        "k_se=2e6,c_se=50",
    ]);
    common::ok(&out);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        stdout.contains("design k_se = 5014.1, c_se = 55.5: objective ")
            && stdout.contains("design k_se = 2000000, c_se = 50: FAILED: "),
        "{stdout}"
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("sine-evaluation.json")).unwrap(),
    )
    .unwrap();
    let designs = json["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 2);
    assert_eq!(designs[0]["params"][0]["value"], 5014.1);
    assert_eq!(designs[0]["params"][1]["value"], 55.5);
    let terms: f64 = designs[0]["terms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["value"].as_f64().unwrap())
        .sum();
    assert!((terms - designs[0]["objective"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(designs[0]["metrics"][0]["name"], "peak(a1)");
    assert!(
        designs[1]["error"].as_str().unwrap().contains("k_se"),
        "{}",
        designs[1]
    );
    assert_eq!(json["inputs"], serde_json::json!(["x_b=x", "v_b=v"]));
    // No search ran: no generations, no checkpoint, no report.
    assert!(!out_dir.join("sine.json").exists());
    assert!(!out_dir.join("sine-generations.csv").exists());
    assert!(!out_dir.join("report").exists());
    // Every design failed: exit code 3.
    assert_fails(
        &run(&["--evaluate", "k_se=2e6,c_se=50"]),
        3,
        &["every design failed"],
    );
    assert_fails(
        &run(&["--evaluate", "k_se=5000"]),
        2,
        &["--evaluate \"k_se=5000\": no value for c_se"],
    );
    assert_fails(
        &run(&["--evaluate", "k_se=5000,c_se=50", "--report", "r"]),
        2,
        &["--report"],
    );
}
