//! The seat as a model of the generic FMI 2.0 Co-Simulation layer (`fmi_export`): value
//! references mapped to the model ([`crate::description::KINDS`]), the step, derivatives and
//! the state as a flat list. The layer owns the C API, the calling sequence, logging, FMU
//! states and the checks every value gets against the model description.
#![forbid(unsafe_code)]

use crate::description::{self, start_params, Kind, START_INPUTS};
use crate::model::{InputMode, Output, Seat, StepError, NDOF, NFLOOR, NFMU_INPUT, NINPUT, NSTATE};
use fmi_export::{Model, Outcome, Stage};

/// The largest communication step (s) the FMU takes, 100 times the usual 1 ms. With the
/// parameters inside their declared ranges, the exact step map over at most this step stays
/// well-conditioned: at the worst corner (lightest masses, stiffest springs) its composition
/// error is below 1e-9 relative (tests/model.rs), and the scaled matrix exponential needs a
/// bounded number of squarings (‖A h‖ below about 1e7).
pub const MAX_STEP: f64 = 0.1;

/// One seat simulation as the FMU instance holds it.
#[derive(Clone, Debug)]
pub struct SeatModel {
    seat: Seat,
}

#[inline(always)]
fn kind(vr: u32) -> Outcome<Kind> {
    match description::KINDS.get(vr as usize) {
        Some(k) => Ok(*k),
        None => Err(unknown(vr)),
    }
}

#[cold]
fn unknown(vr: u32) -> String {
    format!("unknown value reference {vr}")
}

fn output(vr: u32, what: &str) -> Outcome<Output> {
    match kind(vr)? {
        Kind::Output(o) => Ok(o),
        _ => Err(not(vr, "an output", what)),
    }
}

/// An unknown of a directional derivative: an output, or one of the floor's quantities
/// (`v_floor`, `a_floor` are state derivatives in Model Exchange).
#[derive(Clone, Copy)]
enum Unknown {
    Output(Output),
    Floor(usize),
}

fn unknown_of(vr: u32) -> Outcome<Unknown> {
    match kind(vr)? {
        Kind::Output(o) => Ok(Unknown::Output(o)),
        Kind::Floor(k) => Ok(Unknown::Floor(k)),
        _ => Err(not(
            vr,
            "an output or a state derivative",
            "directional derivatives are of outputs and state derivatives",
        )),
    }
}

fn input(vr: u32, what: &str) -> Outcome<usize> {
    match kind(vr)? {
        Kind::Input(j) => Ok(j),
        _ => Err(not(vr, "an input", what)),
    }
}

#[cold]
fn not(vr: u32, kind: &str, what: &str) -> String {
    let name = description::variable(vr).map_or("?", |v| v.name);
    format!("{name} (vr {vr}) is not {kind}: {what}")
}

/// The input `vr` is (0 `x_b`, 1 `v_b`, 2 `a_b`), as [`Kind::Input`] says, by compares for
/// the hot path rather than a table look-up.
#[inline(always)]
fn input_index(vr: u32) -> Option<usize> {
    match vr {
        description::vr::X_B => Some(0),
        description::vr::V_B => Some(1),
        description::vr::A_B => Some(2),
        _ => None,
    }
}

/// A known of a directional derivative: input `j`, or state `s` of `[x; v; x_floor; v_floor]`.
#[derive(Clone, Copy)]
enum Known {
    Input(usize),
    State(usize),
}

fn known(vr: u32) -> Outcome<Known> {
    match kind(vr)? {
        Kind::Input(j) => Ok(Known::Input(j)),
        Kind::Output(Output::X(i)) if i < NDOF => Ok(Known::State(i)),
        Kind::Output(Output::V(i)) if i < NDOF => Ok(Known::State(NDOF + i)),
        Kind::Floor(k) if k < NFLOOR => Ok(Known::State(NSTATE + k)),
        _ => Err(not(
            vr,
            "an input or a state",
            "directional derivatives are with respect to inputs and states",
        )),
    }
}

/// State layout for FMU states: `z` (16), `u = [x_b, v_b]`, `du = [ẋ_b, v̇_b]`,
/// `[a_b, ȧ_b]`, the floor's `[x_b, v_b]` (acceleration mode).
const STATE_LEN: usize = NSTATE + 2 * NINPUT + 2 + NFLOOR;

impl SeatModel {
    /// Input derivatives, all or none, each refusal named.
    #[inline(never)]
    fn set_input_derivatives_staged(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        let mut staged = [None; NFMU_INPUT];
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let j = input(vr, "only inputs have input derivatives")?;
            if order != 1 {
                let name = description::variable(vr).map_or("?", |v| v.name);
                return Err(format!(
                    "derivative order {order} for {name}: this FMU interpolates inputs to \
                     first order, so expected order 1"
                ));
            }
            staged[j] = Some(value);
        }
        for (j, v) in staged.into_iter().enumerate() {
            if let Some(v) = v {
                self.seat.set_input_derivative(j, v);
            }
        }
        Ok(())
    }

    /// Inputs and parameters, all or none.
    #[inline(never)]
    fn set_staged(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        let mut inputs = [None; NFMU_INPUT];
        let mut params = None;
        let mut mode = None;
        for (&vr, &value) in vrs.iter().zip(values) {
            match kind(vr)? {
                Kind::Input(j) => inputs[j] = Some(value),
                Kind::Param { set, .. } => set(params.get_or_insert(*self.seat.params()), value),
                Kind::Mode => mode = Some(InputMode::from_value(value)?),
                _ => return Err(not(vr, "settable", "only inputs and parameters are")),
            }
        }
        if let Some(params) = params {
            self.seat.set_params(params).map_err(|e| e.to_string())?;
        }
        if let Some(mode) = mode {
            self.seat.set_input_mode(mode);
        }
        for (j, v) in inputs.into_iter().enumerate() {
            if let Some(v) = v {
                self.seat.set_input(j, v);
            }
        }
        Ok(())
    }
}

impl SeatModel {
    /// The value of the variable `k` describes. Out of line, so that the layer's loop over
    /// the value references stays a few registers wide, with nothing hoisted and spilled.
    #[inline(never)]
    fn value(&self, k: &Kind) -> f64 {
        match *k {
            // The outputs a master reads at every step first, without a jump table.
            Kind::Output(Output::A(i)) if i < NDOF => self.seat.acceleration(i),
            Kind::Output(o) => self.seat.output(o),
            Kind::Input(j) => self.seat.input(j),
            Kind::Param { get, .. } => get(self.seat.params()),
            Kind::Mode => self.seat.input_mode().value(),
            Kind::Floor(k) if k < NFLOOR => self.seat.floor()[k],
            Kind::Floor(_) => self.seat.floor_acceleration(),
            Kind::Calculated(f) => f(self.seat.params()),
        }
    }
}

impl Model for SeatModel {
    const DESCRIPTION: &'static fmi_export::Description = description::DESCRIPTION;
    const STATE_LEN: usize = STATE_LEN;
    const MAX_STEP: f64 = MAX_STEP;

    fn new() -> Outcome<Self> {
        let mut seat = Seat::new(start_params())
            .map_err(|e| format!("the model description's start values: {e}"))?;
        let mode = description::by_name("input_mode").and_then(|v| v.start);
        seat.set_input_mode(
            InputMode::from_value(mode.unwrap_or(1.0))
                .map_err(|e| format!("the model description's start values: {e}"))?,
        );
        for (j, v) in START_INPUTS.into_iter().enumerate() {
            seat.set_input(j, v);
        }
        seat.settle();
        Ok(SeatModel { seat })
    }

    /// Inputs only (a master's every step) are set in place: nothing can fail. Otherwise one
    /// pass: inputs staged, parameters in a copy made only when one is set, so that all
    /// values are applied or none.
    #[inline(always)]
    fn set_real(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome {
        // One pass, undone if a value reference is not an input.
        let held = self.seat.held();
        let mut only_inputs = true;
        for (&vr, &value) in vrs.iter().zip(values) {
            match input_index(vr) {
                Some(j) => self.seat.set_input(j, value),
                None => only_inputs = false,
            }
        }
        if !only_inputs {
            self.seat.restore(held);
            self.set_staged(vrs, values)?;
        }
        // Before the simulation runs, the body rests at equilibrium with the floor.
        if stage == Stage::Initialization {
            self.seat.settle();
        }
        Ok(())
    }

    #[inline(always)]
    fn get_real(&self, vr: u32, _stage: Stage) -> Outcome<f64> {
        match description::KINDS.get(vr as usize) {
            Some(k) => Ok(self.value(k)),
            None => Err(unknown(vr)),
        }
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.seat.settle();
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.seat.settle();
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, h: f64) -> Outcome {
        self.seat.step(h).map_err(|e| step_error(&self.seat, e))
    }

    #[inline(always)]
    fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Outcome {
        // A master's every step: first-order derivatives of the inputs, set in one pass,
        // undone if anything else is asked for (then staged, all or none, with its message).
        let held = self.seat.held();
        let mut fine = true;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            match input_index(vr) {
                Some(j) if order == 1 => self.seat.set_input_derivative(j, value),
                _ => fine = false,
            }
        }
        if fine {
            return Ok(());
        }
        self.seat.restore(held);
        self.set_input_derivatives_staged(vrs, orders, values)
    }

    fn get_output_derivatives(&self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Outcome {
        for ((&vr, &order), value) in vrs.iter().zip(orders).zip(values) {
            let o = output(vr, "output derivatives are given for outputs only")?;
            *value = self.seat.output_derivative(o, order as u32);
        }
        Ok(())
    }

    /// `dvUnknown = (∂outputs/∂knowns) dvKnown`, the knowns inputs (`D`) or, in Model
    /// Exchange, states (`C`; for the derivatives `v`, `a`, the rows of `A`, `B`).
    fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
        stage: Stage,
    ) -> Outcome {
        let settled = stage == Stage::Initialization;
        let mut kinds = [Known::Input(0); 64];
        if knowns.len() > kinds.len() {
            return Err(format!("{} knowns: expected at most 64", knowns.len()));
        }
        for (&vr, k) in knowns.iter().zip(kinds.iter_mut()) {
            *k = known(vr)?;
        }
        for (&vr, out) in unknowns.iter().zip(dv_unknown) {
            let u = unknown_of(vr)?;
            let mut sum = 0.0;
            for (k, dv) in kinds.iter().zip(dv_known) {
                let gain = match (u, *k) {
                    (Unknown::Output(o), Known::Input(j)) => self.seat.output_gain(o, j, settled),
                    (Unknown::Output(o), Known::State(s)) => self.seat.output_state_gain(o, s),
                    (Unknown::Floor(f), Known::Input(j)) => self.seat.floor_gain(f, j, settled),
                    (Unknown::Floor(f), Known::State(s)) => self.seat.floor_state_gain(f, s),
                };
                sum += gain * dv;
            }
            *out = sum;
        }
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        let n = NSTATE + NFLOOR;
        if x.len() != n {
            return Err(format!("{} states: expected {n}", x.len()));
        }
        let (body, floor) = x.split_at(NSTATE);
        self.seat.set_absolute_state(
            &crate::model::StateVec::from_column_slice(body),
            [floor[0], floor[1]],
        );
        Ok(())
    }

    fn save_state(&self, out: &mut [f64]) {
        let (held, floor) = (self.seat.held(), self.seat.floor());
        let values = self
            .seat
            .state()
            .iter()
            .chain(self.seat.inputs().iter())
            .chain(self.seat.input_derivatives().iter())
            .chain(held.a_b.iter())
            .chain(floor.iter());
        for (o, v) in out.iter_mut().zip(values) {
            *o = *v;
        }
    }

    fn load_state(&mut self, state: &[f64]) -> Outcome {
        if state.len() != STATE_LEN {
            return Err(format!(
                "{} state values: expected {STATE_LEN}",
                state.len()
            ));
        }
        let (z, rest) = state.split_at(NSTATE);
        let (u, rest) = rest.split_at(NINPUT);
        let (du, rest) = rest.split_at(NINPUT);
        let (a_b, floor) = rest.split_at(2);
        self.seat
            .set_state(crate::model::StateVec::from_column_slice(z));
        for j in 0..NINPUT {
            self.seat.set_input(j, u[j]);
            self.seat.set_input_derivative(j, du[j]);
        }
        self.seat.set_input(2, a_b[0]);
        self.seat.set_input_derivative(2, a_b[1]);
        self.seat.set_floor([floor[0], floor[1]]);
        Ok(())
    }
}

#[cold]
fn step_error(seat: &Seat, e: StepError) -> String {
    let u = seat.inputs();
    match e {
        StepError::NonFinite if seat.input_mode() == InputMode::Acceleration => format!(
            "the state would become non-finite with a_b = {} m/s2 (input_mode = 2)",
            seat.input(2)
        ),
        StepError::NonFinite => format!(
            "the state would become non-finite with x_b = {} m, v_b = {} m/s",
            u[0], u[1]
        ),
        StepError::Discretisation(m) => format!("the exact discretisation failed: {m}"),
    }
}

fmi_export::export_fmu!(SeatModel);

#[cfg(test)]
mod tests {
    use super::*;

    /// The description's state vector (Model Exchange) is the model's `z = [x; v]`, in order,
    /// and each state's derivative is the next quantity of the same mass.
    #[test]
    fn the_described_states_are_the_models_state_vector() {
        let d = description::DESCRIPTION;
        assert_eq!(d.states.len(), NSTATE + NFLOOR);
        for (k, (&state, &der)) in d.states[NSTATE..]
            .iter()
            .zip(&d.derivatives[NSTATE..])
            .enumerate()
        {
            assert!(
                matches!(kind(state), Ok(Kind::Floor(f)) if f == k),
                "floor state {k}"
            );
            assert!(
                matches!(kind(der), Ok(Kind::Floor(f)) if f == k + 1),
                "floor derivative {k}"
            );
        }
        for (s, (&state, &der)) in d.states.iter().zip(d.derivatives).take(NSTATE).enumerate() {
            let (want_state, want_der) = if s < NDOF {
                (Output::X(s), Output::V(s))
            } else {
                (Output::V(s - NDOF), Output::A(s - NDOF))
            };
            assert!(
                matches!(kind(state), Ok(Kind::Output(o)) if o == want_state),
                "state {s}"
            );
            assert!(
                matches!(kind(der), Ok(Kind::Output(o)) if o == want_der),
                "derivative {s}"
            );
        }
    }

    /// The hot path's two compares name the inputs the generated table names.
    #[test]
    fn input_index_agrees_with_the_kinds() {
        for (vr, k) in description::KINDS.iter().enumerate() {
            let want = match k {
                Kind::Input(j) => Some(*j),
                _ => None,
            };
            assert_eq!(input_index(vr as u32), want, "vr {vr}");
        }
        assert_eq!(input_index(description::KINDS.len() as u32), None);
    }
}
