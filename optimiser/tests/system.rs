//! The optimiser on an SSP system (vehicle_seat.ssp from this build's libraries, or the shipped one):
//! names addressed as `component.variable`, the SSD's parameter bindings against the same
//! values given with --set, determinism on 1 and 2 threads and worker processes, `kill -9`
//! and --resume, fault isolation with a component that crashes, and bad systems and names
//! refused with exit code 2 and a message naming what is wrong. (Agreement with libcosim's
//! master: tests/test_system_optimiser.py.)

mod common;
use common::ok;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn ssp() -> PathBuf {
    let p = common::system_ssp();
    assert!(
        p.exists(),
        "{} does not exist: build it with scripts/build-fmu.sh",
        p.display()
    );
    p
}

/// The built SSP's entries, its SSD as text.
fn entries() -> (String, Vec<(String, Vec<u8>)>) {
    let mut z = zip::ZipArchive::new(std::fs::File::open(ssp()).unwrap()).unwrap();
    let mut ssd = String::new();
    let mut rest = vec![];
    for i in 0..z.len() {
        let mut e = z.by_index(i).unwrap();
        let mut bytes = vec![];
        std::io::copy(&mut e, &mut bytes).unwrap();
        if e.name() == "SystemStructure.ssd" {
            ssd = String::from_utf8(bytes).unwrap();
        } else {
            rest.push((e.name().to_string(), bytes));
        }
    }
    (ssd, rest)
}

/// An SSP at `dir/name` with the SSD `ssd` (None: no SSD) and `files` (name, bytes).
fn write_ssp(dir: &Path, name: &str, ssd: Option<&str>, files: &[(String, Vec<u8>)]) -> PathBuf {
    let path = dir.join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default();
    if let Some(ssd) = ssd {
        z.start_file("SystemStructure.ssd", opts).unwrap();
        z.write_all(ssd.as_bytes()).unwrap();
    }
    for (n, b) in files {
        z.start_file(n.as_str(), opts).unwrap();
        z.write_all(b).unwrap();
    }
    z.finish().unwrap();
    path
}

/// The built SSP with its SSD edited.
fn edited(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let (ssd, files) = entries();
    let new = edit(ssd.clone());
    assert_ne!(new, ssd, "the edit changes the SSD");
    write_ssp(dir, name, Some(&new), &files)
}

fn run(fmu: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(study())
        .args(extra)
        .output()
        .unwrap()
}

fn study() -> [&'static str; 18] {
    [
        "--excitation",
        "none",
        "--param",
        "seat.k_se=4000..80000",
        "--param",
        "seat.c_se=40..3000",
        "--objective",
        "rms(wk(seat.a1))",
        "--constraint",
        "peak(seat.ssws) <= 0.02",
        "--stop-time",
        "2",
        "--population",
        "8",
        "--generations",
        "6",
        "--no-report",
        "--no-progress",
    ]
}

/// The JSON but for the wall time and the thread count, and the generations CSV but for its
/// time column.
fn results(out: &Path) -> (serde_json::Value, Vec<String>) {
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("none.json")).unwrap()).unwrap();
    let o = json.as_object_mut().unwrap();
    o.remove("time");
    o.remove("threads");
    let csv = std::fs::read_to_string(out.join("none-generations.csv")).unwrap();
    let rows = csv
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    (json, rows)
}

fn refused(out: &Output, wants: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for w in wants {
        assert!(err.contains(w), "{err}\n  wanted: {w}");
    }
}

#[test]
fn the_same_study_on_1_and_2_threads_and_worker_processes_gives_the_same_result() {
    let dir = tempfile::tempdir().unwrap();
    let mut seen = vec![];
    for (name, extra) in [
        ("in1", &["--in-process", "--threads", "1"][..]),
        ("in2", &["--in-process", "--threads", "2"][..]),
        ("w2", &["--threads", "2"][..]),
    ] {
        let out = dir.path().join(name);
        ok(&run(&ssp(), &out, extra));
        seen.push(results(&out));
    }
    let (json, _) = &seen[0];
    assert!(json["simulations"].as_u64().unwrap() >= 20, "{json}");
    assert_eq!(json["failures"], 0);
    let names: Vec<&str> = json["optimum"]["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["seat.k_se", "seat.c_se"]);
    // The seat is softer than the passive one and the comfort better.
    let k = json["optimum"]["params"][0]["value"].as_f64().unwrap();
    assert!(k < 19600.0, "{k}");
    assert!(
        json["optimum"]["objective"].as_f64().unwrap()
            < json["passive"]["objective"].as_f64().unwrap()
    );
    assert_eq!(seen[0], seen[1], "1 and 2 threads");
    assert_eq!(seen[0], seen[2], "threads and worker processes");

    // The optimum given back as --reference (names in another order) scores as the optimum.
    let p = &json["optimum"]["params"];
    let given = format!(
        "seat.c_se={},seat.k_se={}",
        p[1]["value"].as_f64().unwrap(),
        p[0]["value"].as_f64().unwrap()
    );
    let out = dir.path().join("ref");
    ok(&run(&ssp(), &out, &["--in-process", "--reference", &given]));
    let (again, _) = results(&out);
    assert_eq!(again["reference"]["params"], json["optimum"]["params"]);
    assert_eq!(
        again["reference"]["objective"],
        json["optimum"]["objective"]
    );
    assert_eq!(again["reference"]["metrics"], json["optimum"]["metrics"]);
}

#[test]
fn parameter_values_bound_in_the_ssd_are_those_of_set() {
    // Inline on the seat, from an .ssv file on the vehicle; the same values by --set on the
    // built SSP must give the same passive design and optimum, bit for bit.
    let dir = tempfile::tempdir().unwrap();
    let (m1, ms, f) = (5.83, 231.7, -912.4);
    let (ssd, mut files) = entries();
    let ssd = ssd
        .replace(
            "source=\"resources/seat.fmu\">",
            &format!(
                "source=\"resources/seat.fmu\">\n<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\
                 <ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"p\">\
                 <ssv:Parameters><ssv:Parameter name=\"m1\"><ssv:Real value=\"{m1}\"/></ssv:Parameter></ssv:Parameters>\
                 </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>"
            ),
        )
        .replace(
            "source=\"resources/vehicle.fmu\">",
            "source=\"resources/vehicle.fmu\">\n<ssd:ParameterBindings><ssd:ParameterBinding prefix=\"car.\" source=\"resources/car.ssv\"/></ssd:ParameterBindings>",
        );
    files.push((
        "resources/car.ssv".into(),
        format!(
            "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"car\">\
             <ssv:Parameters><ssv:Parameter name=\"car.m_s\"><ssv:Real value=\"{ms}\"/></ssv:Parameter>\
             <ssv:Parameter name=\"car.F_static\"><ssv:Real value=\"{f}\"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"
        )
        .into_bytes(),
    ));
    let bound = write_ssp(dir.path(), "bound.ssp", Some(&ssd), &files);
    let a = dir.path().join("a");
    ok(&run(&bound, &a, &["--in-process"]));
    let b = dir.path().join("b");
    let (m1, ms, f) = (
        format!("seat.m1={m1}"),
        format!("vehicle.m_s={ms}"),
        format!("vehicle.F_static={f}"),
    );
    ok(&run(
        &ssp(),
        &b,
        &["--in-process", "--set", &m1, "--set", &ms, "--set", &f],
    ));
    let c = dir.path().join("c");
    ok(&run(&ssp(), &c, &["--in-process"]));
    let (ra, rb, rc) = (results(&a), results(&b), results(&c));
    for key in ["optimum", "passive", "generations", "simulations"] {
        assert_eq!(ra.0[key], rb.0[key], "{key}");
    }
    assert_eq!(ra.1, rb.1);
    assert_ne!(
        ra.0["passive"], rc.0["passive"],
        "the bindings change the system"
    );

    // A value bound to an optimised parameter is the passive design's.
    let ssd = entries().0.replace(
        "source=\"resources/seat.fmu\">",
        "source=\"resources/seat.fmu\">\n<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>\
         <ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"p\">\
         <ssv:Parameters><ssv:Parameter name=\"c_se\"><ssv:Real value=\"777.5\"/></ssv:Parameter></ssv:Parameters>\
         </ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>",
    );
    let c_se = write_ssp(dir.path(), "c_se.ssp", Some(&ssd), &entries().1);
    let e = dir.path().join("e");
    ok(&run(&c_se, &e, &["--in-process"]));
    let passive = &results(&e).0["passive"]["params"];
    assert_eq!(passive[0]["value"], 19600.0);
    assert_eq!(passive[1]["value"], 777.5);
}

/// Starts the run and kills it with SIGKILL once the checkpoint has passed `after`.
fn kill_after(fmu: &Path, out: &Path, extra: &[&str], after: u64) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(study())
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = out.join("none.checkpoint.json");
    let generation = || -> Option<u64> {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&ck).ok()?).ok()?;
        v["generation"].as_u64()
    };
    let start = Instant::now();
    while generation().is_none_or(|g| g < after) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(start.elapsed() < Duration::from_secs(120), "no checkpoint");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("none.json").exists(), "killed after the end");
}

#[test]
fn a_killed_run_resumes_to_the_result_of_one_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let extra = ["--threads", "2", "--mutation-rate", "0.4"];
    ok(&run(&ssp(), &whole, &extra));
    let cut = dir.path().join("cut");
    kill_after(&ssp(), &cut, &extra, 2);
    let resumed = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .arg("--resume")
        .arg(&cut)
        .output()
        .unwrap();
    ok(&resumed);
    assert_eq!(results(&whole), results(&cut));
}

/// faulty.fmu (tests/fmus/faulty.c) compiled to segfault in fmi2DoStep for LO <= p < HI, or
/// (`mode` 7) to give +inf there.
fn faulty_fmu(dir: &Path, mode: u32, lo: f64, hi: f64) -> PathBuf {
    let so = common::faulty_library(dir, &format!("faulty-{mode}.so"), mode, lo, hi);
    let path = dir.join(format!("faulty-{mode}.fmu"));
    write_ssp(
        dir,
        &format!("faulty-{mode}.fmu"),
        None,
        &[
            (
                "modelDescription.xml".into(),
                std::fs::read(
                    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fmus/faulty.xml"),
                )
                .unwrap(),
            ),
            (
                "binaries/linux64/faulty.so".into(),
                std::fs::read(&so).unwrap(),
            ),
        ],
    );
    path
}

/// The vehicle with a faulty FMU `f` on its floor: vehicle.x_floor → f.x_b.
fn faulty_system(dir: &Path, mode: u32) -> PathBuf {
    let (ssd, files) = entries();
    let vehicle = files
        .iter()
        .find(|(n, _)| n == "resources/vehicle.fmu")
        .unwrap()
        .clone();
    let start = ssd.find("<ssd:Elements>").unwrap();
    let end = ssd.find("</ssd:Connections>").unwrap() + "</ssd:Connections>".len();
    let system = "<ssd:Elements>\
        <ssd:Component name=\"vehicle\" source=\"resources/vehicle.fmu\"/>\
        <ssd:Component name=\"f\" source=\"resources/f.fmu\"/></ssd:Elements>\
        <ssd:Connections><ssd:Connection startElement=\"vehicle\" startConnector=\"x_floor\" endElement=\"f\" endConnector=\"x_b\"/></ssd:Connections>";
    let ssd = format!("{}{system}{}", &ssd[..start], &ssd[end..]);
    let f = std::fs::read(faulty_fmu(dir, mode, 0.0, 0.3)).unwrap();
    write_ssp(
        dir,
        &format!("faulty-{mode}.ssp"),
        Some(&ssd),
        &[vehicle, ("resources/f.fmu".into(), f)],
    )
}

#[test]
fn a_component_that_crashes_costs_only_its_candidate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let common = [
        "--excitation",
        "none",
        "--param",
        "f.p=0..1",
        "--objective",
        "peak(f.y)",
        "--stop-time",
        "0.2",
        "--population",
        "20",
        "--generations",
        "6",
        "--seed",
        "11",
        "--no-report",
        "--no-progress",
    ];
    let twin = faulty_system(d, 7);
    let twin_out = d.join("twin");
    ok(&Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args([
            "--fmu",
            twin.to_str().unwrap(),
            "--out",
            twin_out.to_str().unwrap(),
            "--in-process",
            "--threads",
            "1",
        ])
        .args(common)
        .output()
        .unwrap());
    let crash = faulty_system(d, 1);
    let out = d.join("crash");
    ok(&Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args([
            "--fmu",
            crash.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
        ])
        .args(common)
        .output()
        .unwrap());
    let (a, b) = (results(&twin_out), results(&out));
    assert!(
        a.0["failures"].as_u64().unwrap() >= 3,
        "the faulty range is met"
    );
    for key in [
        "optimum",
        "passive",
        "generations",
        "simulations",
        "failures",
    ] {
        assert_eq!(a.0[key], b.0[key], "{key}");
    }
    let examples = b.0["failure_examples"].as_array().unwrap();
    assert!(!examples.is_empty());
    for e in examples {
        assert!(
            e.as_str().unwrap().contains("worker killed by SIGSEGV"),
            "{e}"
        );
    }
}

#[test]
fn bad_systems_and_names_are_refused_naming_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out");
    let s = ssp();
    let with = |extra: &[&str]| {
        let mut args: Vec<&str> = study().to_vec();
        args.extend_from_slice(extra);
        Command::new(env!("CARGO_BIN_EXE_optimiser"))
            .arg("--fmu")
            .arg(&s)
            .arg("--out")
            .arg(&out)
            .args(args)
            .output()
            .unwrap()
    };
    // Names.
    refused(
        &with(&["--param", "nope.k_se=1..2"]),
        &[
            "--param nope.k_se",
            "seat.k_se",
            "vehicle.k_s",
            "no component \"nope\", the components are vehicle, seat",
        ],
    );
    refused(&with(&["--param", "seat.nope=1..2"]), &["seat.nope"]);
    refused(
        &with(&["--param", "k_se=1..2"]),
        &["\"k_se\"", "named component.variable, e.g. seat.k_se"],
    );
    refused(&with(&["--objective", "rms(seat.zz)"]), &["seat.zz"]);
    refused(
        &with(&["--reference", "seat.k_se=5000"]),
        &["--reference \"seat.k_se=5000\"", "no value for seat.c_se"],
    );
    refused(
        &with(&["--reference", "seat.k_se=5000,seat.c_se=1,seat.m1=2"]),
        &["seat.m1 is not an optimised parameter"],
    );
    refused(
        &with(&["--set", "vehicle.x_floor=1"]),
        &["vehicle.x_floor", "Real parameter"],
    );
    // A connected input is the master's to set.
    refused(
        &with(&["--input", "seat.x_b=0.1"]),
        &["seat.x_b", "Real input"],
    );
    // The floor moves nothing: the system has no free input.
    let sine = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args([
            "--fmu",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--excitation",
            "sine:a=0.02,d=0.9,v=7",
            "--param",
            "seat.k_se=4000..8000",
            // A system carries no default studies: without an objective it has no study.
            "--objective",
            "rms(wk(seat.a1))",
        ])
        .output()
        .unwrap();
    refused(&sine, &["the floor drives no input", "--excitation none"]);

    // Systems.
    let cases: Vec<(PathBuf, Vec<&str>)> = vec![
        (
            edited(d, "v2.ssp", |t| {
                t.replace(
                    " version=\"1.0\" name=\"vehicle_seat\"",
                    " version=\"2.0\" name=\"vehicle_seat\"",
                )
            }),
            vec!["not an SSP 1.0", "version=\"2.0\": expected \"1.0\""],
        ),
        (
            edited(d, "missing-var.ssp", |t| {
                t.replace("endConnector=\"x_b\"", "endConnector=\"x_q\"")
            }),
            vec![
                "connection vehicle.x_floor → seat.x_q",
                "component \"seat\"",
                "no Real input \"x_q\"",
                "x_b, v_b",
            ],
        ),
        (
            edited(d, "missing-comp.ssp", |t| {
                t.replace("endElement=\"vehicle\"", "endElement=\"truck\"")
            }),
            vec![
                "seat.F_total → truck.F_seat",
                "no component \"truck\"",
                "vehicle, seat",
            ],
        ),
        (
            edited(d, "not-an-output.ssp", |t| {
                t.replace("startConnector=\"F_total\"", "startConnector=\"k_se\"")
            }),
            vec!["seat.k_se → vehicle.F_seat", "not an output"],
        ),
        (
            edited(d, "twice.ssp", |t| {
                t.replace("endConnector=\"v_b\"", "endConnector=\"x_b\"")
            }),
            vec!["seat.x_b is already fed"],
        ),
        (
            edited(d, "source.ssp", |t| {
                t.replace(
                    "source=\"resources/seat.fmu\"",
                    "source=\"resources/chair.fmu\"",
                )
            }),
            vec![
                "component \"seat\" (resources/chair.fmu)",
                "not a file of the archive",
            ],
        ),
        (
            edited(d, "loop.ssp", |t| {
                t.replace(
                    "startConnector=\"v_floor\" endElement=\"seat\" endConnector=\"v_b\"",
                    "startConnector=\"a_floor\" endElement=\"seat\" endConnector=\"v_b\"",
                )
            }),
            vec![
                "loop of direct feedthrough",
                "vehicle.a_floor",
                "seat.v_b",
                "seat.F_total",
                "vehicle.F_seat",
                "refused",
            ],
        ),
        (
            write_ssp(d, "no-ssd.ssp", None, &entries().1),
            vec!["no SystemStructure.ssd"],
        ),
        (
            write_ssp(
                d,
                "evil.ssp",
                Some(&entries().0),
                &[("../evil".into(), b"x".to_vec())],
            ),
            vec!["\"../evil\" would be written outside the extraction folder"],
        ),
    ];
    for (path, wants) in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_optimiser"))
            .arg("--fmu")
            .arg(&path)
            .arg("--out")
            .arg(&out)
            .args(study())
            .output()
            .unwrap();
        let mut w = vec![path.file_name().unwrap().to_str().unwrap()];
        w.extend(wants);
        refused(&o, &w);
    }
    // The archive's caps hold for the FMUs inside it, together: a cap 1000 bytes above the
    // SSP's own entries is met while unpacking a component.
    let (ssd, files) = entries();
    let own: u64 = files.iter().map(|(_, b)| b.len() as u64).sum::<u64>() + ssd.len() as u64;
    let cap = (own + 1000).to_string();
    refused(
        &with(&["--max-unpacked-size", &cap]),
        &["component \"", "the cap on the total unpacked size"],
    );
}
