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

    /// The first parameter the model cannot use, if any. (`named()` is generated from the
    /// model description, in `crate::description`.)
    pub fn validate(&self) -> Result<(), ParamError> {
        self.named()
            .into_iter()
            .try_for_each(|(n, v)| check_value(n, v))
    }
}
