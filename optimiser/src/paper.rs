//! The paper's published numbers (Abbas et al., Tables 4 and 6), to print beside ours.
//! Never used to tune anything.

/// One input's published results.
#[derive(Clone, Copy, Debug)]
pub struct Published {
    /// The GA optimum (Table 4): `k_se` (N/m), `c_se` (N·s/m).
    pub k_se: f64,
    pub c_se: f64,
    /// Table 6, passive and GA: peak accelerations of segments 1..7 (m/s²), head first.
    pub accel_passive: [f64; 7],
    pub accel_ga: [f64; 7],
    /// Peak displacements of segments 1..7 (m).
    pub disp_passive: [f64; 7],
    pub disp_ga: [f64; 7],
    /// Peak seat suspension working space (m).
    pub ssws_passive: f64,
    pub ssws_ga: f64,
}

/// The "currently used" passive seat (Table 1/4).
pub const PASSIVE_K_SE: f64 = 19600.0;
pub const PASSIVE_C_SE: f64 = 2156.0;

pub const SINE: Published = Published {
    k_se: 5014.1,
    c_se: 55.5,
    accel_passive: [8.7921, 9.5130, 9.4904, 9.0757, 8.5633, 8.0331, 8.1329],
    accel_ga: [1.9141, 2.1174, 2.0662, 1.9775, 1.8685, 1.7533, 1.7729],
    disp_passive: [0.0198, 0.0196, 0.0207, 0.0202, 0.0196, 0.0189, 0.0188],
    disp_ga: [0.0096, 0.0095, 0.0100, 0.0098, 0.0096, 0.0093, 0.0090],
    ssws_passive: 0.0259,
    ssws_ga: 0.0056,
};

pub const STEP: Published = Published {
    k_se: 42934.0,
    c_se: 50.0,
    accel_passive: [
        21.3459, 23.5776, 12.7415, 11.5122, 10.8672, 11.1764, 83.6045,
    ],
    accel_ga: [6.2190, 6.0797, 6.0749, 5.7464, 5.4393, 5.1767, 7.4989],
    disp_passive: [0.0181, 0.0179, 0.0190, 0.0185, 0.0178, 0.0171, 0.0176],
    disp_ga: [0.0124, 0.0123, 0.0131, 0.0127, 0.0123, 0.0118, 0.0120],
    ssws_passive: 0.0280,
    ssws_ga: 0.0155,
};

/// The published results for an excitation the paper studied.
pub fn for_excitation(name: &str) -> Option<&'static Published> {
    match name {
        "sine" => Some(&SINE),
        "step" => Some(&STEP),
        _ => None,
    }
}

impl Published {
    /// The paper's value of a `peak(output)` term, passive and GA, where it published one.
    pub fn peak(&self, output: &str) -> Option<(f64, f64)> {
        if output == "ssws" {
            return Some((self.ssws_passive, self.ssws_ga));
        }
        let (q, i) = output.split_at(1);
        let i: usize = i.parse().ok().filter(|i| (1..=7).contains(i))?;
        match q {
            "a" => Some((self.accel_passive[i - 1], self.accel_ga[i - 1])),
            "x" => Some((self.disp_passive[i - 1], self.disp_ga[i - 1])),
            _ => None,
        }
    }
}
