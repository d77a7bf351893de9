//! The settings of one simulation besides the candidate's parameters: the floor, the inputs
//! it drives, the parameters held, the stop time and the metrics' window. Plain data,
//! serialisable both ways (a worker gets it inside [`crate::resolved::ResolvedStudy`]).

use crate::drive::{Binding, Drive, Setting};
use crate::excitation::Excitation;
use crate::expr::Window;
use serde::{Deserialize, Serialize};

/// How one simulation of a candidate is set up. A [`crate::study::Study`] holds one; load
/// cases (several simulations per candidate, each scored) make that a list of these, so
/// anything that differs between two simulations of the same candidate belongs here and
/// not in the study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    pub excitation: Excitation,
    /// The FMU inputs bound (by the flags, a study file or the FMU's default studies); any
    /// other input keeps its start value.
    pub inputs: Vec<Binding>,
    /// Parameters held at a value, set before initialisation.
    pub set: Vec<Setting>,
    /// End of the window (s); it starts at 0.
    pub stop_time: f64,
    /// The window of every metric (s), `0..stop_time` unless narrowed.
    pub window: Window,
    /// Measured data, whose columns expressions read as `data.NAME` or `FILE.NAME` (it
    /// travels as its samples).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub data: Vec<crate::data::Data>,
}

/// One load case: a name and a simulation setting (its keys are the study's own).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub name: String,
    pub simulation: Simulation,
}

impl Case {
    /// `case NAME: MESSAGE`, or the message alone for a study's unnamed case.
    pub fn named(&self, e: String) -> String {
        if self.name.is_empty() {
            e
        } else {
            format!("case {}: {e}", self.name)
        }
    }
}

impl Simulation {
    /// How the simulation drives the FMU besides the optimised parameters.
    pub fn drive(&self) -> Drive {
        Drive {
            inputs: self.inputs.clone(),
            set: self.set.clone(),
            floor: self.excitation != Excitation::None,
        }
    }

    /// Checks the window against communication step `step` (s): a positive step that
    /// divides a positive stop time, within a CSV floor's times.
    pub fn check_window(&self, step: f64) -> Result<(), String> {
        if !(step.is_finite() && step > 0.0) {
            return Err(format!("--step {step}: expected a finite step > 0 s"));
        }
        if !(self.stop_time.is_finite() && self.stop_time > 0.0) {
            return Err(format!(
                "--stop-time {}: expected a finite time > 0 s",
                self.stop_time
            ));
        }
        if let (Excitation::Csv { path, t, .. }, Some(last)) =
            (&self.excitation, self.excitation.last_time())
        {
            if self.stop_time > last + 1e-9 * last.abs().max(1.0) {
                return Err(format!(
                    "--stop-time {} s is past the end of {} (last time {} s)",
                    self.stop_time,
                    path.display(),
                    crate::table::show(last)
                ));
            }
            if t[0] > 1e-12 {
                return Err(format!(
                    "{} starts at {} s: expected its first time at 0 s (the window starts at 0)",
                    path.display(),
                    crate::table::show(t[0])
                ));
            }
        }
        if !whole_steps(self.stop_time, step) {
            return Err(format!(
                "--stop-time {} is not a whole number of --step {step}: expected stop = n·step",
                self.stop_time
            ));
        }
        self.window
            .check(self.stop_time)
            .map_err(|e| format!("--window {}..{}: {e}", self.window.from, self.window.to))
    }
}

/// Whether `stop` is a whole number (at least 1) of steps `step`.
pub fn whole_steps(stop: f64, step: f64) -> bool {
    let n = (stop / step).round();
    n >= 1.0 && (n * step - stop).abs() <= 1e-9 * stop
}

/// The simulation as a finished study's results give it: the floor described in words.
pub(crate) fn for_results<S: serde::Serializer>(sim: &Simulation, s: S) -> Result<S::Ok, S::Error> {
    described(sim).serialize(s)
}

#[derive(Serialize)]
struct Described<'a> {
    excitation: String,
    inputs: &'a [Binding],
    set: &'a [Setting],
    stop_time: f64,
    window: Window,
    /// The data files by path.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    data: Vec<String>,
}

fn described(sim: &Simulation) -> Described<'_> {
    Described {
        excitation: sim.excitation.describe(),
        inputs: &sim.inputs,
        set: &sim.set,
        stop_time: sim.stop_time,
        window: sim.window,
        data: sim
            .data
            .iter()
            .map(|d| d.path.display().to_string())
            .collect(),
    }
}

/// The load cases as a finished study's results give them: each its name and simulation
/// described as [`for_results`] does.
pub(crate) fn cases_for_results<S: serde::Serializer>(
    cases: &[Case],
    s: S,
) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct Named<'a> {
        name: &'a str,
        #[serde(flatten)]
        simulation: Described<'a>,
    }
    s.collect_seq(cases.iter().map(|c| Named {
        name: &c.name,
        simulation: described(&c.simulation),
    }))
}
