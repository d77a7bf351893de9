//! Loads seat.fmu as an FMI master does and simulates the paper's passive seat on the
//! sinusoidal floor (0-5 s, 1 ms steps), printing the peak responses beside the paper's
//! Table 6. Usage: `cargo run --release -p fmu-seat --example passive [-- path/to/seat.fmu]`.

use common::*;
use test_support::capi as common;

fn main() {
    if let Some(path) = std::env::args().nth(1) {
        std::env::set_var("SEAT_FMU", path);
    }
    let fmu = Fmu::load();
    let inst = Inst::new(&fmu, "passive");
    assert_eq!(inst.setup(0.0, Some(5.0)), OK);
    inst.init();
    let names = [
        "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a_se", "x1", "x2", "x3", "x4", "x5", "x6", "x7",
        "ssws", "F_b",
    ];
    let rows = run(&inst, 5000, 1e-3, sine, &names);
    // The paper's Table 6, passive seat, sinusoidal input.
    let paper = [
        8.7921,
        9.5130,
        9.4904,
        9.0757,
        8.5633,
        8.0331,
        8.1329,
        f64::NAN,
        0.0198,
        0.0196,
        0.0207,
        0.0202,
        0.0196,
        0.0189,
        0.0188,
        0.0259,
        f64::NAN,
    ];
    println!("passive seat (k_se = 19600 N/m, c_se = 2156 N.s/m), sine floor, 0-5 s, 1 ms steps");
    println!(
        "{:<6} {:>12} {:>12} {:>9}",
        "output", "peak |y|", "paper", "diff %"
    );
    for (j, name) in names.iter().enumerate() {
        let peak = rows.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        let p = paper[j];
        if p.is_nan() {
            println!("{name:<6} {peak:>12.5} {:>12} {:>9}", "-", "-");
        } else {
            println!(
                "{name:<6} {peak:>12.5} {p:>12.5} {:>+9.2}",
                100.0 * (peak - p) / p
            );
        }
    }
}
