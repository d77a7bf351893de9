//! One FMU instance: the model, its life-cycle phase, time and logger. Every method works on
//! Rust values (slices, not pointers) and returns an [`Outcome`]; `exports` logs failures.
#![forbid(unsafe_code)]

use super::lifecycle::Phase;
use super::logger::Logger;
use super::snapshot::Snapshot;
use crate::description::{self, start_params, Kind, Variability, Variable, START_INPUTS};
use crate::model::{check_value, Output, Seat};
use fmi_sys::fmi2 as sys;

/// Why a call did not succeed: the status to return and the message to log.
#[derive(Debug)]
pub struct Failure {
    pub status: sys::fmi2Status,
    pub message: String,
}

impl Failure {
    pub fn error(message: impl Into<String>) -> Self {
        Failure {
            status: sys::fmi2Status_fmi2Error,
            message: message.into(),
        }
    }

    pub fn discard(message: impl Into<String>) -> Self {
        Failure {
            status: sys::fmi2Status_fmi2Discard,
            message: message.into(),
        }
    }
}

pub type Outcome<T = ()> = Result<T, Failure>;

/// Relative tolerance on communication points: masters compute them as `t0 + n·h` or `t + h`.
const TIME_TOL: f64 = 1e-9;

pub struct Instance {
    pub log: Logger,
    pub phase: Phase,
    logging_on: bool,
    seat: Seat,
    /// Current communication point (s).
    time: f64,
    stop_time: Option<f64>,
}

fn fresh_seat() -> Seat {
    let mut seat = Seat::new(start_params()).expect("modelDescription start values are valid");
    for (j, v) in START_INPUTS.into_iter().enumerate() {
        seat.set_input(j, v);
    }
    seat.settle();
    seat
}

fn variable(vr: u32) -> Outcome<&'static Variable> {
    description::variable(vr).ok_or_else(|| unknown(vr))
}

#[cold]
fn unknown(vr: u32) -> Failure {
    Failure::error(format!(
        "unknown value reference {vr}: this FMU's Real variables are 0..={}",
        description::VARIABLES.len() - 1
    ))
}

/// The variable `vr` if it is of the kind `pick` accepts (named `kind` in the message).
fn of_kind<T>(
    vr: u32,
    kind: &str,
    what: &str,
    pick: fn(Kind) -> Option<T>,
) -> Outcome<(T, &'static str)> {
    let v = variable(vr)?;
    pick(v.kind)
        .map(|t| (t, v.name))
        .ok_or_else(|| Failure::error(format!("{} (vr {vr}) is not an {kind}: {what}", v.name)))
}

fn output(vr: u32, what: &str) -> Outcome<(Output, &'static str)> {
    of_kind(vr, "output", what, |k| match k {
        Kind::Output(o) => Some(o),
        _ => None,
    })
}

fn input(vr: u32, what: &str) -> Outcome<(usize, &'static str)> {
    of_kind(vr, "input", what, |k| match k {
        Kind::Input(j) => Some(j),
        _ => None,
    })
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

impl Instance {
    pub fn new(log: Logger, logging_on: bool) -> Self {
        Instance {
            log,
            phase: Phase::Instantiated,
            logging_on,
            seat: fresh_seat(),
            time: 0.0,
            stop_time: None,
        }
    }

    /// Back to the state `fmi2Instantiate` left: start values, logging as it was asked for.
    pub fn reset(&mut self) -> Outcome {
        self.phase = Phase::Instantiated;
        self.seat = fresh_seat();
        self.time = 0.0;
        self.stop_time = None;
        self.log.set(self.logging_on, &[]).map_err(Failure::error)
    }

    /// Before the simulation runs, the state follows the floor (at rest at equilibrium).
    fn settled(&self) -> bool {
        matches!(self.phase, Phase::Instantiated | Phase::InitializationMode)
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
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Outcome {
        self.phase = Phase::InitializationMode;
        self.seat.settle();
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Outcome {
        self.seat.settle();
        self.phase = Phase::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> Outcome {
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Sets all values or none: every value is checked before any is applied. One pass:
    /// values are staged (inputs in place, parameters in a copy made only when one is set).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        let mut inputs = [None; 2];
        let mut params = None;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = variable(vr)?;
            finite(v.name, value)?;
            match v.kind {
                Kind::Input(j) => inputs[j] = Some(value),
                Kind::Param { set, .. } => {
                    if v.variability == Variability::Fixed && !self.settled() {
                        return Err(Failure::error(format!(
                            "{} is a fixed parameter: it can be set only before \
                             fmi2ExitInitializationMode, not in {} (tried {value})",
                            v.name,
                            self.phase.name()
                        )));
                    }
                    check_value(v.name, value).map_err(|e| Failure::error(e.to_string()))?;
                    set(params.get_or_insert(*self.seat.params()), value);
                }
                Kind::Output(_) => {
                    return Err(Failure::error(format!(
                        "{} is an output: it cannot be set (tried {value})",
                        v.name
                    )))
                }
            }
        }
        if let Some(params) = params {
            self.seat
                .set_params(params)
                .map_err(|e| Failure::error(e.to_string()))?;
        }
        for (j, v) in inputs.into_iter().enumerate() {
            if let Some(v) = v {
                self.seat.set_input(j, v);
            }
        }
        if self.settled() {
            self.seat.settle();
        }
        Ok(())
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Outcome {
        for (&vr, value) in vrs.iter().zip(values) {
            *value = match variable(vr)?.kind {
                Kind::Param { get, .. } => get(self.seat.params()),
                Kind::Input(j) => self.seat.inputs()[j],
                Kind::Output(o) => self.seat.output(o),
            };
        }
        Ok(())
    }

    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Outcome {
        let mut staged = [None; 2];
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let (j, name) = input(vr, "only inputs have input derivatives")?;
            if order != 1 {
                return Err(Failure::error(format!(
                    "derivative order {order} for {name}: this FMU interpolates inputs to \
                     first order, so expected order 1"
                )));
            }
            finite(name, value)?;
            staged[j] = Some(value);
        }
        for (j, v) in staged.into_iter().enumerate() {
            if let Some(v) = v {
                self.seat.set_input_derivative(j, v);
            }
        }
        Ok(())
    }

    pub fn get_output_derivatives(
        &self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Outcome {
        for ((&vr, &order), value) in vrs.iter().zip(orders).zip(values) {
            let (o, name) = output(vr, "output derivatives are given for outputs only")?;
            if !(1..=2).contains(&order) {
                return Err(Failure::error(format!(
                    "derivative order {order} for {name}: expected 1 or 2 (maxOutputDerivativeOrder)"
                )));
            }
            *value = self.seat.output_derivative(o, order as u32);
        }
        Ok(())
    }

    /// `dvUnknown = (∂outputs/∂inputs) dvKnown`.
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Outcome {
        let knowns = knowns
            .iter()
            .map(|&vr| {
                input(
                    vr,
                    "directional derivatives are with respect to inputs x_b, v_b",
                )
            })
            .collect::<Outcome<Vec<_>>>()?;
        for (&vr, out) in unknowns.iter().zip(dv_unknown) {
            let (o, _) = output(vr, "directional derivatives are of outputs")?;
            *out = knowns
                .iter()
                .zip(dv_known)
                .map(|(&(j, _), dv)| self.seat.output_gain(o, j, self.settled()) * dv)
                .sum();
        }
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::error(format!(
                "communicationStepSize = {h} s: expected a finite step > 0"
            )));
        }
        if !t.is_finite() || (t - self.time).abs() > TIME_TOL * (1.0 + self.time.abs()) {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t} s, but the FMU is at t = {} s",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOL * (1.0 + stop.abs()) {
                return Err(Failure::error(format!(
                    "step from t = {t} s by {h} s would pass stopTime = {stop} s"
                )));
            }
        }
        if self.seat.step(h).is_err() {
            self.phase = Phase::Error;
            let u = self.seat.inputs();
            return Err(Failure::error(format!(
                "the state became non-finite stepping from t = {t} s by {h} s with x_b = {} m, \
                 v_b = {} m/s; the FMU stays at t = {t} s",
                u[0], u[1]
            )));
        }
        self.time = t + h;
        Ok(())
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot::new(self.phase, self.time, self.stop_time, self.seat.clone())
    }

    pub fn restore(&mut self, s: &Snapshot) {
        self.phase = s.phase;
        self.time = s.time;
        self.stop_time = s.stop_time;
        self.seat = s.seat.clone();
    }
}
