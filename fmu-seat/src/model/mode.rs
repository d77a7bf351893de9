//! How the floor drives the seat: by its displacement and velocity, or by its acceleration.

use std::fmt;

/// The FMU's `input_mode`. In displacement mode the state is absolute and the inputs `x_b`,
/// `v_b` enter through the seat suspension (`M ẍ + C ẋ + K x = F [x_b; ẋ_b]`). In
/// acceleration mode the state is relative to the floor, `z = x − 1·x_b`, which only the
/// floor's acceleration drives (`K·1 = k_se e_se`, `C·1 = c_se e_se`, so
/// `M z̈ + C ż + K z = −M 1 a_b`), and the floor's own `x_b`, `v_b` are two more exact states,
/// integrated from `a_b`, for the absolute outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InputMode {
    /// `input_mode = 1`: the inputs `x_b`, `v_b` drive the seat.
    #[default]
    Displacement = 1,
    /// `input_mode = 2`: the input `a_b` drives the seat.
    Acceleration = 2,
}

impl InputMode {
    /// The mode a value of the `input_mode` parameter names, or what was expected.
    pub fn from_value(value: f64) -> Result<Self, String> {
        if value == 1.0 {
            Ok(InputMode::Displacement)
        } else if value == 2.0 {
            Ok(InputMode::Acceleration)
        } else {
            Err(format!(
                "input_mode = {value}: expected 1 (the floor's displacement x_b and velocity \
                 v_b drive the seat) or 2 (the floor's acceleration a_b drives it)"
            ))
        }
    }

    /// The parameter's value.
    pub fn value(self) -> f64 {
        self as u8 as f64
    }
}

impl fmt::Display for InputMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputMode::Displacement => f.write_str("displacement (input_mode = 1)"),
            InputMode::Acceleration => f.write_str("acceleration (input_mode = 2)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_one_and_two_name_a_mode() {
        assert_eq!(InputMode::from_value(1.0), Ok(InputMode::Displacement));
        assert_eq!(InputMode::from_value(2.0), Ok(InputMode::Acceleration));
        for bad in [
            0.0,
            1.5,
            3.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            1.0 + f64::EPSILON,
        ] {
            let e = InputMode::from_value(bad).unwrap_err();
            assert!(e.contains("expected 1") && e.contains("or 2"), "{e}");
        }
        for m in [InputMode::Displacement, InputMode::Acceleration] {
            assert_eq!(InputMode::from_value(m.value()), Ok(m));
        }
    }
}
