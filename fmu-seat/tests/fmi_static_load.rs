//! The static load through the C API: `m_susp`, `sag` and `F_total` against hand computation,
//! for distinct random parameter values inside their declared ranges.

use common::*;
use test_support::capi as common;

const G: f64 = 9.80665;
const MASSES: [&str; 8] = ["m_se", "m1", "m2", "m3", "m4", "m5", "m6", "m7"];

/// A reproducible spread in [0, 1).
fn uniform(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn static_load_matches_hand_computation_for_random_parameters() {
    let fmu = Fmu::load();
    let mut seed = 0x5eed_u64;
    for trial in 0..8 {
        let masses: Vec<f64> = (0..8).map(|_| 0.3 + 60.0 * uniform(&mut seed)).collect();
        let k_se = 2000.0 + 400000.0 * uniform(&mut seed);
        let c_se = 30.0 + 3000.0 * uniform(&mut seed);
        let mut sorted = masses.clone();
        sorted.sort_by(f64::total_cmp);
        assert!(sorted.windows(2).all(|w| w[0] != w[1]));
        let inst = Inst::new(&fmu, &format!("static-{trial}"));
        let mut names: Vec<&str> = MASSES.to_vec();
        names.extend(["k_se", "c_se"]);
        let mut values = masses.clone();
        values.extend([k_se, c_se]);
        assert_eq!(inst.set(&names, &values), OK);
        assert_eq!(inst.setup(0.0, None), OK);
        assert_eq!(inst.enter_init(), OK);
        // By hand: the masses added one by one, the weight, the spring's deflection under it.
        let mut m_susp = 0.0;
        for m in &masses {
            m_susp += m;
        }
        let (s, got) = inst.get(&["m_susp", "sag", "F_total", "F_b"]);
        assert_eq!(s, OK);
        assert!(
            (got[0] - m_susp).abs() <= 1e-13 * m_susp,
            "{got:?} vs {m_susp}"
        );
        assert!((got[1] - m_susp * G / k_se).abs() <= 1e-13 * got[1]);
        // At rest the seat presses down with its whole weight and the suspension's force is 0.
        assert_eq!(got[3], 0.0);
        assert!((got[2] + m_susp * G).abs() <= 1e-12 * m_susp * G);
        assert_eq!(inst.exit_init(), OK);
        // Moving: F_total = k_se (x_se - x_b) + c_se (v_se - v_b) - m_susp g, from the outputs.
        let rows = run(
            &inst,
            300,
            1e-3,
            sine,
            &["F_total", "x_se", "v_se", "x_b", "v_b"],
        );
        for r in &rows {
            let want = k_se * (r[1] - r[3]) + c_se * (r[2] - r[4]) - m_susp * G;
            assert!(
                (r[0] - want).abs() <= 1e-9 * (want.abs() + m_susp * G),
                "{} vs {want}",
                r[0]
            );
        }
        assert!(rows.iter().any(|r| (r[0] + m_susp * G).abs() > 1.0));
        // sag follows the tunable k_se; m_susp does not change.
        assert_eq!(inst.set(&["k_se"], &[k_se / 2.0]), OK);
        let (s, got) = inst.get(&["m_susp", "sag"]);
        assert_eq!(s, OK);
        assert!((got[0] - m_susp).abs() <= 1e-13 * m_susp);
        assert!((got[1] - 2.0 * m_susp * G / k_se).abs() <= 1e-13 * got[1]);
        // Neither can be set.
        for name in ["m_susp", "sag"] {
            assert_eq!(inst.set(&[name], &[1.0]), ERROR);
            inst.assert_logged(&[name, "is a calculated parameter: it cannot be set"]);
        }
    }
}
