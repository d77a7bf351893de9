//! A study: which parameters over which bounds, on which floor, scored how, with which GA
//! settings and seed. Its defaults come from the FMU's own default studies, when it has them
//! (`resources/studies.toml`, read by the command line).

pub use crate::constraint::Constraint;
pub use crate::drive::{Binding, Drive, Setting};
use crate::ga::nsga2::Operators;
use crate::ga::Settings;
use crate::objective::Objective;
pub use crate::simulation::{Case, Simulation};
use serde::Serialize;

/// One optimised parameter and its bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamRange {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

impl ParamRange {
    /// `NAME=LO..HI`.
    pub fn parse(s: &str) -> Result<ParamRange, String> {
        let bad = |what: &str| {
            format!("--param \"{s}\": {what}; expected NAME=LO..HI, e.g. k=1000..80000")
        };
        let (name, range) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
        let (lo, hi) = range
            .split_once("..")
            .ok_or_else(|| bad("no '..' between the bounds"))?;
        let num = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        let (lo, hi) = match (num(lo), num(hi)) {
            (Some(l), Some(h)) => (l, h),
            _ => return Err(bad("a bound is not a finite number")),
        };
        if lo >= hi {
            return Err(bad(&format!(
                "lower bound {lo} is not below upper bound {hi}"
            )));
        }
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("no name"));
        }
        Ok(ParamRange {
            name: name.into(),
            lo,
            hi,
        })
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Study {
    pub name: String,
    /// The floor, inputs, held parameters, stop time and window of its simulations.
    #[serde(flatten, serialize_with = "crate::simulation::for_results")]
    pub simulation: Simulation,
    pub objective: Objective,
    /// The second and later objectives: with any, the study looks for the Pareto front of
    /// all of them with NSGA-II instead of minimising `objective` alone.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub further_objectives: Vec<Objective>,
    /// Every design must satisfy these (Deb's feasibility rules rank those that do not).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<Constraint>,
    pub params: Vec<ParamRange>,
    /// Communication step (s).
    pub step: f64,
    pub ga: Settings,
    /// NSGA-II's operators, for a study of several objectives.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nsga2: Option<Operators>,
    /// The hypervolume's reference point (one value per objective); `None`: from the first
    /// feasible front found ([`crate::ga::nsga2::Reference::FirstNadir`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hv_reference: Option<Vec<f64>>,
    pub seed: u64,
    /// A point to score beside the optimum (e.g. a published optimum).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// Refine the GA's optimum by Nelder–Mead ([`crate::refine`]), for a smooth objective.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub refine: bool,
    /// The load cases, each simulated for every candidate; none: the study's `simulation`
    /// is its one (unnamed) case.
    #[serde(
        skip_serializing_if = "Vec::is_empty",
        serialize_with = "crate::simulation::cases_for_results"
    )]
    pub cases: Vec<Case>,
    /// Published results to print beside ours, when the study is made of the settings they
    /// were published with (a study file's or the FMU's `[[published]]` table of its floor).
    #[serde(skip)]
    pub published: Option<crate::published::Published>,
}

/// A design scored beside the optimum found, e.g. a published one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reference {
    /// What it is, e.g. "the given reference design".
    pub label: String,
    /// One value per optimised parameter, in their order.
    pub params: Vec<f64>,
}

impl Study {
    /// Every objective, the first one first.
    pub fn objectives(&self) -> Vec<&Objective> {
        std::iter::once(&self.objective)
            .chain(&self.further_objectives)
            .collect()
    }

    /// Whether the study looks for a Pareto front (several objectives).
    pub fn is_pareto(&self) -> bool {
        !self.further_objectives.is_empty()
    }

    /// The simulations of one candidate: the load cases, or the study's own simulation as
    /// its one case (named "").
    pub fn simulations(&self) -> Vec<Case> {
        if !self.cases.is_empty() {
            return self.cases.clone();
        }
        vec![Case {
            name: String::new(),
            simulation: self.simulation.clone(),
        }]
    }

    /// Whether the study has named load cases.
    pub fn has_cases(&self) -> bool {
        !self.cases.is_empty()
    }

    /// Checks the window of every case: a positive step that divides a positive stop time.
    pub fn check_window(&self) -> Result<(), String> {
        for c in self.simulations() {
            c.simulation
                .check_window(self.step)
                .map_err(|e| c.named(e))?;
        }
        Ok(())
    }

    /// How the study drives the FMU besides the optimised parameters.
    pub fn drive(&self) -> Drive {
        self.simulation.drive()
    }

    /// Checks the inputs and held parameters against the excitation and the optimised
    /// parameters (what can be checked without the FMU).
    pub fn check_inputs(&self) -> Result<(), String> {
        let params: Vec<String> = self.params.iter().map(|p| p.name.clone()).collect();
        for c in self.simulations() {
            c.simulation
                .drive()
                .check(&params)
                .map_err(|e| c.named(e))?;
        }
        Ok(())
    }
}

pub use crate::simulation::whole_steps;
