//! The report: its numbers are the JSON result's, its figures are real images with the
//! expected series, and a report for an FMU with other outputs shows what exists.

mod common;
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

fn run(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args(args)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Rows of the Markdown table under `heading`: the cells of each row.
fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let section = md
        .split(heading)
        .nth(1)
        .unwrap_or_else(|| panic!("no {heading}"));
    section
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().trim_matches('`').to_string())
                .collect()
        })
        .collect()
}

/// A printed number equals `v` to its printed precision.
fn same(cell: &str, v: f64) -> bool {
    let digits = cell
        .split('.')
        .nth(1)
        .map(|d| d.trim_end_matches(" %").len())
        .unwrap_or(0) as i32;
    let printed: f64 = cell
        .trim_end_matches(" %")
        .parse()
        .unwrap_or_else(|_| panic!("{cell:?} is not a number"));
    (printed - v).abs() <= 0.5 * 10f64.powi(-digits) + 1e-12
}

/// The report renders the results it was given: its numbers are the JSON's (the same run's,
/// so this checks the rendering, not the numbers; tests/test_optimiser_reference.py checks the
/// JSON and the report's tables against an independent exact solution).
/// The paper's default run (as README's `scripts/run.sh`), once for both of its checks: its
/// report's numbers are the JSON's, and docs/report/ is its report (the run is the test
/// binary's slowest: two GAs and two 41 × 41 objective maps).
#[test]
fn the_default_run_s_report_is_the_json_s_and_docs_report_is_up_to_date() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    run(&[
        "--fmu",
        common::seat_fmu().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    report_numbers_are_the_json_results(&out);
    docs_report_is_up_to_date_not_a_check_that_its_numbers_are_right(&out);
}

fn report_numbers_are_the_json_results(out: &Path) {
    let md = std::fs::read_to_string(out.join("report/report.md")).unwrap();
    // No weighting in the objective: no comfort section, figure or JSON entry.
    assert!(!md.contains("Comfort") && !md.contains("comfort.png"));
    assert!(!out.join("report/sine-comfort.png").exists());
    assert!(!std::fs::read_to_string(out.join("sine.json"))
        .unwrap()
        .contains("\"comfort\""));
    assert!(
        md.contains("{8c4f1a52-3d6e-4f0b-9a71-2e5b6c7d8e90}")
            && md.contains("seed 1")
            && md.contains("Made by `")
            && md.contains(" --out ")
    );
    for (i, study) in ["sine", "step"].iter().enumerate() {
        let json: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("{study}.json"))).unwrap(),
        )
        .unwrap();
        let part = md.split("## Study `").nth(i + 1).unwrap();
        // Table 6: every segment, passive and optimum, and the paper's numbers beside them.
        let rows = table(part, "### Peak responses");
        let peaks = json["peaks"].as_array().unwrap();
        assert_eq!(rows.len(), peaks.len());
        assert_eq!(rows.len(), 16, "a1..a7, a_se, x1..x7, ssws");
        for (row, p) in rows.iter().zip(peaks) {
            assert_eq!(row[0], p["output"].as_str().unwrap());
            let (pas, opt) = (
                p["passive"].as_f64().unwrap(),
                p["optimum"].as_f64().unwrap(),
            );
            assert!(
                same(&row[2], pas),
                "{study} {}: {} vs {pas}",
                row[0],
                row[2]
            );
            assert!(
                same(&row[3], opt),
                "{study} {}: {} vs {opt}",
                row[0],
                row[3]
            );
            assert!(
                same(&row[4], 100.0 * (pas - opt) / pas),
                "{study} {} reduction {}",
                row[0],
                row[4]
            );
            if let Some(pp) = p["paper_passive"].as_f64() {
                assert!(same(&row[5], pp));
                assert!(same(&row[6], p["paper_ga"].as_f64().unwrap()));
            } else {
                assert_eq!(row[5], "-");
            }
        }
        // The metrics the GA saw equal the traces' peaks (two computations agree).
        let term = |n: usize| json["optimum"]["metrics"][n]["value"].as_f64().unwrap();
        let peak = |name: &str| {
            peaks.iter().find(|p| p["output"] == name).unwrap()["optimum"]
                .as_f64()
                .unwrap()
        };
        assert!((term(0) - peak("a1")).abs() < 1e-12);
        assert!((term(1) - peak("ssws")).abs() < 1e-12);
        assert!((term(2) - peak("a_se")).abs() < 1e-12);
        // Table 4.
        let rows = table(part, "### Seat settings");
        let opt = &json["optimum"]["params"];
        assert_eq!(rows[0][0], "k_se");
        assert!(same(&rows[0][2], opt[0]["value"].as_f64().unwrap()));
        assert!(same(&rows[1][2], opt[1]["value"].as_f64().unwrap()));
        assert!(same(
            &rows[2][2],
            json["optimum"]["objective"].as_f64().unwrap()
        ));
        assert!(same(
            &rows[2][3],
            json["reference"]["objective"].as_f64().unwrap()
        ));
        // Figures: valid images with the expected series.
        for fig in [
            "accelerations",
            "displacements",
            "convergence",
            "objective-map",
        ] {
            let stem = out.join(format!("report/{study}-{fig}"));
            check_png(&stem.with_extension("png"));
            let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            assert!(
                md.contains(&format!("({study}-{fig}.png)")),
                "report.md embeds {study}-{fig}.png"
            );
        }
        let svg =
            std::fs::read_to_string(out.join(format!("report/{study}-accelerations.svg"))).unwrap();
        assert_eq!(
            curves(&svg, "#CD4628"),
            8,
            "passive curve in each of 8 panels"
        );
        assert_eq!(
            curves(&svg, "#1E5FC8"),
            8,
            "optimum curve in each of 8 panels"
        );
        let svg =
            std::fs::read_to_string(out.join(format!("report/{study}-convergence.svg"))).unwrap();
        let n = json["generations"].as_u64().unwrap() as usize + 1;
        assert_eq!(
            curves_with(&svg, "#1E5FC8", n),
            1,
            "best objective, one point per generation"
        );
        let svg =
            std::fs::read_to_string(out.join(format!("report/{study}-objective-map.svg"))).unwrap();
        assert!(
            svg.matches("<rect").count() >= 41 * 41,
            "a 41x41 grid of cells"
        );
    }
}

/// Polylines of `color` with many points: the data curves (legend samples have two).
fn curves(svg: &str, color: &str) -> usize {
    curves_with(svg, color, 100)
}

fn curves_with(svg: &str, color: &str, min_points: usize) -> usize {
    svg.split("<polyline")
        .skip(1)
        .map(|p| p.split("/>").next().unwrap_or(""))
        .filter(|p| p.contains(&format!("stroke=\"{color}\"")))
        .filter(|p| {
            p.split("points=\"")
                .nth(1)
                .map(|pts| pts.split_whitespace().count() >= min_points)
                .unwrap_or(false)
        })
        .count()
}

/// A PNG that decodes, has a sensible size, and is not blank.
fn check_png(path: &Path) {
    check_png_of(path, 800, 500)
}

/// A PNG that decodes, is at least `w`×`h` pixels, and is not blank.
fn check_png_of(path: &Path, w: u32, h: u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(
        info.width >= w && info.height >= h,
        "{}: {}x{}",
        path.display(),
        info.width,
        info.height
    );
    let px = info.color_type.samples() * (info.bit_depth as usize).div_ceil(8);
    let pixels = &buf[..info.buffer_size()];
    let white = pixels
        .chunks(px)
        .filter(|p| p.iter().take(3).all(|&c| c > 250))
        .count();
    let total = pixels.len() / px;
    assert!(white < total * 98 / 100, "{} is blank", path.display());
    let colours: std::collections::HashSet<&[u8]> = pixels.chunks(px).collect();
    assert!(
        colours.len() > 20,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
}

#[test]
fn report_for_an_fmu_with_other_outputs_shows_what_exists() {
    let dir = tempfile::tempdir().unwrap();
    // seat.fmu with a3 and x5 renamed: the report cannot know them.
    let fmu = common::variant(
        dir.path(),
        "renamed.fmu",
        common::edit_xml(|x| {
            x.replace("name=\"a3\"", "name=\"torso_acc\"")
                .replace("name=\"x5\"", "name=\"diaphragm_disp\"")
        }),
        &[],
    );
    let out = dir.path().join("results");
    let report = dir.path().join("report");
    run(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "sine",
        "--generations",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--report-grid",
        "5",
    ]);
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("The FMU has no output a3, x5"), "{md}");
    assert!(!md.contains("### Comfort") && !report.join("sine-comfort.svg").exists());
    let rows = table(&md, "### Peak responses");
    let outputs: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert!(!outputs.contains(&"a3") && !outputs.contains(&"x5") && outputs.contains(&"a1"));
    let svg = std::fs::read_to_string(report.join("sine-accelerations.svg")).unwrap();
    assert_eq!(curves(&svg, "#1E5FC8"), 7, "7 acceleration panels");
    check_png(&report.join("sine-accelerations.png"));
    let json: HashMap<String, serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(out.join("sine.json")).unwrap()).unwrap();
    assert_eq!(json["peaks"].as_array().unwrap().len(), 14);
}

#[test]
fn no_report_unless_asked_for_a_study_of_ones_own() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let fmu = common::seat_fmu();
    run(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "hump",
        "--generations",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!out.join("report").exists());
    run(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "sine",
        "--generations",
        "2",
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!out.join("report").exists());
}

/// docs/report/ (shown in the README, made by scripts/docs.sh) is what the main job makes now.
/// It compares the code with an earlier run of the same code, so it says whether docs/ is up
/// to date, not whether the numbers are right: that is checked against independent
/// computations (tests/test_optimiser_reference.py, tests/test_fmpy.py, the model's tests).
/// Says whether docs/report/ is current, nothing more.
fn docs_report_is_up_to_date_not_a_check_that_its_numbers_are_right(out: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let keep = |md: &str| -> Vec<String> {
        md.lines()
            .filter(|l| {
                !(l.starts_with("Made by") || l.starts_with("FMU:") || l.starts_with("- run:"))
            })
            .map(String::from)
            .collect()
    };
    let fresh = keep(&std::fs::read_to_string(out.join("report/report.md")).unwrap());
    let docs = keep(&std::fs::read_to_string(root.join("docs/report/report.md")).unwrap());
    for (a, b) in fresh.iter().zip(&docs) {
        assert_eq!(
            a, b,
            "docs/report/report.md is out of date: run scripts/docs.sh"
        );
    }
    assert_eq!(
        fresh.len(),
        docs.len(),
        "docs/report/report.md is out of date: run scripts/docs.sh"
    );
    // The README's figures are there, and its numbers are the report's.
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for png in readme
        .split("](docs/report/")
        .skip(1)
        .map(|s| s.split(')').next().unwrap())
    {
        assert!(
            root.join("docs/report").join(png).exists(),
            "README shows docs/report/{png}, which does not exist"
        );
    }
    let table = readme
        .split("### What it finds")
        .nth(1)
        .unwrap()
        .split("\n\n")
        .nth(1)
        .unwrap();
    let report = docs.join("\n");
    for cell in table.lines().skip(2).flat_map(|l| l.split('|').skip(2)) {
        for num in cell
            .split([',', ' ', '*'])
            .filter(|s| s.parse::<f64>().is_ok())
        {
            assert!(
                report.contains(num),
                "README's {num} is not in docs/report/report.md"
            );
        }
    }
}

/// ISO 2631-1 Annex C, written out here afresh: each range (m/s²) and its words.
fn annex_c(a_w: f64) -> String {
    let mut out = vec![];
    if a_w < 0.315 {
        out.push("not uncomfortable");
    }
    for (lo, hi, words) in [
        (0.315, 0.63, "a little uncomfortable"),
        (0.5, 1.0, "fairly uncomfortable"),
        (0.8, 1.6, "uncomfortable"),
        (1.25, 2.5, "very uncomfortable"),
    ] {
        if lo <= a_w && a_w <= hi {
            out.push(words);
        }
    }
    if a_w > 2.0 {
        out.push("extremely uncomfortable");
    }
    out.join(" / ")
}

#[test]
fn a_weighted_objective_reports_its_comfort_against_iso_2631_1() {
    use optimiser::comfort::Weighting;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let report = dir.path().join("report");
    let run = Command::new(env!("CARGO_BIN_EXE_optimiser"))
        .args([
            "--fmu",
            common::seat_fmu().to_str().unwrap(),
            "--excitation",
            "road:class=C,speed=20",
            "--objective",
            "rms(wk(a1))",
            "--window",
            "1..",
            "--stop-time",
            "3",
            "--generations",
            "4",
            "--population",
            "10",
            "--save-histories",
            "--out",
            out.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
            "--report-grid",
            "3",
        ])
        .output()
        .unwrap();
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("road-C.json")).unwrap()).unwrap();
    let comfort = json["comfort"].as_array().unwrap();
    assert_eq!(comfort.len(), 1);
    let c = &comfort[0];
    assert_eq!(c["signal"], "wk(a1)");
    assert_eq!(c["unit"], "m/s2");
    assert!(c.get("unrated").is_none());
    let rms = |which: &str| c[which]["rms"].as_f64().unwrap();
    let ranges = |which: &str| {
        c[which]["ranges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_str().unwrap())
            .collect::<Vec<_>>()
            .join(" / ")
    };

    // Recomputed here from the saved histories: a1 weighted from t = 0 at rest, then a
    // trapezoidal rms over the samples with 1 ≤ t ≤ 3 s.
    let mut csv = csv::Reader::from_path(out.join("road-C-histories.csv")).unwrap();
    let head = csv.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let (tc, pc, oc) = (
        col("time [s]"),
        col("a1 passive [m/s2]"),
        col("a1 optimum [m/s2]"),
    );
    let rows: Vec<Vec<f64>> = csv
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3001);
    let h = 1e-3;
    let weighted_rms = |j: usize| {
        let mut f = Weighting::Wk.discretise(h).unwrap();
        let z: Vec<f64> = rows
            .iter()
            .map(|r| (r[tc], f.push(r[j])))
            .filter(|(t, _)| *t >= 1.0 - 1e-9 && *t <= 3.0 + 1e-9)
            .map(|(_, y)| y * y)
            .collect();
        assert_eq!(z.len(), 2001);
        ((z.iter().sum::<f64>() - 0.5 * (z[0] + z[z.len() - 1])) / (z.len() - 1) as f64).sqrt()
    };
    let (pas, opt) = (weighted_rms(pc), weighted_rms(oc));
    assert!(
        (rms("passive") - pas).abs() <= 1e-9 * pas,
        "{} vs {pas}",
        rms("passive")
    );
    assert!(
        (rms("optimum") - opt).abs() <= 1e-9 * opt,
        "{} vs {opt}",
        rms("optimum")
    );
    assert!(pas > 0.05 && opt > 0.05 && opt < pas, "{pas} {opt}");
    assert_eq!(ranges("passive"), annex_c(pas));
    assert_eq!(ranges("optimum"), annex_c(opt));
    // Two computations: the streaming metric of the GA, the analysis of the traced history.
    let metric = |which: &str| {
        let m = &json[which]["metrics"][0];
        assert_eq!(m["name"], "rms(wk(a1))");
        m["value"].as_f64().unwrap()
    };
    assert!((metric("optimum") - rms("optimum")).abs() <= 1e-12 * opt);
    assert!((metric("passive") - rms("passive")).abs() <= 1e-12 * pas);

    // The report's section: the JSON's numbers and ranges.
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("over the study's window, 1 to 3 s"), "{md}");
    let rows = table(&md, "### Comfort (ISO 2631-1 Annex C)");
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r[0], "wk(a1)");
    assert_eq!(r[2], "m/s²");
    assert!(same(&r[3], pas), "{} vs {pas}", r[3]);
    assert_eq!(r[4], annex_c(pas));
    assert!(same(&r[5], opt), "{} vs {opt}", r[5]);
    assert_eq!(r[6], annex_c(opt));
    assert!(same(&r[7], 100.0 * (pas - opt) / pas), "{}", r[7]);
    // The console says it briefly.
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("comfort: weighted rms over 1 to 3 s, against ISO 2631-1 Annex C:"),
        "{stdout}"
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("wk(a1)"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.contains(&format!("{pas:.5} m/s²: {}", annex_c(pas))),
        "{line}"
    );

    // The figure: a1 as it is and weighted, passive and optimum, embedded in the report.
    assert!(md.contains("(road-C-comfort.png)"));
    check_png_of(&report.join("road-C-comfort.png"), 800, 300);
    let svg = std::fs::read_to_string(report.join("road-C-comfort.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(curves(&svg, "#CD4628"), 2, "passive: a1 and wk(a1)");
    assert_eq!(curves(&svg, "#1E5FC8"), 2, "optimum: a1 and wk(a1)");
    assert!(svg.contains("a1 (m/s²)") && svg.contains("wk(a1) (m/s²)"));
    // 0 to 1 s, before the window, shaded in each panel (the window runs to the end).
    let shaded = svg
        .split("<rect")
        .skip(1)
        .filter(|r| r.contains("fill=\"#E8E8E8\""))
        .filter(|r| {
            let height = r
                .split("height=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            height.parse::<f64>().unwrap() > 100.0
        })
        .count();
    assert_eq!(shaded, 2);
}

/// The data report.html embeds (its `report-data` script), parsed.
fn html_data(html: &str) -> serde_json::Value {
    let start = html
        .find("<script id=\"report-data\" type=\"application/json\">")
        .expect("report.html embeds its data");
    let rest = &html[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(&body.replace("<\\/", "</")).unwrap()
}

/// A history as report.html stores it, decoded (quantised steps, integer second
/// differences).
fn decoded(v: &serde_json::Value) -> Vec<f64> {
    let s = v["s"].as_f64().unwrap();
    let (mut acc, mut slope) = (0i64, 0i64);
    v["d"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            slope += d.as_i64().unwrap();
            acc += slope;
            acc as f64 * s
        })
        .collect()
}

fn value(list: &serde_json::Value, name: &str) -> Option<f64> {
    list.as_array()?
        .iter()
        .find(|n| n["name"] == name)
        .and_then(|n| n["value"].as_f64())
}

/// report.md's and report.html's numbers for study `name` are the JSON's: the metrics,
/// passive and optimum; every peak; each constraint's value and margin at every point; the
/// front's extent; and report.html's histories peak at the JSON's peaks.
fn report_is_the_json(out: &Path, report: &Path, name: &str) {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(format!("{name}.json"))).unwrap())
            .unwrap();
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("[report.html](report.html)"));
    let part = md
        .split(&format!("## Study `{name}`"))
        .nth(1)
        .unwrap_or_else(|| panic!("no study {name} in {md}"));
    let part = part.split("\n## Study").next().unwrap();
    let window = &json["study"]["window"];
    assert!(
        part.contains(&format!(
            "metrics over {} to {} s",
            window["from"].as_f64().unwrap(),
            window["to"].as_f64().unwrap()
        )),
        "{part}"
    );
    for (i, o) in std::iter::once(&json["study"]["objective"])
        .chain(
            json["study"]["further_objectives"]
                .as_array()
                .into_iter()
                .flatten(),
        )
        .enumerate()
    {
        assert!(
            part.contains(&format!("`{}`", o.as_str().unwrap())),
            "objective {i}"
        );
    }
    let pareto = json["study"].get("nsga2").is_some();
    assert_eq!(part.contains("- NSGA-II: population"), pareto);
    assert_eq!(part.contains("- GA: population"), !pareto);
    // Metrics, passive and optimum.
    let rows = table(part, "### Objective");
    let metrics = json["optimum"]["metrics"].as_array().unwrap();
    assert_eq!(rows.len(), metrics.len());
    for (row, m) in rows.iter().zip(metrics) {
        let n = m["name"].as_str().unwrap();
        assert_eq!(row[0], n);
        assert!(same(&row[2], m["value"].as_f64().unwrap()), "{n}: {row:?}");
        let p = value(&json["passive"]["metrics"], n).unwrap();
        assert!(same(&row[1], p), "{n} passive: {row:?}");
    }
    // Peaks.
    let peaks = json["peaks"].as_array().unwrap();
    let rows = table(part, "### Peak responses");
    assert_eq!(rows.len(), peaks.len());
    for (row, p) in rows.iter().zip(peaks) {
        assert_eq!(row[0], p["output"].as_str().unwrap());
        assert!(same(&row[3], p["passive"].as_f64().unwrap()), "{row:?}");
        assert!(same(&row[4], p["optimum"].as_f64().unwrap()), "{row:?}");
    }
    // Constraints: value and margin at the optimum, passive (and reference).
    let constraints = json["study"]["constraints"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    if !constraints.is_empty() {
        let rows = table(part, "### Constraints");
        let points: Vec<&serde_json::Value> = ["optimum", "passive", "reference"]
            .iter()
            .filter_map(|k| json.get(*k))
            .collect();
        for (i, row) in rows.iter().take(constraints.len()).enumerate() {
            for (k, p) in points.iter().enumerate() {
                let c = &p["constraints"][i];
                assert!(
                    same(&row[1 + 2 * k], c["value"].as_f64().unwrap()),
                    "{row:?}"
                );
                assert!(
                    same(&row[2 + 2 * k], c["margin"].as_f64().unwrap()),
                    "{row:?}"
                );
            }
        }
        let feasible = &rows[constraints.len()];
        for (k, p) in points.iter().enumerate() {
            assert_eq!(
                feasible[1 + 2 * k].starts_with("yes"),
                p["feasible"] == true
            );
        }
    }
    // The front's extent.
    let front = json["front"].as_array().cloned().unwrap_or_default();
    if pareto {
        let rows = table(part, "### Pareto front");
        for (k, row) in rows.iter().enumerate() {
            let v: Vec<f64> = front
                .iter()
                .map(|p| p["objectives"][k]["value"].as_f64().unwrap())
                .collect();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!(same(&row[1], lo) && same(&row[2], hi), "{row:?}");
        }
    }
    // report.html: the same text, and histories that peak at the JSON's peaks.
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(!html.contains("<script src") && !html.contains("<link "));
    let data = html_data(&html);
    let study = data["studies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap();
    let h = &study["histories"];
    for (j, p) in peaks.iter().enumerate() {
        assert_eq!(h["names"][j], p["output"]);
        for (col, key) in [("passive", "passive"), ("optimum", "optimum")] {
            let y = decoded(&h[col][j]);
            let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let want = p[key].as_f64().unwrap();
            assert!(
                (peak - want).abs() <= 1e-12 * want,
                "{} {col}: {peak} vs {want}",
                p["output"]
            );
        }
    }
    if pareto {
        let points = study["front"]["points"].as_array().unwrap();
        assert_eq!(points.len(), front.len());
        for (a, b) in points.iter().zip(&front) {
            for (x, y) in a["params"]
                .as_array()
                .unwrap()
                .iter()
                .zip(b["params"].as_array().unwrap())
            {
                assert_eq!(x.as_f64(), y["value"].as_f64());
            }
        }
        // The front designs' histories peak at their scored peak(ssws).
        let tr = &study["front"]["traced"];
        let j = tr["names"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n.as_str().unwrap().ends_with("ssws"))
            .unwrap();
        for (d, cols) in tr["designs"]
            .as_array()
            .unwrap()
            .iter()
            .zip(tr["columns"].as_array().unwrap())
        {
            let p = &front[d.as_u64().unwrap() as usize];
            let y = decoded(&cols[j]);
            let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let want = p["metrics"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| {
                    m["name"].as_str().unwrap().starts_with("peak(")
                        && m["name"].as_str().unwrap().ends_with("ssws)")
                })
                .unwrap()["value"]
                .as_f64()
                .unwrap();
            assert!(
                (peak - want).abs() <= 1e-9 * want,
                "design {d}: {peak} vs {want}"
            );
        }
    }
}

fn study_with_report(args: &[&str]) -> (tempfile::TempDir, std::path::PathBuf, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let report = dir.path().join("report");
    let mut all: Vec<&str> = args.to_vec();
    let (o, r) = (
        out.to_str().unwrap().to_string(),
        report.to_str().unwrap().to_string(),
    );
    all.extend(["--out", &o, "--report", &r, "--no-progress"]);
    run(&all);
    (dir, out, report)
}

#[test]
fn a_constrained_study_s_report_gives_the_json_s_numbers() {
    let fmu = common::seat_fmu();
    let (_d, out, report) = study_with_report(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "hump",
        "--objective",
        "rms(wk(a1))",
        "--constraint",
        "peak(ssws) <= 0.006",
        "--window",
        "0.2..",
        "--stop-time",
        "1.5",
        "--population",
        "8",
        "--generations",
        "3",
        "--report-grid",
        "3",
    ]);
    report_is_the_json(&out, &report, "hump");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    // The passive seat breaks the travel limit: marked so in the tables and figures.
    assert!(md.contains("passive (infeasible)"), "{md}");
    let svg = std::fs::read_to_string(report.join("hump-objective-map.svg")).unwrap();
    assert!(svg.contains("(infeasible)"));
}

#[test]
fn an_nsga2_study_s_report_gives_the_json_s_numbers() {
    let fmu = common::seat_fmu();
    let (_d, out, report) = study_with_report(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "hump",
        "--objective",
        "rms(wk(a1))",
        "--objective",
        "peak(ssws)",
        "--constraint",
        "peak(ssws) <= 0.03",
        "--stop-time",
        "1",
        "--population",
        "8",
        "--generations",
        "3",
        "--report-grid",
        "3",
    ]);
    report_is_the_json(&out, &report, "hump");
    let svg = std::fs::read_to_string(report.join("hump-front.svg")).unwrap();
    assert!(svg.contains("rms(wk(a1)) (m/s²)") && svg.contains("peak(ssws) (m)"));
}

#[test]
fn a_system_study_s_report_gives_the_json_s_numbers() {
    let ssp = common::system_ssp();
    let (_d, out, report) = study_with_report(&[
        "--fmu",
        ssp.to_str().unwrap(),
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
        "1",
        "--population",
        "6",
        "--generations",
        "2",
        "--report-grid",
        "2",
    ]);
    report_is_the_json(&out, &report, "none");
}

/// Pixels of exactly `rgb` in a decoded PNG, as (x, y).
fn pixels_of(path: &Path, rgb: [u8; 3]) -> (Vec<(i64, i64)>, u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = info.color_type.samples();
    let w = info.width as usize;
    let out = buf[..info.buffer_size()]
        .chunks(px)
        .enumerate()
        .filter(|(_, p)| p[..3] == rgb)
        .map(|(i, _)| ((i % w) as i64, (i / w) as i64))
        .collect();
    (out, info.height)
}

/// Each polyline of `color` in an SVG: its points' bounding box (x0, y0, x1, y1), and its
/// point count.
fn polylines(svg: &str, color: &str) -> Vec<((f64, f64, f64, f64), usize)> {
    svg.split("<polyline")
        .skip(1)
        .map(|p| p.split("/>").next().unwrap_or(""))
        .filter(|p| p.contains(&format!("stroke=\"{color}\"")))
        .filter_map(|p| {
            let pts: Vec<(f64, f64)> = p
                .split("points=\"")
                .nth(1)?
                .split('"')
                .next()?
                .split_whitespace()
                .filter_map(|xy| {
                    let (x, y) = xy.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect();
            let b = pts.iter().fold(
                (
                    f64::INFINITY,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NEG_INFINITY,
                ),
                |b, &(x, y)| (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y)),
            );
            Some((b, pts.len()))
        })
        .collect()
}

/// A long, rough history (a 6 s class D road at 1 ms, the passive seat's a_se jumping by tens
/// of m/s² a step) drawn as PNG and SVG: every PNG pixel of a trace's colour lies where the
/// SVG puts that colour's lines, and each panel's trace spans the same pixels in both. The
/// bitmap backend's wide lines overshot at the envelope's hairpins, far past the axes.
#[test]
fn png_and_svg_histories_agree_and_no_trace_leaves_its_axes() {
    let fmu = common::seat_fmu();
    let (_d, _out, report) = study_with_report(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "--excitation",
        "road:class=D,speed=25",
        "--objective",
        "rms(wk(a1))",
        "--stop-time",
        "6",
        "--population",
        "6",
        "--generations",
        "1",
        "--report-grid",
        "2",
    ]);
    let stem = report.join("road-D-outputs-m-s2");
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    for (hex, rgb) in [("#CD4628", [205, 70, 40]), ("#1E5FC8", [30, 95, 200])] {
        let lines = polylines(&svg, hex);
        let data: Vec<_> = lines.iter().filter(|l| l.1 >= 100).collect();
        assert_eq!(data.len(), 8, "{hex}: a curve in each of the 8 panels");
        let (px, _) = pixels_of(&stem.with_extension("png"), rgb);
        assert!(px.len() > 1000);
        let near = |(x, y): (i64, i64), b: &(f64, f64, f64, f64), d: f64| {
            x as f64 >= b.0 - d && x as f64 <= b.2 + d && y as f64 >= b.1 - d && y as f64 <= b.3 + d
        };
        let stray: Vec<_> = px
            .iter()
            .filter(|p| !lines.iter().any(|l| near(**p, &l.0, 2.0)))
            .take(5)
            .collect();
        assert!(
            stray.is_empty(),
            "{hex}: PNG pixels where the SVG draws nothing: {stray:?}"
        );
        for (b, _) in data {
            let mine: Vec<_> = px.iter().filter(|p| near(**p, b, 2.0)).collect();
            let (x0, x1) = mine
                .iter()
                .fold((i64::MAX, i64::MIN), |m, p| (m.0.min(p.0), m.1.max(p.0)));
            let (y0, y1) = mine
                .iter()
                .fold((i64::MAX, i64::MIN), |m, p| (m.0.min(p.1), m.1.max(p.1)));
            for (png, svg) in [(x0, b.0), (y0, b.1), (x1, b.2), (y1, b.3)] {
                assert!(
                    (png as f64 - svg).abs() <= 2.0,
                    "{hex}: PNG {:?} against SVG {b:?}",
                    (x0, y0, x1, y1)
                );
            }
        }
    }
}
