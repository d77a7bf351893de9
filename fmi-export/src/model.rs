//! The contract between a model and the layer (as Reference-FMUs' `model.h` is for C): the
//! model holds its equations and its values; the layer holds everything FMI.
#![forbid(unsafe_code)]

use crate::description::Description;

/// A refusal or failure, as a message for the master's log (the layer adds the function's
/// name). Built only on the error path, so the hot path never allocates.
pub type Outcome<T = ()> = Result<T, String>;

/// Where the instance is in its life, for models whose values depend on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Instantiated or in initialisation mode: before `fmi2ExitInitializationMode`.
    Initialization,
    /// From `fmi2ExitInitializationMode` on.
    Simulation,
}

/// One model as an FMI Co-Simulation slave and, when its description declares
/// `<ModelExchange>`, a Model Exchange model.
///
/// Before a call reaches the model, the layer has checked the calling sequence, the
/// pointers, and each value reference against [`Model::DESCRIPTION`]:
/// - `set_real`: every value reference is known and settable now (an input, a tunable
///   parameter, or a fixed one before `fmi2ExitInitializationMode`), every value is finite
///   and within the variable's `[min, max]`;
/// - `get_real`: the value reference is known (one call per value, as Reference-FMUs'
///   `getFloat64` is asked for each: the layer's one pass checks, gets and checks the value);
/// - `get_output_derivatives`, `set_input_derivatives`: every value reference is known, and
///   the orders are within what the description declares;
/// - `do_step`: `h` is finite, `> 0` and at most [`Model::MAX_STEP`].
///
/// The layer checks every value `get_real` gives is finite. A model must never panic (the
/// layer catches it, but the instance is then lost: fmi2Fatal).
pub trait Model: Clone + Send + Sized + 'static {
    /// Generated from the model's `modelDescription.xml` by `build` (feature `build`).
    const DESCRIPTION: &'static Description;
    /// How many `f64` [`Model::save_state`] writes: everything but the parameters that a
    /// restored instance needs to continue bit for bit (states, held inputs, ...).
    const STATE_LEN: usize;
    /// The largest communication step (s) the model accepts.
    const MAX_STEP: f64 = f64::INFINITY;

    /// The model at its start values (`fmi2Instantiate`, `fmi2Reset`).
    fn new() -> Outcome<Self>;

    /// Back to [`Model::new`]'s values (`fmi2Reset`). A model may keep what does not depend
    /// on the run (e.g. a table computed once for its parameters) where `new` would compute it
    /// again.
    fn reset(&mut self) -> Outcome {
        *self = Self::new()?;
        Ok(())
    }

    /// Sets every value or none (the layer's checks are listed above; the model adds its own).
    fn set_real(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome;

    /// The value of variable `vr`.
    fn get_real(&self, vr: u32, stage: Stage) -> Outcome<f64>;

    /// `fmi2EnterInitializationMode`.
    fn enter_initialization_mode(&mut self) -> Outcome {
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    fn exit_initialization_mode(&mut self) -> Outcome {
        Ok(())
    }

    /// Advances by `h` (s), inputs held, or following the derivatives set by
    /// [`Model::set_input_derivatives`]. An error puts the instance in the Error state.
    fn do_step(&mut self, h: f64) -> Outcome;

    /// `fmi2SetRealInputDerivatives` (called only if the description declares
    /// `canInterpolateInputs`).
    fn set_input_derivatives(&mut self, _vrs: &[u32], _orders: &[i32], _values: &[f64]) -> Outcome {
        Err("this FMU does not interpolate inputs".into())
    }

    /// `fmi2GetRealOutputDerivatives` (orders checked against `maxOutputDerivativeOrder`).
    fn get_output_derivatives(
        &self,
        _vrs: &[u32],
        _orders: &[i32],
        _values: &mut [f64],
    ) -> Outcome {
        Err("this FMU gives no output derivatives".into())
    }

    /// `dvUnknown = (∂unknowns/∂knowns) dvKnown` (called only if the description declares
    /// `providesDirectionalDerivative`). The knowns are inputs and, for a Model Exchange
    /// instance, continuous states (the layer checks which).
    fn directional_derivative(
        &self,
        _unknowns: &[u32],
        _knowns: &[u32],
        _dv_known: &[f64],
        _dv_unknown: &mut [f64],
        _stage: Stage,
    ) -> Outcome {
        Err("this FMU gives no directional derivatives".into())
    }

    /// Model Exchange (`fmi2SetContinuousStates`): takes up the continuous states, in the
    /// order of [`crate::Description::states`] (the layer has checked there are as many as
    /// declared, each finite). The layer reads states and derivatives with
    /// [`Model::get_real`] of the variables the description names, so the model computes a
    /// derivative from its current states, inputs and time.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Outcome {
        Err("this FMU offers no Model Exchange".into())
    }

    /// Model Exchange (`fmi2SetTime`): the time (s) the next values are for. A time-invariant
    /// model ignores it.
    fn set_time(&mut self, _t: f64) -> Outcome {
        Ok(())
    }

    /// Writes the model's state, [`Model::STATE_LEN`] values, for FMU state serialisation.
    fn save_state(&self, out: &mut [f64]);

    /// Takes up a state [`Model::save_state`] wrote, after the parameters have been set (the
    /// layer has checked each value is finite). Changes nothing on error.
    fn load_state(&mut self, state: &[f64]) -> Outcome;
}
