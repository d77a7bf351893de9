//! One FMU instance of a model `M`: the model, its life-cycle phase, time, logger and FMU
//! states. Every method works on Rust values (slices, not pointers) and returns an
//! [`Outcome`]; [`crate::abi`] checks the calling sequence before and logs failures after.
#![forbid(unsafe_code)]

use crate::description::{Causality, Variability, Variable};
use crate::lifecycle::Phase;
use crate::logger::Logger;
use crate::model::{Model, Stage};
use crate::states::{self, Clock, Registry, Snapshot, TIME_TOL};
use crate::Num;
use fmi_sys::fmi2 as sys;

/// Why a call did not succeed: the status to return and the message to log. Boxed, so that
/// an [`Outcome`] is one pointer and the hot path's `Ok` costs a register, not a copy.
#[derive(Debug)]
pub struct Failure(Box<Refusal>);

#[derive(Debug)]
struct Refusal {
    status: sys::fmi2Status,
    message: String,
}

impl Failure {
    #[cold]
    pub fn error(message: impl Into<String>) -> Self {
        Failure(Box::new(Refusal {
            status: sys::fmi2Status_fmi2Error,
            message: message.into(),
        }))
    }

    #[cold]
    pub fn discard(message: impl Into<String>) -> Self {
        Failure(Box::new(Refusal {
            status: sys::fmi2Status_fmi2Discard,
            message: message.into(),
        }))
    }

    pub fn status(&self) -> sys::fmi2Status {
        self.0.status
    }

    pub fn message(&self) -> &str {
        &self.0.message
    }
}

pub type Outcome<T = ()> = Result<T, Failure>;

pub struct Instance<M: Model> {
    pub log: Logger,
    pub phase: Phase,
    /// Instantiated as `fmi2ModelExchange` (else Co-Simulation).
    pub model_exchange: bool,
    /// Instantiated through the FMI 3.0 API (`fmi3Instantiate...`).
    pub fmi3: bool,
    logging_on: bool,
    model: M,
    clock: Clock,
    states: Registry<M>,
}

#[cold]
fn unknown<M: Model>(vr: u32) -> Failure {
    Failure::error(format!(
        "unknown value reference {vr}: this FMU's Real variables are 0..={}",
        M::DESCRIPTION.variables.len().saturating_sub(1)
    ))
}

/// Every value reference known: one comparison each, no branch per value, the message only
/// on failure.
#[inline]
fn known<M: Model>(vrs: &[u32]) -> Outcome {
    let n = M::DESCRIPTION.variables.len();
    if vrs.iter().fold(true, |ok, &vr| ok & ((vr as usize) < n)) {
        return Ok(());
    }
    let vr = vrs
        .iter()
        .find(|&&vr| vr as usize >= n)
        .copied()
        .unwrap_or(0);
    Err(unknown::<M>(vr))
}

#[inline]
fn variable<M: Model>(vr: u32) -> Outcome<&'static Variable> {
    M::DESCRIPTION.variable(vr).ok_or_else(|| unknown::<M>(vr))
}

/// Every value reference known; the variables found are of `want` causality.
fn all_of<M: Model>(vrs: &[u32], want: Causality, what: &str) -> Outcome {
    for &vr in vrs {
        let v = variable::<M>(vr)?;
        if v.causality != want {
            return Err(Failure::error(format!(
                "{} (vr {vr}) is not {}: {what}",
                v.name,
                want.with_article()
            )));
        }
    }
    Ok(())
}

fn finite(name: &str, value: f64) -> Outcome {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "{name} = {value}: expected a finite value"
        )))
    }
}

/// The model's message as an fmi2Error.
#[cold]
fn model_error(e: String) -> Failure {
    Failure::error(e)
}

fn fresh<M: Model>() -> Outcome<M> {
    M::new().map_err(|e| Failure::error(format!("the model cannot start: {e}")))
}

impl<M: Model> Instance<M> {
    pub fn new(log: Logger, logging_on: bool, model_exchange: bool) -> Outcome<Self> {
        Ok(Instance {
            log,
            phase: Phase::Instantiated,
            model_exchange,
            fmi3: false,
            logging_on,
            model: fresh()?,
            clock: Clock {
                phase: Phase::Instantiated,
                start_time: 0.0,
                time: 0.0,
                stop_time: None,
            },
            states: Registry::new(),
        })
    }

    /// Back to the state `fmi2Instantiate` left: start values, logging as it was asked for.
    /// FMU states the master holds stay valid (the standard lets it restore one after a reset).
    pub fn reset(&mut self) -> Outcome {
        self.model
            .reset()
            .map_err(|e| Failure::error(format!("the model cannot start: {e}")))?;
        self.phase = Phase::Instantiated;
        self.clock.start_time = 0.0;
        self.clock.time = 0.0;
        self.clock.stop_time = None;
        self.log.set(self.logging_on, &[]).map_err(Failure::error)
    }

    /// The phase's name in this instance's FMI version.
    pub fn phase_name(&self) -> &'static str {
        if self.fmi3 {
            self.phase.name3()
        } else {
            self.phase.name()
        }
    }

    /// The model's value of the variable at `vr` (any causality), checked finite.
    pub fn value(&self, vr: u32) -> Outcome<f64> {
        let mut v = [0.0];
        self.get_real(&[vr], &mut v)?;
        Ok(v[0])
    }

    /// `fmi3GetAdjointDerivative`: `sensitivity_j = Σ_i seed_i ∂unknown_i/∂known_j`, from
    /// the directional derivatives, one known at a time.
    pub fn adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Outcome {
        let mut column = vec![0.0; unknowns.len()];
        for (j, &k) in knowns.iter().enumerate() {
            self.directional_derivative(unknowns, &[k], &[1.0], &mut column)?;
            for &s in seed {
                finite("seed", s)?;
            }
            sensitivity[j] = column.iter().zip(seed).map(|(c, s)| c * s).sum();
        }
        Ok(())
    }

    #[inline]
    fn stage(&self) -> Stage {
        match self.phase {
            Phase::Instantiated | Phase::InitializationMode => Stage::Initialization,
            _ => Stage::Simulation,
        }
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        finite("startTime", start)?;
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(Failure::error(format!(
                    "stopTime = {stop} s: expected a finite time >= startTime = {start} s"
                )));
            }
        }
        self.clock.start_time = start;
        self.clock.time = start;
        self.clock.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.model
            .enter_initialization_mode()
            .map_err(model_error)?;
        self.phase = Phase::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.model.exit_initialization_mode().map_err(model_error)?;
        self.phase = if self.model_exchange {
            Phase::EventMode
        } else {
            Phase::StepComplete
        };
        Ok(())
    }

    pub fn terminate(&mut self) -> Outcome {
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Sets all values or none: each is checked against the description (settable now,
    /// finite, in range), then the model sets them. The usual case, every value acceptable,
    /// costs three compares a value against the dense [`crate::SetRule`] table; any other
    /// takes [`Instance::set_real_checked`], which finds and names what is wrong. Inlined
    /// into `fmi2SetReal`: a master calls it at every step.
    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        let stage = self.stage();
        let bit = match (stage, self.phase) {
            (Stage::Initialization, _) => crate::SetRule::INITIALIZATION,
            (_, Phase::ContinuousTimeMode) => crate::SetRule::CONTINUOUS_TIME,
            _ => crate::SetRule::SIMULATION,
        };
        let rules = M::DESCRIPTION.set_rules;
        // A refusal leaves at once for the full path (the branches are never taken while a
        // master sets acceptable values, so they cost less than folding the verdicts).
        if vrs.len() != values.len() {
            return self.set_real_checked(vrs, values, stage);
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            match rules.get(vr as usize) {
                Some(r) if r.accepts(bit, value) => {}
                _ => return self.set_real_checked(vrs, values, stage),
            }
        }
        self.model.set_real(vrs, values, stage).map_err(model_error)
    }

    /// [`Instance::set_real`] with each check made and named in turn.
    #[cold]
    #[inline(never)]
    fn set_real_checked(&mut self, vrs: &[u32], values: &[f64], stage: Stage) -> Outcome {
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = variable::<M>(vr)?;
            match v.causality {
                Causality::Input => {}
                Causality::Parameter => {
                    if self.phase == Phase::ContinuousTimeMode {
                        return Err(Failure::error(format!(
                            "{} is a parameter: in ContinuousTimeMode only inputs can be set; \
                             a tunable parameter changes at an event (fmi2EnterEventMode first, \
                             tried {value})",
                            v.name
                        )));
                    }
                    if v.variability == Variability::Fixed && stage == Stage::Simulation {
                        return Err(Failure::error(format!(
                            "{} is a fixed parameter: it can be set only before \
                             fmi2ExitInitializationMode, not in {} (tried {value})",
                            v.name,
                            self.phase_name()
                        )));
                    }
                }
                c => {
                    return Err(Failure::error(format!(
                        "{} is {}: it cannot be set (tried {value})",
                        v.name,
                        c.with_article()
                    )))
                }
            }
            v.check(value).map_err(Failure::error)?;
        }
        self.model.set_real(vrs, values, stage).map_err(model_error)
    }

    /// Gets the values in one pass: each value reference checked, its value got from the
    /// model, and its finiteness folded in without a branch (`|v| <= f64::MAX` is false for
    /// NaN and ±inf); one that is not finite (a state grown past `f64`) is an error.
    #[inline]
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Outcome {
        let (n, stage) = (M::DESCRIPTION.variables.len(), self.stage());
        let mut finite = true;
        for (&vr, out) in vrs.iter().zip(values.iter_mut()) {
            if vr as usize >= n {
                return Err(unknown::<M>(vr));
            }
            let v = self.model.get_real(vr, stage).map_err(model_error)?;
            finite &= v.abs() <= f64::MAX;
            *out = v;
        }
        if finite {
            return Ok(());
        }
        Err(self.not_finite(vrs, values))
    }

    /// Every value finite, or an error naming the first that is not (off the hot path). The
    /// test has no branch per value (`|v| <= f64::MAX` is false for NaN and ±inf), so it
    /// vectorises.
    #[inline]
    fn all_finite(&self, vrs: &[u32], values: &[f64]) -> Outcome {
        if values.iter().fold(true, |ok, v| ok & (v.abs() <= f64::MAX)) {
            return Ok(());
        }
        Err(self.not_finite(vrs, values))
    }

    #[cold]
    #[inline(never)]
    fn not_finite(&self, vrs: &[u32], values: &[f64]) -> Failure {
        let i = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
        let (vr, value) = (vrs.get(i).copied().unwrap_or(0), values[i]);
        let name = M::DESCRIPTION.variable(vr).map_or("?", |v| v.name);
        Failure::error(format!(
            "{name} = {value} at t = {} s: the value is not finite (inputs too large for the \
             model); fmi2Reset or fmi2SetFMUstate recover the instance",
            self.clock.time
        ))
    }

    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        if !M::DESCRIPTION.capabilities.can_interpolate_inputs {
            return Err(Failure::error(
                "this FMU does not interpolate inputs (canInterpolateInputs=\"false\")",
            ));
        }
        // A master's every step: inputs, orders from 1, finite values. The first doubt leaves
        // for the checks below, which name what is wrong.
        let fine = vrs
            .iter()
            .zip(orders)
            .zip(values)
            .all(|((&vr, &order), &value)| {
                order >= 1
                    && value.is_finite()
                    && M::DESCRIPTION
                        .variable(vr)
                        .is_some_and(|v| v.causality == Causality::Input)
            });
        if fine && vrs.len() == orders.len() && vrs.len() == values.len() {
            return self
                .model
                .set_input_derivatives(vrs, orders, values)
                .map_err(model_error);
        }
        all_of::<M>(vrs, Causality::Input, "only inputs have input derivatives")?;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let name = M::DESCRIPTION.variable(vr).map_or("?", |v| v.name);
            if order < 1 {
                return Err(Failure::error(format!(
                    "derivative order {order} for {name}: expected 1 or more"
                )));
            }
            finite(name, value)?;
        }
        self.model
            .set_input_derivatives(vrs, orders, values)
            .map_err(model_error)
    }

    pub fn get_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Outcome {
        all_of::<M>(
            vrs,
            Causality::Output,
            "output derivatives are given for outputs only",
        )?;
        let max = M::DESCRIPTION.capabilities.max_output_derivative_order as i32;
        for (&vr, &order) in vrs.iter().zip(orders) {
            if !(1..=max).contains(&order) {
                let name = M::DESCRIPTION.variable(vr).map_or("?", |v| v.name);
                let expected = match max {
                    0 => "none: this FMU gives no output derivatives".to_string(),
                    1 => "1".to_string(),
                    2 => "1 or 2".to_string(),
                    m => format!("1 to {m}"),
                };
                return Err(Failure::error(format!(
                    "derivative order {order} for {name}: expected {expected} \
                     (maxOutputDerivativeOrder)"
                )));
            }
        }
        self.model
            .get_output_derivatives(vrs, orders, values)
            .map_err(model_error)?;
        self.all_finite(vrs, values)
    }

    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Outcome {
        if !M::DESCRIPTION.capabilities.provides_directional_derivative {
            return Err(Failure::error(
                "this FMU gives no directional derivatives (providesDirectionalDerivative=\"false\")",
            ));
        }
        known::<M>(unknowns)?;
        known::<M>(knowns)?;
        self.knowns_allowed(knowns)?;
        for (&vr, &dv) in knowns.iter().zip(dv_known) {
            finite(M::DESCRIPTION.variables[vr as usize].name, dv)?;
        }
        self.model
            .directional_derivative(unknowns, knowns, dv_known, dv_unknown, self.stage())
            .map_err(model_error)?;
        self.all_finite(unknowns, dv_unknown)
    }

    /// The knowns of a directional derivative: inputs, and in Model Exchange the continuous
    /// states too (so a master reads `A`, `B`, `C`, `D`).
    fn knowns_allowed(&self, knowns: &[u32]) -> Outcome {
        for &vr in knowns {
            let v = &M::DESCRIPTION.variables[vr as usize];
            let state = M::DESCRIPTION.states.contains(&vr);
            if v.causality == Causality::Input || (self.model_exchange && state) {
                continue;
            }
            let allowed = if self.model_exchange {
                "inputs and continuous states"
            } else if state {
                "inputs (a continuous state is a known in Model Exchange only)"
            } else {
                "inputs"
            };
            return Err(Failure::error(format!(
                "{} (vr {vr}) is {}, not a known: directional derivatives are with respect to {allowed}",
                v.name,
                v.causality.with_article()
            )));
        }
        Ok(())
    }

    // ---- Model Exchange ------------------------------------------------------------------

    /// Model Exchange's functions are refused by a Co-Simulation instance, also in the
    /// states both interfaces share (initialisation, Terminated).
    fn me_only(&self) -> Outcome {
        if self.model_exchange {
            Ok(())
        } else {
            Err(Failure::error(
                "a Co-Simulation instance has no continuous states, derivatives or event \
                 indicators: instantiate for Model Exchange to use them",
            ))
        }
    }

    fn states_len(&self, n: usize, what: &str) -> Outcome {
        self.me_only()?;
        let want = M::DESCRIPTION.states.len();
        if n == want {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "{what} = {n}: this FMU has {want} continuous states"
            )))
        }
    }

    /// `fmi2SetTime`: any finite time from startTime on (a solver may go back within a step).
    pub fn set_time(&mut self, t: f64) -> Outcome {
        self.me_only()?;
        let start = self.clock.start_time;
        if !(t.is_finite() && t >= start - TIME_TOL * (1.0 + start.abs())) {
            return Err(Failure::error(format!(
                "time = {t} s: expected a finite time >= startTime = {start} s"
            )));
        }
        self.model.set_time(t).map_err(model_error)?;
        self.clock.time = t;
        Ok(())
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        self.states_len(x.len(), "nx")?;
        for (&vr, &value) in M::DESCRIPTION.states.iter().zip(x) {
            finite(M::DESCRIPTION.variables[vr as usize].name, value)?;
        }
        self.model.set_continuous_states(x).map_err(model_error)
    }

    /// The values of the variables `vrs` (states or derivatives) into `out`, checked finite.
    fn get_listed(&self, vrs: &'static [u32], out: &mut [f64], what: &str) -> Outcome {
        self.states_len(out.len(), what)?;
        self.get_real(vrs, out)
    }

    pub fn get_continuous_states(&self, x: &mut [f64]) -> Outcome {
        self.get_listed(M::DESCRIPTION.states, x, "nx")
    }

    pub fn get_derivatives(&self, dx: &mut [f64]) -> Outcome {
        self.get_listed(M::DESCRIPTION.derivatives, dx, "nx")
    }

    /// The states' nominal values from the model description (1 where it gives none).
    pub fn get_nominals(&self, x_nominal: &mut [f64]) -> Outcome {
        self.states_len(x_nominal.len(), "nx")?;
        for (&vr, out) in M::DESCRIPTION.states.iter().zip(x_nominal) {
            *out = M::DESCRIPTION.variables[vr as usize].nominal.unwrap_or(1.0);
        }
        Ok(())
    }

    pub fn get_event_indicators(&self, n: usize) -> Outcome {
        self.me_only()?;
        if n == 0 {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "ni = {n}: this FMU has no event indicators (numberOfEventIndicators=\"0\")"
            )))
        }
    }

    pub fn enter_event_mode(&mut self) -> Outcome {
        self.me_only()?;
        self.phase = Phase::EventMode;
        Ok(())
    }

    pub fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.me_only()?;
        self.phase = Phase::ContinuousTimeMode;
        Ok(())
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        // A finite MAX_STEP bounds h on its own (the test is made at compile time).
        if !(h > 0.0 && h <= M::MAX_STEP && (M::MAX_STEP.is_finite() || h.is_finite())) {
            return Err(self.bad_step(h));
        }
        // The clock's time is finite, so an infinite t is off by infinity, and a NaN one
        // (one unordered compare, with the other) is refused too.
        let now = self.clock.time;
        let off = (t - now).abs();
        if off > TIME_TOL * (1.0 + now.abs()) || off.is_nan() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t} s, but the FMU is at t = {now} s"
            )));
        }
        if let Some(stop) = self.clock.stop_time {
            if t + h > stop + TIME_TOL * (1.0 + stop.abs()) {
                return Err(Failure::error(format!(
                    "step from t = {t} s by {h} s would pass stopTime = {stop} s"
                )));
            }
        }
        if let Err(e) = self.model.do_step(h) {
            self.phase = Phase::Error;
            return Err(Failure::error(format!(
                "step from t = {t} s by {h} s failed: {e}; the FMU stays at t = {t} s in the \
                 Error state (fmi2Reset or fmi2SetFMUstate recover it)"
            )));
        }
        self.clock.time = t + h;
        Ok(())
    }

    #[cold]
    fn bad_step(&self, h: f64) -> Failure {
        let max = if M::MAX_STEP.is_finite() {
            format!(
                " and <= {} s (the largest step this model takes)",
                Num(M::MAX_STEP)
            )
        } else {
            String::new()
        };
        Failure::error(format!(
            "communicationStepSize = {h} s: expected a finite step > 0{max}"
        ))
    }

    pub fn time(&self) -> f64 {
        self.clock.time
    }

    fn snapshot(&self) -> Snapshot<M> {
        let clock = Clock {
            phase: self.phase,
            ..self.clock
        };
        Snapshot::new(clock, self.model.clone())
    }

    /// `fmi2GetFMUstate`: into the state `*state` names, or a new one.
    pub fn get_state(&mut self, state: &mut sys::fmi2FMUstate) -> Outcome {
        if state.is_null() {
            *state = self.states.insert(self.snapshot());
        } else {
            let snap = self.snapshot();
            *self.states.get_mut(*state).map_err(Failure::error)? = snap;
        }
        Ok(())
    }

    /// The phases this instance's interface has: an FMU state of a Co-Simulation instance
    /// cannot be taken up by a Model Exchange one, nor the other way round.
    fn interface_has(&self, phase: Phase) -> Outcome {
        let (mask, kind) = if self.model_exchange {
            (crate::lifecycle::MODEL_EXCHANGE_PHASES, "Model Exchange")
        } else {
            (crate::lifecycle::CO_SIMULATION_PHASES, "Co-Simulation")
        };
        if mask.allows(phase) {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "the FMU state is in phase {}, which a {kind} instance never is: it was taken \
                 from an instance of the other interface",
                phase.name()
            )))
        }
    }

    pub fn set_state(&mut self, state: sys::fmi2FMUstate) -> Outcome {
        let s = self.states.get(state).map_err(Failure::error)?;
        self.interface_has(s.clock.phase)?;
        self.phase = s.clock.phase;
        self.clock = s.clock;
        self.model = s.model.clone();
        Ok(())
    }

    pub fn free_state(&mut self, state: &mut sys::fmi2FMUstate) -> Outcome {
        if !state.is_null() {
            self.states.remove(*state).map_err(Failure::error)?;
            *state = std::ptr::null_mut();
        }
        Ok(())
    }

    pub fn serialized_size(&self, state: sys::fmi2FMUstate) -> Outcome<usize> {
        self.states.get(state).map_err(Failure::error)?;
        Ok(states::serialized_size::<M>())
    }

    pub fn serialize(&self, state: sys::fmi2FMUstate, buf: &mut [u8]) -> Outcome {
        let s = self.states.get(state).map_err(Failure::error)?;
        let size = states::serialized_size::<M>();
        if buf.len() < size {
            return Err(Failure::error(format!(
                "size = {} bytes: expected {size} (fmi2SerializedFMUstateSize)",
                buf.len()
            )));
        }
        let bytes = states::serialize(s).map_err(Failure::error)?;
        buf[..size].copy_from_slice(&bytes);
        Ok(())
    }

    /// A checked state from bytes, into `*state` (an existing one of ours) or a new one. On
    /// error nothing changes.
    pub fn deserialize(&mut self, bytes: &[u8], state: &mut sys::fmi2FMUstate) -> Outcome {
        if !state.is_null() {
            self.states.get(*state).map_err(Failure::error)?;
        }
        let snap = states::deserialize::<M>(bytes).map_err(Failure::error)?;
        self.interface_has(snap.clock.phase)?;
        if state.is_null() {
            *state = self.states.insert(snap);
        } else {
            *self.states.get_mut(*state).map_err(Failure::error)? = snap;
        }
        Ok(())
    }

    /// FMU states this instance holds.
    pub fn states_held(&self) -> usize {
        self.states.len()
    }
}
