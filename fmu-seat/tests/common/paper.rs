//! The paper's model typed in again for the tests, sharing no code with the crate's model
//! (only its plain `Params` struct, as data): Table 1, eqs. (1)-(8) term by term, parameter
//! sets with every value its own random number, and an exact solution built from those
//! equations alone, by a matrix exponential of another method than the crate's (Taylor
//! series with scaling and squaring, not Padé approximants).
#![allow(dead_code)]

use nalgebra::SMatrix;
use seat::model::Params;

/// Standard gravity (m/s²), as the model description documents for `sag` and `F_total`.
pub const G: f64 = 9.80665;

/// The paper's Table 1, typed from the paper (not read from the model description).
pub fn table1() -> Params {
    Params {
        m_se: 15.0,
        m1: 5.55,
        m2: 6.94,
        m3: 33.33,
        m4: 1.389,
        m5: 0.4629,
        m6: 6.02,
        m7: 27.7,
        k_se: 19600.0,
        k1: 53640.0,
        k2: 53640.0,
        k3: 8941.0,
        k4: 8941.0,
        k5: 8941.0,
        k6: 8941.0,
        k7: 53640.0,
        k8: 25500.0,
        c_se: 2156.0,
        c1: 3651.0,
        c2: 3651.0,
        c3: 298.0,
        c4: 298.0,
        c5: 298.0,
        c6: 298.0,
        c7: 3651.0,
        c8: 378.0,
    }
}

/// Every parameter by its name in the model description, written out here.
pub fn named(p: &Params) -> [(&'static str, f64); 26] {
    [
        ("m_se", p.m_se),
        ("m1", p.m1),
        ("m2", p.m2),
        ("m3", p.m3),
        ("m4", p.m4),
        ("m5", p.m5),
        ("m6", p.m6),
        ("m7", p.m7),
        ("k_se", p.k_se),
        ("k1", p.k1),
        ("k2", p.k2),
        ("k3", p.k3),
        ("k4", p.k4),
        ("k5", p.k5),
        ("k6", p.k6),
        ("k7", p.k7),
        ("k8", p.k8),
        ("c_se", p.c_se),
        ("c1", p.c1),
        ("c2", p.c2),
        ("c3", p.c3),
        ("c4", p.c4),
        ("c5", p.c5),
        ("c6", p.c6),
        ("c7", p.c7),
        ("c8", p.c8),
    ]
}

/// SplitMix64: a reproducible stream for a seed, without an RNG crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// `value` times a factor between 1/2 and 2, log-uniform.
    pub fn around(&mut self, value: f64) -> f64 {
        value * 2f64.powf(2.0 * self.uniform() - 1.0)
    }
}

/// The seeds of the random parameter sets every comparison also runs with; `SEAT_TEST_SEED`
/// adds one.
pub fn seeds() -> Vec<u64> {
    let mut s = vec![1, 2, 3];
    if let Ok(v) = std::env::var("SEAT_TEST_SEED") {
        s.push(v.parse().expect("SEAT_TEST_SEED is a whole number"));
    }
    s
}

/// Every parameter its own random value, between half and twice Table 1's, so that no two
/// links share a stiffness or a damping and a mix-up of two of them shows. All inside the
/// declared ranges (masses 0.1–1000 kg, stiffnesses up to 1e6 N/m, dampings up to 1e5 N·s/m).
pub fn random_params(seed: u64) -> Params {
    let mut rng = Rng::new(seed);
    let t = table1();
    let p = Params {
        m_se: rng.around(t.m_se),
        m1: rng.around(t.m1),
        m2: rng.around(t.m2),
        m3: rng.around(t.m3),
        m4: rng.around(t.m4),
        m5: rng.around(t.m5),
        m6: rng.around(t.m6),
        m7: rng.around(t.m7),
        k_se: rng.around(t.k_se),
        k1: rng.around(t.k1),
        k2: rng.around(t.k2),
        k3: rng.around(t.k3),
        k4: rng.around(t.k4),
        k5: rng.around(t.k5),
        k6: rng.around(t.k6),
        k7: rng.around(t.k7),
        k8: rng.around(t.k8),
        c_se: rng.around(t.c_se),
        c1: rng.around(t.c1),
        c2: rng.around(t.c2),
        c3: rng.around(t.c3),
        c4: rng.around(t.c4),
        c5: rng.around(t.c5),
        c6: rng.around(t.c6),
        c7: rng.around(t.c7),
        c8: rng.around(t.c8),
    };
    let values = named(&p);
    for (i, a) in values.iter().enumerate() {
        for b in &values[..i] {
            assert_ne!(a.1, b.1, "seed {seed}: {} = {}", a.0, b.0);
        }
    }
    p
}

/// The parameter sets of a comparison: Table 1, then one random set per seed, each with a
/// label for failure messages.
pub fn param_sets() -> Vec<(String, Params)> {
    let mut sets = vec![("Table 1".to_string(), table1())];
    for seed in seeds() {
        sets.push((
            format!("random parameters, seed {seed} (SEAT_TEST_SEED={seed} repeats it)"),
            random_params(seed),
        ));
    }
    sets
}

/// Eqs. (1)-(8) of the paper, written out term by term: accelerations `[ẍ_se, ẍ1..ẍ7]`.
pub fn paper_accelerations(p: &Params, x: &[f64; 8], v: &[f64; 8], xb: f64, vb: f64) -> [f64; 8] {
    let (xse, x1, x2, x3, x4, x5, x6, x7) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
    let (vse, v1, v2, v3, v4, v5, v6, v7) = (v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
    let ase = (-p.k_se * (xse - xb) - p.c_se * (vse - vb) + p.k8 * (x7 - xse) + p.c8 * (v7 - vse))
        / p.m_se;
    let a7 = (p.k6 * (x6 - x7) + p.c6 * (v6 - v7) + p.k7 * (x2 - x7) + p.c7 * (v2 - v7)
        - p.k8 * (x7 - xse)
        - p.c8 * (v7 - vse))
        / p.m7;
    let a6 = (p.k5 * (x5 - x6) + p.c5 * (v5 - v6) - p.k6 * (x6 - x7) - p.c6 * (v6 - v7)) / p.m6;
    let a5 = (p.k4 * (x4 - x5) + p.c4 * (v4 - v5) - p.k5 * (x5 - x6) - p.c5 * (v5 - v6)) / p.m5;
    let a4 = (p.k3 * (x3 - x4) + p.c3 * (v3 - v4) - p.k4 * (x4 - x5) - p.c4 * (v4 - v5)) / p.m4;
    let a3 = (-p.k2 * (x3 - x2) - p.c2 * (v3 - v2) - p.k3 * (x3 - x4) - p.c3 * (v3 - v4)) / p.m3;
    let a2 = (p.k1 * (x1 - x2) + p.c1 * (v1 - v2) + p.k2 * (x3 - x2) + p.c2 * (v3 - v2)
        - p.k7 * (x2 - x7)
        - p.c7 * (v2 - v7))
        / p.m2;
    let a1 = (-p.k1 * (x1 - x2) - p.c1 * (v1 - v2)) / p.m1;
    [ase, a1, a2, a3, a4, a5, a6, a7]
}

/// Every output of the FMU by name, in the model description's order of its kinds:
/// displacements, velocities, accelerations of `se, 1..7`, then `ssws`, `F_b`, `F_total`.
pub fn output_names() -> Vec<String> {
    let dofs = ["_se", "1", "2", "3", "4", "5", "6", "7"];
    let mut names = vec![];
    for q in ["x", "v", "a"] {
        for d in dofs {
            names.push(format!("{q}{d}"));
        }
    }
    names.extend(["ssws".into(), "F_b".into(), "F_total".into()]);
    names
}

const N: usize = 20;
type Aug = SMatrix<f64, N, N>;
/// `w = [x_se, x1..x7, v_se, v1..v7, x_b, v_b, ẋ_b, v̇_b]`: the state, the inputs and their
/// rates, which the inputs follow over a step (0 for held inputs).
pub type W = SMatrix<f64, N, 1>;

/// `e^M` by its Taylor series on `M / 2^s`, `‖M/2^s‖₁ ≤ 1/2`, squared `s` times.
pub fn expm_taylor(m: &Aug) -> Aug {
    let norm = (0..N)
        .map(|j| m.column(j).iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let x = m / 2f64.powi(s);
    let mut sum = Aug::identity();
    let mut term = Aug::identity();
    for k in 1..=30 {
        term = term * x / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

/// The exact solution of the paper's equations for inputs held, or ramped, over each step.
pub struct Oracle {
    pub p: Params,
    /// `ẇ = Â w`, built column by column from [`paper_accelerations`].
    a: Aug,
    steps: Vec<(u64, Aug)>,
    pub w: W,
}

impl Oracle {
    pub fn new(p: Params) -> Oracle {
        let mut o = Oracle {
            p,
            a: Aug::zeros(),
            steps: vec![],
            w: W::zeros(),
        };
        o.set_params(p);
        o
    }

    /// New parameters (tunable ones mid-run): the state carries on.
    pub fn set_params(&mut self, p: Params) {
        self.p = p;
        self.steps.clear();
        let mut a = Aug::zeros();
        for j in 0..18 {
            let mut e = [0.0; 18];
            e[j] = 1.0;
            let x: [f64; 8] = e[0..8].try_into().unwrap();
            let v: [f64; 8] = e[8..16].try_into().unwrap();
            let acc = paper_accelerations(&p, &x, &v, e[16], e[17]);
            for i in 0..8 {
                a[(i, j)] = v[i]; // ẋ = v
                a[(8 + i, j)] = acc[i];
            }
        }
        a[(16, 18)] = 1.0; // ẋ_b follows its rate
        a[(17, 19)] = 1.0;
        self.a = a;
    }

    /// The floor driven by its acceleration (§ the FMU's `input_mode = 2`): `w[18]` is then
    /// `a_b` and `w[19]` its rate, and the floor's `x_b`, `v_b` integrate them
    /// (`ẋ_b = v_b`, `v̇_b = a_b`, `ȧ_b = w[19]`), the paper's equations unchanged.
    pub fn drive_by_acceleration(&mut self) {
        self.steps.clear();
        self.a[(16, 18)] = 0.0;
        self.a[(17, 19)] = 0.0;
        self.a[(16, 17)] = 1.0;
        self.a[(17, 18)] = 1.0;
        self.a[(18, 19)] = 1.0;
    }

    /// Every mass at rest at the floor's height, as in initialisation mode.
    pub fn settle(&mut self) {
        for i in 0..8 {
            self.w[i] = self.w[16];
            self.w[8 + i] = 0.0;
        }
    }

    pub fn set_inputs(&mut self, xb: f64, vb: f64) {
        self.w[16] = xb;
        self.w[17] = vb;
    }

    pub fn set_input_rates(&mut self, dxb: f64, dvb: f64) {
        self.w[18] = dxb;
        self.w[19] = dvb;
    }

    pub fn step(&mut self, h: f64) {
        let pos = match self.steps.iter().position(|(b, _)| *b == h.to_bits()) {
            Some(i) => i,
            None => {
                self.steps.push((h.to_bits(), expm_taylor(&(self.a * h))));
                self.steps.len() - 1
            }
        };
        self.w = self.steps[pos].1 * self.w;
    }

    /// Output `name` of `w`, without `F_total`'s constant weight when `linear`.
    fn of(&self, name: &str, w: &W, linear: bool) -> f64 {
        let p = &self.p;
        let x: [f64; 8] = std::array::from_fn(|i| w[i]);
        let v: [f64; 8] = std::array::from_fn(|i| w[8 + i]);
        let (xb, vb) = (w[16], w[17]);
        let fb = p.k_se * (x[0] - xb) + p.c_se * (v[0] - vb);
        let dof = |d: &str| match d {
            "_se" => 0,
            d => d.parse::<usize>().unwrap(),
        };
        match name {
            "ssws" => x[0] - xb,
            "F_b" => fb,
            "F_total" if linear => fb,
            "F_total" => fb - (p.m_se + p.m1 + p.m2 + p.m3 + p.m4 + p.m5 + p.m6 + p.m7) * G,
            _ => {
                let (q, d) = name.split_at(1);
                let i = dof(d);
                match q {
                    "x" => x[i],
                    "v" => v[i],
                    "a" => paper_accelerations(p, &x, &v, xb, vb)[i],
                    _ => panic!("no output {name}"),
                }
            }
        }
    }

    pub fn output(&self, name: &str) -> f64 {
        self.of(name, &self.w, false)
    }

    /// The `order`-th time derivative of the output: the output of `Âⁿ w`.
    pub fn output_derivative(&self, name: &str, order: u32) -> f64 {
        let mut w = self.w;
        for _ in 0..order {
            w = self.a * w;
        }
        self.of(name, &w, true)
    }

    /// `Σ |cⱼ wⱼ|` for the `order`-th derivative `Σ cⱼ wⱼ` of the output: the size of the
    /// terms it sums, which sets its rounding error (and that of the state's, multiplied).
    pub fn terms(&self, name: &str, order: u32) -> f64 {
        let mut an = Aug::identity();
        for _ in 0..order {
            an = self.a * an;
        }
        (0..N)
            .map(|j| (self.of(name, &an.column(j).into_owned(), true) * self.w[j]).abs())
            .sum()
    }

    /// `∂y/∂u_j` (`j` 0: `x_b`, 1: `v_b`) with the state held, or, `settled`, with the state
    /// following the floor as it does in initialisation mode.
    pub fn gain(&self, name: &str, j: usize, settled: bool) -> f64 {
        let mut e = W::zeros();
        e[16 + j] = 1.0;
        if settled && j == 0 {
            for i in 0..8 {
                e[i] = 1.0;
            }
        }
        self.of(name, &e, true)
    }

    /// `Σ |∂y/∂w_j|` over the state and the inputs: the size of the terms a gain of `y` sums,
    /// so the rounding of that sum (a gain that should cancel to 0 need not be 0 exactly).
    pub fn term_scale(&self, name: &str) -> f64 {
        (0..18)
            .map(|j| {
                let mut e = W::zeros();
                e[j] = 1.0;
                self.of(name, &e, true).abs()
            })
            .sum()
    }
}

/// Largest error over a run against the largest magnitude of the reference, per quantity.
#[derive(Default)]
pub struct Worst {
    pub err: f64,
    pub peak: f64,
    pub at: f64,
    /// The largest [`Oracle::terms`].
    pub terms: f64,
}

impl Worst {
    pub fn add(&mut self, got: f64, want: f64, terms: f64, t: f64) {
        self.terms = self.terms.max(terms);
        assert!(got.is_finite(), "non-finite {got} at t = {t}");
        let e = (got - want).abs();
        if e > self.err {
            self.err = e;
            self.at = t;
        }
        self.peak = self.peak.max(want.abs());
    }
    pub fn relative(&self) -> f64 {
        self.err / self.peak
    }
}
