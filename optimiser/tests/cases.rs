//! Load cases and measured data end to end: a case's metric is the same simulation as a study
//! of that case's settings, bit for bit; bad cases and data files are refused with exit 2 and
//! a message naming the file and line.

mod common;

use common::optimiser;
use std::path::Path;
use std::process::Output;

fn fails(out: &Output, words: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for w in words {
        assert!(err.contains(w), "expected {w:?} in: {err}");
    }
}

fn evaluation(dir: &Path, name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(format!("{name}-evaluation.json"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Each metric of the first design by label.
fn metrics(json: &serde_json::Value) -> Vec<(String, f64)> {
    json["designs"][0]["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            (
                m["name"].as_str().unwrap().to_string(),
                m["value"].as_f64().unwrap(),
            )
        })
        .collect()
}

const LIGHT: &str =
    "light: set m1=4.44, m2=5.552, m3=26.664, m4=1.1112, m5=0.37032, m6=4.816, m7=22.16";
const HEAVY: &str = "heavy: set m1=7.215, m2=9.022, m3=43.329, m4=1.8057, m5=0.60177, m6=7.826, \
                     m7=36.01; excitation hump:a=0.03; stop_time 0.8";

#[test]
fn a_cases_metrics_are_those_of_a_study_of_its_settings_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let base = |extra: &[&str]| {
        let floor = ["--excitation", "sine", "--stop-time", "0.5"];
        let own = extra.contains(&"--excitation");
        let mut a = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
            "--evaluate",
            "k_se=21000,c_se=700",
        ];
        if !own {
            a.extend(floor);
        }
        a.extend(extra);
        optimiser(&a)
    };
    let r = base(&[
        "--case",
        LIGHT,
        "--case",
        HEAVY,
        "--objective",
        "max_case(rms(wk(a1))) + 0.1*peak(ssws)@heavy",
        "--constraint",
        "peak(sag) <= 0.04",
        "--name",
        "drivers",
    ]);
    common::ok(&r);
    let cases = evaluation(&out, "drivers");
    let m = metrics(&cases);
    let labels: Vec<&str> = m.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(
        labels,
        [
            "rms(wk(a1))@light",
            "peak(sag)@light",
            "rms(wk(a1))@heavy",
            "peak(ssws)@heavy",
            "peak(sag)@heavy"
        ]
    );
    // The same designs as single studies of each case's settings.
    let single = |name: &str, extra: &[&str]| {
        let mut a = vec![
            "--objective",
            "rms(wk(a1)) + peak(ssws)",
            "--constraint",
            "peak(sag) <= 0.04",
            "--name",
            name,
        ];
        a.extend(extra);
        let r = base(&a);
        common::ok(&r);
        metrics(&evaluation(&out, name))
    };
    let sets = |c: &str| -> Vec<String> {
        c.split_once("set ")
            .unwrap()
            .1
            .split(';')
            .next()
            .unwrap()
            .split(',')
            .map(|s| s.trim().to_string())
            .collect()
    };
    let mut light_args = vec![];
    for s in sets(LIGHT) {
        light_args.push("--set".to_string());
        light_args.push(s);
    }
    let light_args: Vec<&str> = light_args.iter().map(String::as_str).collect();
    let light = single("light", &light_args);
    let mut heavy_args: Vec<String> = vec![];
    for s in sets(HEAVY) {
        heavy_args.push("--set".into());
        heavy_args.push(s);
    }
    heavy_args.extend(["--excitation", "hump:a=0.03", "--stop-time", "0.8"].map(String::from));
    let heavy_args: Vec<&str> = heavy_args.iter().map(String::as_str).collect();
    let heavy = single("heavy", &heavy_args);
    let get = |v: &[(String, f64)], l: &str| v.iter().find(|(n, _)| n == l).unwrap().1;
    for (label, want) in [
        ("rms(wk(a1))@light", get(&light, "rms(wk(a1))")),
        ("peak(sag)@light", get(&light, "peak(sag)")),
        ("rms(wk(a1))@heavy", get(&heavy, "rms(wk(a1))")),
        ("peak(ssws)@heavy", get(&heavy, "peak(ssws)")),
        ("peak(sag)@heavy", get(&heavy, "peak(sag)")),
    ] {
        assert_eq!(get(&m, label).to_bits(), want.to_bits(), "{label}");
    }
    // The objective is the aggregate written out by hand.
    let d = &cases["designs"][0];
    let want = get(&light, "rms(wk(a1))").max(get(&heavy, "rms(wk(a1))"))
        + 0.1 * get(&heavy, "peak(ssws)");
    assert_eq!(d["objective"].as_f64().unwrap(), want);
    // The constraint without a case holds in every case: one per case, each its margin.
    let cons = d["constraints"].as_array().unwrap();
    assert_eq!(cons.len(), 2, "{d}");
    assert_eq!(cons[0]["constraint"], "peak(sag)@light <= 0.04");
    assert_eq!(cons[1]["constraint"], "peak(sag)@heavy <= 0.04");
    let sag_heavy = get(&heavy, "peak(sag)");
    // sag = m_susp g / k_se, the masses the heavy driver's.
    let m_susp = 15.0 + 7.215 + 9.022 + 43.329 + 1.8057 + 0.60177 + 7.826 + 36.01;
    assert!(
        (sag_heavy - m_susp * 9.80665 / 21000.0).abs() < 1e-12,
        "{sag_heavy}"
    );
    assert!((cons[1]["margin"].as_f64().unwrap() - (0.04 - sag_heavy)).abs() < 1e-15);
}

#[test]
fn bad_cases_and_data_are_refused_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        let own = extra.contains(&"--excitation");
        let mut a = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--stop-time",
            "0.5",
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
            "--evaluate",
            "k_se=21000,c_se=700",
        ];
        if !own {
            a.extend(["--excitation", "sine"]);
        }
        a.extend(extra);
        optimiser(&a)
    };
    fails(
        &run(&[
            "--case",
            LIGHT,
            "--case",
            HEAVY,
            "--objective",
            "rms(a1)@median",
        ]),
        &["the study has no case \"median\": its cases are light, heavy"],
    );
    fails(
        &run(&["--case", LIGHT, "--case", HEAVY, "--objective", "rms(a1)"]),
        &["rms(a1) names no load case, and the study has cases light, heavy"],
    );
    fails(
        &run(&[
            "--case",
            "light: set m99=3",
            "--objective",
            "max_case(rms(a1))",
        ]),
        &["case light: --set m99=3"],
    );
    fails(
        &run(&["--case", "light: sett m1=3"]),
        &["a case has no key \"sett\""],
    );
    let study = dir.path().join("s.toml");
    std::fs::write(
        &study,
        "objective = \"max_case(rms(a1))\"\n\n[[case]]\nname = \"light\"\nsett = { m1 = 3 }\n",
    )
    .unwrap();
    fails(
        &run(&["--study", study.to_str().unwrap()]),
        &["s.toml", "line 5", "unknown field `sett`"],
    );
    let csv = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    for (text, words) in [
        (
            "time,a1\n0,1\n0.5,2\n0.5,3\n",
            "line 4: time 0.5 does not increase",
        ),
        (
            "time,a1\n0,1\n0.25,nan\n0.5,3\n",
            "line 3: a1 = \"nan\" is not a finite number",
        ),
        (
            "time,a1,a1\n0,1,1\n0.5,2,2\n",
            "line 1: the column \"a1\" is named twice",
        ),
    ] {
        let p = csv("m.csv", text);
        fails(
            &run(&["--data", &p, "--objective", "rms(a1 - data.a1)"]),
            &[&format!("data {p}: {words}")],
        );
    }
    let p = csv("m.csv", "time,a2\n0,1\n0.5,2\n");
    fails(
        &run(&["--data", &p, "--objective", "rms(a1 - data.a1)"]),
        &[&format!(
            "data {p} (header at line 1) has no column \"a1\": it has a2"
        )],
    );
    let p = csv("m.csv", "time,a1\n0,1\n0.25,2\n");
    fails(
        &run(&["--data", &p, "--objective", "rms(a1 - data.a1)"]),
        &[&format!(
            "data {p} covers 0..0.25 s, but the metric needs 0..0.5 s"
        )],
    );
    // A floor: a column named twice, a derived velocity that overflows, a time of 1e-300.
    for (text, words) in [
        (
            "time,x_b,x_b\n0,0,0\n0.5,0,0\n",
            "line 1: the column \"x_b\" is named twice",
        ),
        (
            "time,x_b\n0,1e308\n0.25,-1e308\n0.5,0\n",
            "line 2: the derivative of x_b",
        ),
        (
            "time,x_b\n0,0\n1e-300,0\n1e-300,1\n0.5,0\n",
            "line 4: time 1e-300 does not increase (after 1e-300)",
        ),
    ] {
        let p = csv("floor.csv", text);
        fails(&run(&["--excitation", &format!("csv:{p}")]), &[words]);
    }
    // Units that clash and a column never used: warnings, and the study runs.
    let p = csv("w.csv", "time,a1 [m],q\n0,1,0\n0.5,2,0\n");
    let r = run(&["--data", &p, "--objective", "rms(a1 - data.a1)"]);
    common::ok(&r);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("data.a1 is in m but a1 is in m/s2"), "{err}");
    assert!(err.contains("its column \"q\" is never used"), "{err}");
}

/// The worst case over two drivers on two floors, by the GA and by brute force: a 21 x 21
/// grid over the bounds, then 11 x 11 around its best feasible point, each design's worst
/// case taken here from its two per-case metrics.
#[test]
fn a_worst_case_optimum_is_a_brute_force_grids_within_half_a_percent() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let (klo, khi, clo, chi) = (5000.0, 100000.0, 50.0, 2000.0);
    let common_args = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "--fmu",
            fmu.to_str().unwrap(),
            "--excitation",
            "sine",
            "--stop-time",
            "1",
            "--case",
            "a: set m1=4.44, m7=22.16",
            "--case",
            "b: set m1=7.215, m7=36.01; excitation sine:v=4",
            "--objective",
            "max_case(rms(wk(a1)))",
            "--constraint",
            "peak(ssws) <= 0.025",
            "--param",
            &format!("k_se={klo}..{khi}"),
            "--param",
            &format!("c_se={clo}..{chi}"),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
            "--no-progress",
        ]
        .map(String::from)
        .to_vec();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let r = optimiser(&a);
        common::ok(&r);
    };
    run(common_args(&[
        "--population",
        "40",
        "--generations",
        "40",
        "--name",
        "ga",
    ]));
    let ga: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ga.json")).unwrap()).unwrap();
    let ga_objective = ga["optimum"]["objective"].as_f64().unwrap();
    // Brute force: the worst case and feasibility of each design from its metrics.
    let scan = |ks: Vec<f64>, cs: Vec<f64>, name: &str| -> (f64, f64, f64) {
        let mut extra = vec![];
        for &k in &ks {
            for &c in &cs {
                extra.push("--evaluate".to_string());
                extra.push(format!("k_se={k},c_se={c}"));
            }
        }
        extra.extend(["--name".to_string(), name.to_string()]);
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        run(common_args(&extra));
        let json = evaluation(&out, name);
        let mut best = (f64::INFINITY, 0.0, 0.0);
        for d in json["designs"].as_array().unwrap() {
            let m = |l: &str| {
                d["metrics"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|m| m["name"] == l)
                    .unwrap()["value"]
                    .as_f64()
                    .unwrap()
            };
            let feasible = m("peak(ssws)@a") <= 0.025 && m("peak(ssws)@b") <= 0.025;
            let worst = m("rms(wk(a1))@a").max(m("rms(wk(a1))@b"));
            if feasible && worst < best.0 {
                let p = d["params"].as_array().unwrap();
                best = (
                    worst,
                    p[0]["value"].as_f64().unwrap(),
                    p[1]["value"].as_f64().unwrap(),
                );
            }
        }
        best
    };
    let axis = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let (_, k0, c0) = scan(axis(klo, khi, 21), axis(clo, chi, 21), "coarse");
    let (dk, dc) = ((khi - klo) / 20.0, (chi - clo) / 20.0);
    let (grid, k, c) = scan(
        axis((k0 - dk).max(klo), (k0 + dk).min(khi), 11),
        axis((c0 - dc).max(clo), (c0 + dc).min(chi), 11),
        "fine",
    );
    assert!(grid.is_finite(), "no feasible grid point");
    assert!(
        (ga_objective - grid).abs() <= 0.005 * grid,
        "GA {ga_objective} vs grid {grid} at k_se = {k}, c_se = {c}"
    );
}

/// A system's cases: heavier and lighter drivers in vehicle-seat.ssp with the vehicle's
/// static load following from the seat's masses (a held value written as an expression of
/// them). On a flat road (road_external = 1, no road input) nothing then moves at all; with
/// the masses changed and the static load left as it was, the vehicle sinks.
#[test]
fn a_systems_static_load_follows_the_drivers_masses_in_each_case() {
    let dir = tempfile::tempdir().unwrap();
    let ssp = common::system_ssp();
    let out = dir.path().join("out");
    let scaled = |s: f64| -> String {
        (1..=7)
            .map(|i| format!("seat.m{i}={s}*seat.m{i}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let load = "vehicle.F_static=-9.80665*(seat.m_se + seat.m1 + seat.m2 + seat.m3 + seat.m4 \
                + seat.m5 + seat.m6 + seat.m7)";
    let light = format!("light: set {}, {load}", scaled(0.75));
    let heavy = format!("heavy: set {}, {load}", scaled(1.3));
    let unbalanced = format!("unbalanced: set {}", scaled(1.3));
    let r = optimiser(&[
        "--fmu",
        ssp.to_str().unwrap(),
        "--excitation",
        "none",
        "--stop-time",
        "1",
        "--set",
        "vehicle.road_external=1",
        "--param",
        "seat.k_se=5000..300000",
        "--param",
        "seat.c_se=50..1000",
        "--case",
        &light,
        "--case",
        &heavy,
        "--case",
        &unbalanced,
        "--objective",
        "max_case(peak(vehicle.x_floor) + peak(seat.a1))",
        "--evaluate",
        "seat.k_se=30000,seat.c_se=400",
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ]);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    let m = metrics(&evaluation(&out, "none"));
    let get = |l: &str| m.iter().find(|(n, _)| n == l).unwrap().1;
    for case in ["light", "heavy"] {
        for what in ["peak(vehicle.x_floor)", "peak(seat.a1)"] {
            let v = get(&format!("{what}@{case}"));
            assert!(v.abs() < 1e-12, "{what}@{case} = {v}");
        }
    }
    // 30 % more body mass than the vehicle was told about: 0.3 · 81.39 kg · g more on it.
    assert!(get("peak(vehicle.x_floor)@unbalanced") > 1e-4, "{m:?}");
}

/// `simulations` in the JSON counts co-simulations, designs × cases: a three-case study whose
/// objective reads only its first case (the study's own setting, so the GA takes the same
/// path bit for bit) simulates three times what the one-case study does. Its console prints
/// the comfort of every case, one row each, as the study's metrics give them.
#[test]
fn a_three_case_study_counts_designs_times_cases_and_prints_every_case_s_comfort() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--excitation",
            "sine",
            "--stop-time",
            "0.4",
            "--param",
            "k_se=5000..60000",
            "--param",
            "c_se=100..1500",
            "--population",
            "6",
            "--generations",
            "3",
            "--threads",
            "2",
            "--no-progress",
        ];
        a.extend(extra);
        let r = optimiser(&a);
        common::ok(&r);
        r
    };
    run(&["--objective", "rms(wk(a1))", "--name", "one"]);
    let three = run(&[
        "--case",
        "a",
        "--case",
        "b: set m1=7.215, m7=36.01",
        "--case",
        "c: excitation hump:a=0.03",
        "--objective",
        "rms(wk(a1))@a + 0*rms(wk(a1))@b + 0*rms(wk(a1))@c",
        "--name",
        "three",
    ]);
    let json = |name: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let (one, three_json) = (json("one"), json("three"));
    assert_eq!(
        one["optimum"]["objective"],
        three_json["optimum"]["objective"]
    );
    let (n1, n3) = (
        one["simulations"].as_u64().unwrap(),
        three_json["simulations"].as_u64().unwrap(),
    );
    assert!(n1 >= 6, "{n1}");
    assert_eq!(n3, 3 * n1, "three cases: {n3} simulations, one case: {n1}");
    let stdout = String::from_utf8_lossy(&three.stdout);
    assert!(
        stdout.contains(&format!(
            "{n1} designs simulated in 3 load cases each ({n3} simulations)"
        )),
        "{stdout}"
    );
    // One comfort row per case, each with the passive design's and the optimum's weighted
    // rms as the study's metrics computed them.
    let metric = |point: &str, label: &str| -> f64 {
        three_json[point]["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == label)
            .unwrap_or_else(|| panic!("{point}: no {label}"))["value"]
            .as_f64()
            .unwrap()
    };
    let comfort = stdout
        .split("\ncomfort:")
        .nth(1)
        .unwrap_or_else(|| panic!("no comfort section:\n{stdout}"));
    for case in ["a", "b", "c"] {
        let row = comfort
            .lines()
            .find(|l| l.split_whitespace().take(2).eq(["wk(a1)", case]))
            .unwrap_or_else(|| panic!("no row for case {case}:\n{comfort}"));
        for point in ["passive", "optimum"] {
            let want = format!("{:.5}", metric(point, &format!("rms(wk(a1))@{case}")));
            assert!(row.contains(&want), "case {case}, {point} {want}: {row}");
        }
    }
    // The JSON gives every case's comfort too, named by its case.
    let cases: Vec<&str> = three_json["comfort"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["case"].as_str().unwrap())
        .collect();
    assert_eq!(cases, ["a", "b", "c"]);
}
