//! The model's physical parameters (the paper's Table 1 notation), and their validation.

use std::fmt;

/// Parameters of the 8-DOF model. Masses in kg, stiffnesses in N/m, damping in N·s/m.
///
/// Segment `i`: 1 head and neck, 2 back, 3 upper torso, 4 thorax, 5 diaphragm, 6 abdomen,
/// 7 thighs and pelvis; `se` is the seat mass, joined to the floor by `k_se`, `c_se`.
/// Default values live in the model description (see `crate::description::start_params`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    pub m_se: f64,
    pub m1: f64,
    pub m2: f64,
    pub m3: f64,
    pub m4: f64,
    pub m5: f64,
    pub m6: f64,
    pub m7: f64,
    pub k_se: f64,
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub k4: f64,
    pub k5: f64,
    pub k6: f64,
    pub k7: f64,
    pub k8: f64,
    pub c_se: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub c4: f64,
    pub c5: f64,
    pub c6: f64,
    pub c7: f64,
    pub c8: f64,
}

/// A parameter value the model cannot use.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub expected: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is not allowed: expected {}",
            self.name, self.value, self.expected
        )
    }
}

impl std::error::Error for ParamError {}

/// What a parameter is, by its name: a mass must be positive, the others non-negative.
pub fn check_value(name: &'static str, value: f64) -> Result<(), ParamError> {
    let mass = name.starts_with('m');
    let ok = value.is_finite() && if mass { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        let expected = if mass {
            "a finite mass > 0 kg"
        } else {
            "a finite value >= 0"
        };
        Err(ParamError {
            name,
            value,
            expected,
        })
    }
}

impl Params {
    /// Masses `[m_se, m1, ..., m7]` (kg), in degree-of-freedom order.
    pub fn masses(&self) -> [f64; 8] {
        [
            self.m_se, self.m1, self.m2, self.m3, self.m4, self.m5, self.m6, self.m7,
        ]
    }

    /// Every parameter with its name, for validation and reporting.
    pub fn named(&self) -> [(&'static str, f64); 26] {
        let p = self;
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

    /// The first parameter the model cannot use, if any.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.named()
            .into_iter()
            .try_for_each(|(n, v)| check_value(n, v))
    }
}
