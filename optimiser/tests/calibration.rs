//! Calibration as a study: a synthetic measurement of the head acceleration, made here with
//! body values that are not Table 1's and 2 % seeded noise, and the GA fitting k1, c1 and k8
//! to it with `rms(a1 - data.a1)` recovers each within 1 %; a fit study's report shows the
//! measurement against the fitted signal and the residual, as computed here from the CSV files.

mod common;

use common::optimiser;
use optimiser::ga::rng::Rng;

/// The values the measurement is made with (Table 1: k1 = 53640, c1 = 3651, k8 = 25500).
const TRUE: [(&str, f64); 3] = [("k1", 61234.0), ("c1", 1850.0), ("k8", 27750.0)];

/// A GA of 40 × 40 and its refinement on a 3 s road: the slowest test of the crate (about 40 s
/// of a loaded two-core machine), run only with `SEAT_SLOW_TESTS=1` (docs/testing.md). Without
/// it, the fit report's test below still checks the fit objective against the residual
/// computed here from the CSV files.
#[test]
fn the_ga_recovers_the_parameters_of_a_noisy_measurement_within_one_percent() {
    if std::env::var_os("SEAT_SLOW_TESTS").is_none() {
        eprintln!("skipped: set SEAT_SLOW_TESTS=1 to run the 40 × 40 calibration");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let floor = [
        "--excitation",
        "road:class=C,speed=20,seed=3",
        "--stop-time",
        "3",
        "--threads",
        "2",
        "--no-progress",
    ];
    let params = [
        "--param",
        "k1=40000..90000",
        "--param",
        "c1=800..4000",
        "--param",
        "k8=15000..40000",
    ];
    // The measurement: the simulated a1 at the true values, with Gaussian noise of 2 % of
    // its rms (Box-Muller on the GA's own seeded uniform numbers).
    let design: Vec<String> = TRUE.iter().map(|(n, v)| format!("{n}={v}")).collect();
    let design = design.join(",");
    let mut args = vec![
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(floor);
    args.extend(params);
    args.extend([
        "--objective",
        "rms(a1)",
        "--evaluate",
        &design,
        "--save-histories",
        "--name",
        "truth",
    ]);
    common::ok(&optimiser(&args));
    let text = std::fs::read_to_string(out.join("truth-histories.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let head = rdr.headers().unwrap().clone();
    let col = head.iter().position(|h| h == "a1 design 1 [m/s2]").unwrap();
    let rows: Vec<(f64, f64)> = rdr
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].parse().unwrap(), r[col].parse().unwrap())
        })
        .collect();
    let rms = (rows.iter().map(|(_, a)| a * a).sum::<f64>() / rows.len() as f64).sqrt();
    let mut rng = Rng::seeded(20261221);
    let mut meas = String::from("time,a1 [m/s2]\n");
    for (t, a) in &rows {
        let (u1, u2) = (1.0 - rng.unit(), rng.unit());
        let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
        meas += &format!("{t},{}\n", a + 0.02 * rms * z);
    }
    let data = dir.path().join("meas.csv");
    std::fs::write(&data, meas).unwrap();
    // The fit.
    let mut args = vec![
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(floor);
    args.extend(params);
    args.extend([
        "--data",
        data.to_str().unwrap(),
        "--objective",
        "rms(a1 - data.a1)/rms(data.a1)",
        "--population",
        "40",
        "--generations",
        "40",
        "--name",
        "fit",
        "--refine",
    ]);
    let r = optimiser(&args);
    common::ok(&r);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let found = json["optimum"]["params"].as_array().unwrap();
    for ((name, want), got) in TRUE.iter().zip(found) {
        assert_eq!(got["name"], *name);
        let got = got["value"].as_f64().unwrap();
        eprintln!(
            "{name}: found {got}, made with {want} ({:+.3} %)",
            100.0 * (got - want) / want
        );
        assert!(
            (got - want).abs() <= 0.01 * want,
            "{name}: found {got}, made with {want} ({:.3} %)\n{}",
            100.0 * (got - want) / want,
            String::from_utf8_lossy(&r.stdout)
        );
    }
    // The residual is the noise: 2 % of the measurement's rms.
    let residual = json["optimum"]["objective"].as_f64().unwrap();
    assert!((residual - 0.02).abs() < 0.002, "{residual}");
}

/// `DIR/report.html`'s embedded data (the JSON of `<script id="report-data">`).
fn report_data(dir: &std::path::Path) -> serde_json::Value {
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let open = "<script id=\"report-data\" type=\"application/json\">";
    let from = html.find(open).unwrap() + open.len();
    let to = from + html[from..].find("</script>").unwrap();
    serde_json::from_str(&html[from..to].replace("<\\/", "</")).unwrap()
}

/// A history as report.html stores it: quantised, second differences.
fn decode(e: &serde_json::Value) -> Vec<f64> {
    let s = e["s"].as_f64().unwrap();
    let (mut acc, mut slope) = (0i64, 0i64);
    e["d"]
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

/// `sqrt((1/T) ∫ y² dt)` by the trapezoidal rule on uniform samples.
fn rms(y: &[f64]) -> f64 {
    let n = y.len();
    let sum: f64 = y.iter().map(|v| v * v).sum::<f64>() - 0.5 * (y[0] * y[0] + y[n - 1] * y[n - 1]);
    (sum / (n - 1) as f64).sqrt()
}

#[test]
fn a_fit_s_report_shows_the_measurement_against_the_fit_and_the_residual() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = common::seat_fmu();
    let out = dir.path().join("out");
    let report = dir.path().join("report");
    // A "measurement" on its own uneven clock (0.7 ms and 1.3 ms apart in turn), from 0.05 s
    // to past the stop time: interpolated onto the 1 ms communication points, it has no
    // sample at t = 0.
    let mut meas = String::from("time,a1 [m/s2]\n");
    let mut t = 0.05;
    let mut k = 0;
    while t < 0.65 {
        let a = 3.0 * (2.0 * std::f64::consts::PI * 4.1 * t).sin() + 0.7 * (37.0 * t).cos();
        meas += &format!("{t},{a}\n");
        t += if k % 2 == 0 { 0.0007 } else { 0.0013 };
        k += 1;
    }
    let data = dir.path().join("meas.csv");
    std::fs::write(&data, &meas).unwrap();
    let args = [
        "--fmu",
        fmu.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--report-grid",
        "2",
        "--excitation",
        "sine",
        "--stop-time",
        "0.6",
        "--window",
        "0.1..0.6",
        "--param",
        "k1=40000..90000",
        "--param",
        "c1=800..4000",
        "--data",
        data.to_str().unwrap(),
        "--objective",
        "rms(a1 - data.a1)/rms(data.a1)",
        "--population",
        "6",
        "--elite",
        "1",
        "--generations",
        "2",
        "--threads",
        "2",
        "--save-histories",
        "--no-progress",
        "--name",
        "fit",
    ];
    common::ok(&optimiser(&args));
    // The independent computation: the fitted a1 from the histories CSV, the measurement
    // interpolated here from the data file, the residual's rms over the window.
    let text = std::fs::read_to_string(out.join("fit-histories.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let head = rdr.headers().unwrap().clone();
    let col = head
        .iter()
        .position(|h| h == "a1 optimum [m/s2]")
        .unwrap_or_else(|| panic!("{head:?}"));
    let (time, fitted): (Vec<f64>, Vec<f64>) = rdr
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[0].parse::<f64>().unwrap(), r[col].parse::<f64>().unwrap())
        })
        .unzip();
    let rows: Vec<(f64, f64)> = meas
        .lines()
        .skip(1)
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    let at = |t: f64| -> Option<f64> {
        if t < rows[0].0 - 1e-12 || t > rows[rows.len() - 1].0 + 1e-12 {
            return None;
        }
        let i = rows.iter().position(|r| r.0 >= t).unwrap().max(1);
        let ((t0, y0), (t1, y1)) = (rows[i - 1], rows[i]);
        Some(y0 + (t - t0) / (t1 - t0) * (y1 - y0))
    };
    let measured: Vec<Option<f64>> = time.iter().map(|&t| at(t)).collect();
    let inside: Vec<usize> = (0..time.len())
        .filter(|&k| time[k] >= 0.1 - 1e-9 && time[k] <= 0.6 + 1e-9)
        .collect();
    assert_eq!(inside.len(), 501);
    let residual: Vec<f64> = inside
        .iter()
        .map(|&k| fitted[k] - measured[k].unwrap())
        .collect();
    let m: Vec<f64> = inside.iter().map(|&k| measured[k].unwrap()).collect();
    let (res_rms, meas_rms) = (rms(&residual), rms(&m));
    let normalised = res_rms / meas_rms;
    eprintln!("residual rms {res_rms}, measured rms {meas_rms}, normalised {normalised}");
    // The objective is the same residual, computed by the study's metrics.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let objective = json["optimum"]["objective"].as_f64().unwrap();
    assert!(
        (objective / normalised - 1.0).abs() < 1e-9,
        "{objective} vs {normalised}"
    );
    // report.md: the residual, as it is and normalised, and the figure.
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let line = md
        .lines()
        .find(|l| l.starts_with("| `a1` | `data.a1` |"))
        .unwrap_or_else(|| panic!("no fit row in report.md:\n{md}"));
    let cells: Vec<&str> = line.split('|').map(str::trim).collect();
    let number = |cell: &str| -> f64 { cell.split_whitespace().next().unwrap().parse().unwrap() };
    assert_eq!(cells[3], "0.1 to 0.6", "{line}");
    for (cell, want) in [
        (cells[4], res_rms),
        (cells[5], meas_rms),
        (cells[6], normalised),
    ] {
        let got = number(cell);
        assert!((got / want - 1.0).abs() < 1e-6, "{line}: {got} vs {want}");
    }
    for ext in ["png", "svg"] {
        let f = report.join(format!("fit-fit.{ext}"));
        assert!(
            std::fs::metadata(&f)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{f:?}"
        );
        assert!(
            md.contains(&format!("fit-fit.{ext}")),
            "{ext} not in report.md"
        );
    }
    // report.html: the figure's data.
    let fits = &report_data(&report)["studies"][0]["fits"];
    let fit = &fits[0];
    assert_eq!(fits.as_array().unwrap().len(), 1, "{fits}");
    assert_eq!(fit["output"], "a1");
    assert_eq!(fit["data"], "data.a1");
    assert!((fit["residual_rms"].as_f64().unwrap() / res_rms - 1.0).abs() < 1e-9);
    assert!((fit["measured_rms"].as_f64().unwrap() / meas_rms - 1.0).abs() < 1e-9);
    let t: Vec<f64> = fit["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(t, time);
    let shown = fit["measured"].as_array().unwrap();
    for (k, want) in measured.iter().enumerate() {
        match want {
            None => assert!(shown[k].is_null(), "t = {}: {}", time[k], shown[k]),
            Some(y) => {
                let got = shown[k].as_f64().unwrap();
                assert!(
                    (got - y).abs() <= 1e-12 * y.abs().max(1.0),
                    "t = {}: {got} vs {y}",
                    time[k]
                );
            }
        }
    }
    let got = decode(&fit["fitted"]);
    let peak = fitted.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert_eq!(got.len(), fitted.len());
    for (a, b) in got.iter().zip(&fitted) {
        assert!((a - b).abs() <= 1e-6 * peak, "{a} vs {b}");
    }
}
