//! Calibration as a study: a synthetic measurement of the head acceleration, made here with
//! body values that are not Table 1's and 2 % seeded noise, and the GA fitting k1, c1 and k8
//! to it with `rms(a1 - data.a1)` recovers each within 1 %.

mod common;

use common::optimiser;
use optimiser::ga::rng::Rng;

/// The values the measurement is made with (Table 1: k1 = 53640, c1 = 3651, k8 = 25500).
const TRUE: [(&str, f64); 3] = [("k1", 61234.0), ("c1", 1850.0), ("k8", 27750.0)];

#[test]
fn the_ga_recovers_the_parameters_of_a_noisy_measurement_within_one_percent() {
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
