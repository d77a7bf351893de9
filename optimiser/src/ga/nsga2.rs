//! NSGA-II (Deb, Pratap, Agarwal, Meyarivan 2002) for several objectives, generic like
//! [`super::Ga`]: it proposes candidates and is told each one's objectives and total
//! constraint violation, through the [`Algorithm`] interface the GA shares.
//!
//! One generation: binary tournaments by the crowded comparison (front first, then crowding
//! distance; fronts come from constraint domination, so Deb's feasibility rules hold) pick
//! the parents; simulated binary crossover (Deb & Agrawal 1995, bounded form) with
//! probability `crossover_probability` makes two children per pair; polynomial mutation
//! (Deb & Goyal 1996, bounded form) changes each gene with probability
//! `mutation_probability` (default 1/n); parents and children together are sorted into
//! fronts and the best `population` survive, the last front cut by crowding distance.
//! The run ends at the generation limit.
//!
//! Beside the population, an archive keeps every feasible design evaluated that no other
//! evaluated design dominates: the front reported is the archive, so a good design found
//! early and crowded out later is not lost (the population alone holds at most `population`
//! points of the front).

use super::algorithm::Algorithm;
use super::executor::Executor;
use super::pareto::{self, constrained_dominates};
use super::rng::{Rng, RngState};
use super::{check, Bounds, SettingError, Termination};
use serde::{Deserialize, Serialize};

/// NSGA-II's operator settings (the population and the generation limit are the GA's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Operators {
    /// SBX distribution index η_c: larger keeps children nearer their parents.
    pub crossover_eta: f64,
    /// Probability that a pair of parents is crossed (else copied).
    pub crossover_probability: f64,
    /// Polynomial mutation distribution index η_m.
    pub mutation_eta: f64,
    /// Per-gene mutation probability; `None`: 1/n for n variables.
    pub mutation_probability: Option<f64>,
}

impl Default for Operators {
    fn default() -> Self {
        Operators {
            crossover_eta: 15.0,
            crossover_probability: 0.9,
            mutation_eta: 20.0,
            mutation_probability: None,
        }
    }
}

impl Operators {
    pub fn validate(&self) -> Result<(), SettingError> {
        for (name, v) in [
            ("crossover-eta", self.crossover_eta),
            ("mutation-eta", self.mutation_eta),
        ] {
            check(v.is_finite() && v >= 0.0, name, v, "a finite index >= 0")?;
        }
        let p = self.crossover_probability;
        check(
            (0.0..=1.0).contains(&p),
            "crossover-probability",
            p,
            "a probability in [0, 1]",
        )?;
        if let Some(p) = self.mutation_probability {
            check(
                (0.0..=1.0).contains(&p),
                "mutation-probability",
                p,
                "a probability in [0, 1]",
            )?;
        }
        Ok(())
    }
}

/// One candidate as NSGA-II holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    pub x: Vec<f64>,
    pub objectives: Vec<f64>,
    /// Total normalised constraint violation, 0 when feasible.
    pub violation: f64,
}

impl Member {
    pub fn feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

pub struct Nsga2 {
    ops: Operators,
    population: usize,
    generations: usize,
    bounds: Bounds,
    rng: Rng,
    members: Vec<Member>,
    /// Each member's front (0 best) and crowding distance, for the tournaments.
    front: Vec<usize>,
    crowding: Vec<f64>,
    pending: Option<Vec<Vec<f64>>>,
    told: usize,
    /// Feasible, mutually non-dominated designs evaluated so far (for two objectives, by the
    /// first objective; else in the order found).
    archive: Vec<Member>,
    /// The hypervolume's reference point, once known (given, or [`Reference::FirstNadir`]).
    reference: Option<Vec<f64>>,
}

/// Everything an [`Nsga2`] holds between generations, as plain data, so a run can be
/// stopped after any generation and continued exactly ([`Algorithm::state`], [`Algorithm::restore`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Nsga2State {
    pub members: Vec<Member>,
    /// Each member's front and crowding distance, beside `members`.
    pub front: Vec<usize>,
    pub crowding: Vec<f64>,
    pub rng: RngState,
    /// Populations told so far (1: the initial one).
    pub told: usize,
    pub archive: Vec<Member>,
    /// The hypervolume's reference point, once known.
    pub reference: Option<Vec<f64>>,
}

impl Nsga2 {
    pub fn new(
        population: usize,
        generations: usize,
        ops: Operators,
        bounds: Bounds,
        seed: u64,
    ) -> Result<Nsga2, SettingError> {
        check(population >= 4, "population", population, "at least 4")?;
        ops.validate()?;
        Ok(Nsga2 {
            ops,
            population,
            generations,
            bounds,
            rng: Rng::seeded(seed),
            members: vec![],
            front: vec![],
            crowding: vec![],
            pending: None,
            told: 0,
            archive: vec![],
            reference: None,
        })
    }

    /// This NSGA-II with the hypervolume's reference point chosen by `rule` (by default
    /// [`Reference::FirstNadir`]).
    pub fn with_reference(mut self, rule: Reference) -> Nsga2 {
        self.reference = match rule {
            Reference::Fixed(r) => Some(r),
            Reference::FirstNadir => None,
        };
        self
    }

    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// The initial population, then each generation's `population` children.
    fn next_batch(&mut self) -> Vec<Vec<f64>> {
        let batch = if self.members.is_empty() {
            (0..self.population)
                .map(|_| {
                    (0..self.bounds.dim())
                        .map(|k| self.rng.uniform(self.bounds.lo[k], self.bounds.hi[k]))
                        .collect()
                })
                .collect()
        } else {
            self.breed()
        };
        self.pending = Some(batch.clone());
        batch
    }

    /// The crowded comparison: the lower front wins, then the larger crowding distance;
    /// a tie goes to a coin toss.
    fn tournament(&mut self) -> usize {
        let n = self.members.len();
        let (a, b) = (self.rng.index(n), self.rng.index(n));
        let key = |i: usize| (self.front[i], -self.crowding[i]);
        let (ka, kb) = (key(a), key(b));
        if ka.0 != kb.0 {
            return if ka.0 < kb.0 { a } else { b };
        }
        if ka.1 != kb.1 {
            return if ka.1 < kb.1 { a } else { b };
        }
        if self.rng.unit() < 0.5 {
            a
        } else {
            b
        }
    }

    fn breed(&mut self) -> Vec<Vec<f64>> {
        let n = self.bounds.dim();
        let pm = self.ops.mutation_probability.unwrap_or(1.0 / n as f64);
        let mut children = Vec::with_capacity(self.population + 1);
        while children.len() < self.population {
            let (p1, p2) = (self.tournament(), self.tournament());
            let (mut c1, mut c2) = (self.members[p1].x.clone(), self.members[p2].x.clone());
            if self.rng.unit() < self.ops.crossover_probability {
                sbx(
                    &mut c1,
                    &mut c2,
                    self.ops.crossover_eta,
                    &self.bounds,
                    &mut self.rng,
                );
            }
            for c in [&mut c1, &mut c2] {
                polynomial(c, self.ops.mutation_eta, pm, &self.bounds, &mut self.rng);
            }
            children.push(c1);
            children.push(c2);
        }
        children.truncate(self.population);
        children
    }

    /// Objectives and total violation for each candidate of the last batch, in order (NaN
    /// read as +inf, so a failed candidate is dominated by every other).
    fn told_scores(&mut self, scores: Vec<(Vec<f64>, f64)>) {
        let batch = self.pending.take().expect("tell() without ask()");
        assert_eq!(batch.len(), scores.len(), "objectives per candidate");
        let fix = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        let mut all = std::mem::take(&mut self.members);
        let new: Vec<Member> = batch
            .into_iter()
            .zip(scores)
            .map(|(x, (o, v))| Member {
                x,
                objectives: o.into_iter().map(fix).collect(),
                violation: fix(v).max(0.0),
            })
            .collect();
        for m in &new {
            self.archive(m);
        }
        all.extend(new);
        self.survive(all);
        self.told += 1;
        if self.reference.is_none() {
            self.reference = self.first_nadir();
        }
    }

    /// The nadir of the feasible front moved out by 10 % of its magnitude; `None` while the
    /// front is empty.
    fn first_nadir(&self) -> Option<Vec<f64>> {
        let front = self.front();
        let m = front.first()?.objectives.len();
        Some(
            (0..m)
                .map(|k| {
                    let nadir = front
                        .iter()
                        .map(|f| f.objectives[k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    nadir + 0.1 * nadir.abs()
                })
                .collect(),
        )
    }

    /// Adds `m` to the archive when it is feasible, finite and no archived design dominates
    /// or equals it; drops the archived designs it dominates.
    fn archive(&mut self, m: &Member) {
        if !m.feasible() || m.objectives.iter().any(|v| !v.is_finite()) {
            return;
        }
        let o = &m.objectives;
        if o.len() == 2 {
            // Two objectives: the archive sorted by the first is sorted by the second the
            // other way, so a binary search finds what dominates `m` and what it dominates.
            let a = &mut self.archive;
            let upto = a.partition_point(|q| q.objectives[0] <= o[0]);
            if upto > 0 && a[upto - 1].objectives[1] <= o[1] {
                return;
            }
            let from = a.partition_point(|q| q.objectives[0] < o[0]);
            let to = from + a[from..].partition_point(|q| q.objectives[1] >= o[1]);
            a.splice(from..to, [m.clone()]);
            return;
        }
        if self
            .archive
            .iter()
            .any(|a| a.objectives == *o || pareto::dominates(&a.objectives, o))
        {
            return;
        }
        self.archive
            .retain(|a| !pareto::dominates(o, &a.objectives));
        self.archive.push(m.clone());
    }

    /// Fronts of parents and children; the best `population` survive, the last front
    /// admitted cut by crowding distance (largest first).
    fn survive(&mut self, all: Vec<Member>) {
        let objs: Vec<Vec<f64>> = all.iter().map(|m| m.objectives.clone()).collect();
        let viol: Vec<f64> = all.iter().map(|m| m.violation).collect();
        let fronts = pareto::fronts(&objs, &viol);
        let (mut keep, mut front, mut crowd) = (vec![], vec![], vec![]);
        for (r, f) in fronts.iter().enumerate() {
            if keep.len() >= self.population {
                break;
            }
            // Crowding only among feasible members; infeasible fronts are single violations.
            let d = pareto::crowding(&objs, f);
            let mut idx: Vec<usize> = (0..f.len()).collect();
            if keep.len() + f.len() > self.population {
                idx.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(f[a].cmp(&f[b])));
                idx.truncate(self.population - keep.len());
            }
            for i in idx {
                keep.push(f[i]);
                front.push(r);
                crowd.push(d[i]);
            }
        }
        let mut slots: Vec<Option<Member>> = all.into_iter().map(Some).collect();
        self.members = keep.iter().map(|&i| slots[i].take().unwrap()).collect();
        self.front = front;
        self.crowding = crowd;
    }

    /// Every feasible design evaluated that no other dominates, by the first objective;
    /// empty when none was feasible.
    pub fn front(&self) -> Vec<&Member> {
        let mut f: Vec<&Member> = self.archive.iter().collect();
        f.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
        f
    }

    /// The population's own feasible non-dominated members (its first front when that is
    /// feasible), by the first objective.
    pub fn population_front(&self) -> Vec<&Member> {
        let mut f: Vec<&Member> = self
            .members
            .iter()
            .zip(&self.front)
            .filter(|(m, &r)| r == 0 && m.feasible())
            .map(|(m, _)| m)
            .collect();
        f.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
        // Equal objective vectors appear once.
        f.dedup_by(|a, b| a.objectives == b.objectives);
        f
    }

    /// The member of least violation (for a run that found nothing feasible).
    pub fn least_violating(&self) -> &Member {
        self.members
            .iter()
            .min_by(|a, b| a.violation.total_cmp(&b.violation))
            .expect("a told population")
    }
}

impl Algorithm for Nsga2 {
    /// A candidate's objectives and total constraint violation.
    type Score = (Vec<f64>, f64);
    type Record = Record;
    type State = Nsga2State;
    type Outcome = Outcome;

    fn ask(&mut self) -> Vec<Vec<f64>> {
        self.next_batch()
    }

    fn tell(&mut self, scores: Vec<(Vec<f64>, f64)>) {
        self.told_scores(scores)
    }

    fn told(&self) -> usize {
        self.told
    }

    /// At the generation limit (NSGA-II has no stall test).
    fn done(&self) -> Option<Termination> {
        (self.told > 0 && self.generation() >= self.generations).then_some(
            Termination::Generations {
                limit: self.generations,
            },
        )
    }

    fn record(&self, evaluations: usize, time: f64) -> Record {
        let front = self.front();
        Record {
            generation: self.generation(),
            front: front.len(),
            feasible: self.members.iter().filter(|m| m.feasible()).count(),
            hypervolume: self
                .reference
                .as_ref()
                .map_or(f64::NAN, |r| hypervolume(&front, r)),
            evaluations,
            time,
        }
    }

    /// Panics between [`Algorithm::ask`] and [`Algorithm::tell`].
    fn state(&self) -> Nsga2State {
        assert!(self.pending.is_none(), "state() between ask() and tell()");
        Nsga2State {
            members: self.members.clone(),
            front: self.front.clone(),
            crowding: self.crowding.clone(),
            rng: self.rng.state(),
            told: self.told,
            archive: self.archive.clone(),
            reference: self.reference.clone(),
        }
    }

    fn restore(&mut self, state: Nsga2State) -> Result<(), SettingError> {
        let n = if state.told == 0 { 0 } else { self.population };
        let dim = self.bounds.dim();
        check(
            state.members.len() == n
                && state.front.len() == n
                && state.crowding.len() == n
                && state
                    .members
                    .iter()
                    .chain(&state.archive)
                    .all(|m| m.x.len() == dim),
            "state",
            format!(
                "{} members after {} populations",
                state.members.len(),
                state.told
            ),
            &format!("{n} of {dim} variables each"),
        )?;
        self.rng = Rng::from_state(&state.rng);
        self.members = state.members;
        self.front = state.front;
        self.crowding = state.crowding;
        self.told = state.told;
        self.archive = state.archive;
        // A fixed reference point is known before any generation, so only a point found
        // replaces it.
        if state.reference.is_some() {
            self.reference = state.reference;
        }
        self.pending = None;
        Ok(())
    }

    fn outcome(
        &self,
        termination: Termination,
        evaluations: usize,
        records: Vec<Record>,
    ) -> Outcome {
        let front: Vec<Member> = self.front().into_iter().cloned().collect();
        let least_violating = front.is_empty().then(|| self.least_violating().clone());
        Outcome {
            front,
            population_front: self.population_front().into_iter().cloned().collect(),
            least_violating,
            generations: self.generation(),
            termination,
            evaluations,
            reference: self.reference.clone(),
            records,
        }
    }
}

/// Simulated binary crossover of two parents in place, bounded form (as in Deb's NSGA-II
/// code): each gene, with probability 1/2, gets children whose spread follows the
/// polynomial distribution of index `eta`, truncated at the bounds; the two children then
/// swap that gene with probability 1/2.
pub fn sbx(a: &mut [f64], b: &mut [f64], eta: f64, bounds: &Bounds, rng: &mut Rng) {
    for k in 0..a.len() {
        if rng.unit() > 0.5 {
            continue;
        }
        let (lo, hi) = (bounds.lo[k], bounds.hi[k]);
        let (y1, y2) = if a[k] < b[k] {
            (a[k], b[k])
        } else {
            (b[k], a[k])
        };
        if y2 - y1 <= 1e-14 * (hi - lo) {
            continue;
        }
        let u = rng.unit();
        let betaq = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let bq1 = betaq(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
        let bq2 = betaq(1.0 + 2.0 * (hi - y2) / (y2 - y1));
        let c1 = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(lo, hi);
        let c2 = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(lo, hi);
        if rng.unit() < 0.5 {
            a[k] = c2;
            b[k] = c1;
        } else {
            a[k] = c1;
            b[k] = c2;
        }
    }
}

/// Polynomial mutation in place, bounded form: each gene, with probability `p`, moves by a
/// polynomially distributed step of index `eta` that never leaves the bounds.
pub fn polynomial(x: &mut [f64], eta: f64, p: f64, bounds: &Bounds, rng: &mut Rng) {
    for (k, y) in x.iter_mut().enumerate() {
        if rng.unit() >= p {
            continue;
        }
        let (lo, hi) = (bounds.lo[k], bounds.hi[k]);
        let d1 = (*y - lo) / (hi - lo);
        let d2 = (hi - *y) / (hi - lo);
        let u = rng.unit();
        let pow = 1.0 / (eta + 1.0);
        let dq = if u < 0.5 {
            let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
            v.powf(pow) - 1.0
        } else {
            let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - v.powf(pow)
        };
        *y = (*y + dq * (hi - lo)).clamp(lo, hi);
    }
}

/// One NSGA-II generation, for progress and the per-generation CSV.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    /// 0 is the initial population.
    pub generation: usize,
    /// Feasible non-dominated members.
    pub front: usize,
    /// Feasible members of the population.
    pub feasible: usize,
    /// Hypervolume of the feasible front against the run's reference point (two objectives;
    /// NaN for more, or before the reference point is known).
    pub hypervolume: f64,
    /// Candidates evaluated so far.
    pub evaluations: usize,
    /// Seconds since the start.
    pub time: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    /// Every feasible design evaluated that no other dominates, by the first objective.
    pub front: Vec<Member>,
    /// The final population's feasible non-dominated members, by the first objective.
    pub population_front: Vec<Member>,
    /// When nothing feasible was found: the member of least violation.
    pub least_violating: Option<Member>,
    pub generations: usize,
    pub termination: Termination,
    pub evaluations: usize,
    /// The hypervolume's reference point (two objectives).
    pub reference: Option<Vec<f64>>,
    pub records: Vec<Record>,
}

/// How the hypervolume's reference point is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Given.
    Fixed(Vec<f64>),
    /// The nadir (the worst value of each objective) of the first feasible front found,
    /// moved out by 10 % of its magnitude: `r = nadir + 0.1·|nadir|` (nadir × 1.1 for
    /// positive objectives); fixed from then on.
    FirstNadir,
}

/// The hypervolume of `front` against `reference` (two objectives; NaN otherwise).
pub fn hypervolume(front: &[&Member], reference: &[f64]) -> f64 {
    if reference.len() != 2 {
        return f64::NAN;
    }
    let pts: Vec<[f64; 2]> = front
        .iter()
        .map(|m| [m.objectives[0], m.objectives[1]])
        .collect();
    pareto::hypervolume_2d(&pts, [reference[0], reference[1]])
}

/// Runs NSGA-II to its generation limit. `evaluate` gives each candidate's objectives and
/// total violation, in order; `observe` sees each generation.
pub fn minimise(
    ga: Nsga2,
    reference: Reference,
    mut evaluate: impl FnMut(&[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<f64>),
    mut observe: impl FnMut(&Record),
) -> Outcome {
    let mut scores = |batch: &[Vec<f64>]| -> Vec<(Vec<f64>, f64)> {
        let (o, v) = evaluate(batch);
        o.into_iter().zip(v).collect()
    };
    match Executor::new(ga.with_reference(reference))
        .observe(|_, p| observe(p.records.last().expect("a record per generation")))
        .run(&mut scores)
    {
        Ok(done) => done.outcome(),
        Err(_) => unreachable!("no stop flag"),
    }
}

/// Whether `a` constraint-dominates `b` (for callers that compare two members).
pub fn member_dominates(a: &Member, b: &Member) -> bool {
    constrained_dominates(&a.objectives, a.violation, &b.objectives, b.violation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbx_and_mutation_stay_in_bounds_and_centre_on_the_parents() {
        let bounds = Bounds::new(vec![0.0; 3], vec![1.0; 3]).unwrap();
        let mut rng = Rng::seeded(5);
        let mut mean = 0.0;
        let n = 20000;
        for _ in 0..n {
            let (mut a, mut b) = (vec![0.3, 0.0, 0.9], vec![0.5, 1.0, 0.9]);
            sbx(&mut a, &mut b, 15.0, &bounds, &mut rng);
            polynomial(&mut a, 20.0, 1.0, &bounds, &mut rng);
            assert!(bounds.contains(&a) && bounds.contains(&b));
            // Equal genes stay equal under SBX.
            assert_eq!(b[2], 0.9);
            mean += (a[0] + b[0]) / 2.0;
        }
        // SBX children are symmetric about the parents' mean away from the bounds; the
        // mutation's step has mean ~0 in the middle of the range.
        assert!((mean / n as f64 - 0.4).abs() < 2e-3, "{}", mean / n as f64);
    }

    #[test]
    fn the_two_objective_archive_keeps_exactly_the_non_dominated() {
        let b = Bounds::new(vec![0.0], vec![1.0]).unwrap();
        let mut ga = Nsga2::new(4, 1, Operators::default(), b, 1).unwrap();
        let mut rng = Rng::seeded(9);
        let mut all: Vec<Vec<f64>> = vec![];
        for i in 0..3000 {
            // Coarse values, so that ties in either objective happen.
            let o = vec![(rng.unit() * 20.0).floor(), (rng.unit() * 20.0).floor()];
            ga.archive(&Member {
                x: vec![i as f64],
                objectives: o.clone(),
                violation: 0.0,
            });
            all.push(o);
        }
        let mut expected: Vec<Vec<f64>> = pareto::non_dominated(&all)
            .into_iter()
            .map(|i| all[i].clone())
            .collect();
        expected.sort_by(|a, b| a[0].total_cmp(&b[0]));
        expected.dedup();
        let got: Vec<Vec<f64>> = ga.front().iter().map(|m| m.objectives.clone()).collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn same_seed_same_front() {
        let run = |seed| {
            let b = Bounds::new(vec![0.0; 2], vec![1.0; 2]).unwrap();
            let ga = Nsga2::new(20, 15, Operators::default(), b, seed).unwrap();
            minimise(
                ga,
                Reference::Fixed(vec![2.0, 2.0]),
                |batch| {
                    let o = batch
                        .iter()
                        .map(|x| vec![x[0], 1.0 - x[0] + x[1]])
                        .collect();
                    (o, vec![0.0; batch.len()])
                },
                |_| {},
            )
            .front
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn a_run_stopped_after_any_generation_and_restored_ends_the_same() {
        let bounds = || Bounds::new(vec![0.0, -1.0, 0.5], vec![1.0, 2.0, 3.0]).unwrap();
        let new = || Nsga2::new(12, 9, Operators::default(), bounds(), 11).unwrap();
        // Two objectives, a constraint (x1 <= 1.2) and a failed region (x2 > 2.8: +inf).
        let evaluate = |batch: &[Vec<f64>]| -> (Vec<Vec<f64>>, Vec<f64>) {
            batch
                .iter()
                .map(|x| {
                    if x[2] > 2.8 {
                        (vec![f64::INFINITY; 2], f64::INFINITY)
                    } else {
                        let g = 1.0 + (x[1] - 0.5).powi(2) + (x[2] - 1.0).powi(2);
                        (
                            vec![x[0], g * (1.0 - (x[0] / g).sqrt())],
                            (x[1] - 1.2).max(0.0),
                        )
                    }
                })
                .unzip()
        };
        let key = |o: &Outcome| {
            let m = |v: &[Member]| -> Vec<Vec<u64>> {
                v.iter()
                    .map(|m| {
                        m.x.iter()
                            .chain(&m.objectives)
                            .map(|v| v.to_bits())
                            .collect()
                    })
                    .collect()
            };
            let r: Vec<(usize, usize, usize, u64, usize)> = o
                .records
                .iter()
                .map(|r| {
                    (
                        r.generation,
                        r.front,
                        r.feasible,
                        r.hypervolume.to_bits(),
                        r.evaluations,
                    )
                })
                .collect();
            (
                m(&o.front),
                m(&o.population_front),
                o.evaluations,
                o.generations,
                r,
                o.reference.clone(),
            )
        };
        let scores = |batch: &[Vec<f64>]| -> Vec<(Vec<f64>, f64)> {
            let (o, v) = evaluate(batch);
            o.into_iter().zip(v).collect()
        };
        // The reference point found (first nadir) and a given one, which the first state
        // already holds.
        for reference in [Reference::FirstNadir, Reference::Fixed(vec![1.5, 2.5])] {
            let whole = minimise(new(), reference.clone(), evaluate, |_| {});
            assert!(whole.reference.is_some());
            let mut saved = vec![];
            Executor::new(new().with_reference(reference.clone()))
                .checkpoint(|s, p| saved.push((s, p.clone())))
                .run(&mut { scores })
                .ok()
                .unwrap();
            assert_eq!(saved.len(), 10);
            for stop in [0, 1, 5, 9] {
                let (state, progress) = saved[stop].clone();
                assert_eq!(progress.records.len(), stop + 1);
                // A new NSGA-II of the same settings, restored.
                let mut ga = new().with_reference(reference.clone());
                ga.restore(state).unwrap();
                let resumed = Executor::new(ga).resume(progress).unwrap();
                let rest = if stop == 9 {
                    resumed.run(&mut |_: &[Vec<f64>]| -> Vec<(Vec<f64>, f64)> {
                        panic!("nothing to evaluate")
                    })
                } else {
                    resumed.run(&mut { scores })
                };
                let rest = rest.ok().unwrap().outcome();
                assert_eq!(
                    key(&rest),
                    key(&whole),
                    "{reference:?}: stopped after generation {stop}"
                );
            }
        }
        // A state of another population size or dimension is refused.
        let mut ga = new();
        let b = ga.ask();
        ga.tell(scores(&b));
        let good = ga.state();
        assert!(new().restore(good.clone()).is_ok());
        let mut short = good.clone();
        short.crowding.pop();
        for (what, pop, state) in [
            ("another population", 10, good.clone()),
            ("a crowding short", 12, short),
        ] {
            let mut other = Nsga2::new(pop, 9, Operators::default(), bounds(), 11).unwrap();
            let err = other.restore(state).err();
            assert_eq!(err.map(|e| e.name), Some("state"), "{what}");
        }
    }

    #[test]
    fn zero_generations_evaluate_the_initial_population_only() {
        let b = Bounds::new(vec![0.0; 2], vec![1.0; 2]).unwrap();
        let ga = Nsga2::new(8, 0, Operators::default(), b, 5).unwrap();
        assert_eq!(ga.done(), None, "a fresh NSGA-II is not done");
        let mut batches = vec![];
        let o = minimise(
            ga,
            Reference::Fixed(vec![2.0, 2.0]),
            |batch| {
                batches.push(batch.to_vec());
                let o = batch.iter().map(|x| vec![x[0], 1.0 - x[0]]).collect();
                (o, vec![0.0; batch.len()])
            },
            |_| {},
        );
        assert_eq!(batches.len(), 1);
        assert_eq!((o.generations, o.evaluations, o.records.len()), (0, 8, 1));
        assert_eq!(o.termination, Termination::Generations { limit: 0 });
        // Every point of (x, 1 - x) is non-dominated: the front is the whole population.
        assert_eq!(o.front.len(), 8);
        assert_eq!(
            o.reference,
            Some(vec![2.0, 2.0]),
            "the given reference point"
        );
    }

    #[test]
    fn the_first_nadir_reference_is_the_first_front_s_worst_moved_out_by_a_tenth() {
        let b = Bounds::new(vec![0.0; 2], vec![1.0; 2]).unwrap();
        let ga = Nsga2::new(8, 2, Operators::default(), b, 6).unwrap();
        let mut first = vec![];
        // Objectives (x0 - 0.5, 3 - x0) of one sign each, nothing feasible before generation 1.
        let o = minimise(
            ga,
            Reference::FirstNadir,
            |batch| {
                if first.is_empty() {
                    first.push(vec![]);
                    let o = batch.iter().map(|x| vec![x[0], x[1]]).collect();
                    return (o, vec![1.0; batch.len()]);
                }
                if first.len() == 1 {
                    first[0] = batch.to_vec();
                    first.push(vec![]);
                }
                let o = batch.iter().map(|x| vec![x[0] - 0.5, 3.0 - x[0]]).collect();
                (o, vec![0.0; batch.len()])
            },
            |_| {},
        );
        assert!(
            o.records[0].hypervolume.is_nan(),
            "no reference before a feasible front"
        );
        // Every design of generation 1 is feasible and on the line: the front is all of it.
        let xs: Vec<f64> = first[0].iter().map(|x| x[0]).collect();
        let worst0 = xs.iter().fold(f64::MIN, |a, &x| a.max(x - 0.5));
        let worst1 = xs.iter().fold(f64::MIN, |a, &x| a.max(3.0 - x));
        let r = o.reference.unwrap();
        assert_eq!(r[0], worst0 + 0.1 * worst0.abs());
        assert_eq!(r[1], worst1 + 0.1 * worst1.abs());
    }

    /// The Kolmogorov–Smirnov distance of `samples` from the CDF `f`.
    fn ks(mut samples: Vec<f64>, f: impl Fn(f64) -> f64) -> f64 {
        samples.sort_by(f64::total_cmp);
        let n = samples.len() as f64;
        samples
            .iter()
            .enumerate()
            .map(|(i, &x)| (f(x) - i as f64 / n).max((i + 1) as f64 / n - f(x)))
            .fold(0.0, f64::max)
    }

    /// Bounded SBX, gene by gene, against its distribution written out from Deb's
    /// definition: the spread `β = |c − ȳ| / ((y2 − y1)/2)` of each child from the parents'
    /// mean has density `(η+1)/2 β^η` below 1 and `(η+1)/2 β^−(η+2)` above, truncated where
    /// the child reaches its bound (`β ≤ β_max = 1 + 2 (y1 − lo)/(y2 − y1)` below,
    /// `1 + 2 (hi − y2)/(y2 − y1)` above), so `P(β ≤ b) = b^(η+1)/α` for `b ≤ 1` and
    /// `(2 − b^−(η+1))/α` above, `α = 2 − β_max^−(η+1)`. Parents near the lower bound make
    /// the truncation large there; half the genes cross, the others stay.
    #[test]
    fn sbx_children_follow_the_bounded_spread_distribution() {
        let bounds = Bounds::new(vec![-1.0], vec![3.0]).unwrap();
        let (y1, y2, eta) = (-0.8, -0.2, 2.0);
        let (mean, half) = ((y1 + y2) / 2.0, (y2 - y1) / 2.0);
        let cdf = |beta_max: f64| {
            let alpha = 2.0 - beta_max.powf(-(eta + 1.0));
            move |b: f64| {
                if b <= 1.0 {
                    b.powf(eta + 1.0) / alpha
                } else {
                    (2.0 - b.powf(-(eta + 1.0))) / alpha
                }
            }
        };
        let lower_max = 1.0 + 2.0 * (y1 - bounds.lo[0]) / (y2 - y1);
        let upper_max = 1.0 + 2.0 * (bounds.hi[0] - y2) / (y2 - y1);
        let mut rng = Rng::seeded(31);
        let (mut lower, mut upper, mut stayed) = (vec![], vec![], 0);
        let n = 20000;
        for i in 0..n {
            // Either order of the parents.
            let (mut a, mut b) = if i % 2 == 0 {
                (vec![y1], vec![y2])
            } else {
                (vec![y2], vec![y1])
            };
            sbx(&mut a, &mut b, eta, &bounds, &mut rng);
            let (c1, c2) = (a[0].min(b[0]), a[0].max(b[0]));
            if (c1, c2) == (y1, y2) {
                stayed += 1;
                continue;
            }
            lower.push((mean - c1) / half);
            upper.push((c2 - mean) / half);
        }
        let stayed = stayed as f64 / n as f64;
        assert!((stayed - 0.5).abs() < 0.02, "{stayed} of the genes stayed");
        // 1.95/√n is the KS distance exceeded with probability 0.001.
        let limit = 1.95 / (lower.len() as f64).sqrt();
        let (dl, du) = (ks(lower, cdf(lower_max)), ks(upper, cdf(upper_max)));
        assert!(dl < limit && du < limit, "KS {dl}, {du} against {limit}");
    }

    /// Bounded polynomial mutation against its distribution from the definition: the step
    /// `δ` (in units of `hi − lo`) from `y`, with `δ1 = (y − lo)/(hi − lo)`,
    /// `δ2 = (hi − y)/(hi − lo)`, `q1 = (1 − δ1)^(η+1)`, `q2 = (1 − δ2)^(η+1)`, has
    /// `P(δ ≤ d) = ((1 + d)^(η+1) − q1) / (2 (1 − q1))` on `[−δ1, 0]` and
    /// `((2 − q2) − (1 − d)^(η+1)) / (2 (1 − q2))` on `[0, δ2]`.
    #[test]
    fn polynomial_mutation_follows_its_bounded_distribution() {
        let bounds = Bounds::new(vec![-2.0], vec![3.0]).unwrap();
        let (y, eta) = (-1.5, 3.0);
        let range = bounds.hi[0] - bounds.lo[0];
        let (d1, d2) = ((y - bounds.lo[0]) / range, (bounds.hi[0] - y) / range);
        let (q1, q2) = ((1.0 - d1).powf(eta + 1.0), (1.0 - d2).powf(eta + 1.0));
        let cdf = |d: f64| {
            if d <= 0.0 {
                ((1.0 + d).powf(eta + 1.0) - q1) / (2.0 * (1.0 - q1))
            } else {
                ((2.0 - q2) - (1.0 - d).powf(eta + 1.0)) / (2.0 * (1.0 - q2))
            }
        };
        let mut rng = Rng::seeded(47);
        let n = 20000;
        let steps: Vec<f64> = (0..n)
            .map(|_| {
                let mut x = vec![y];
                polynomial(&mut x, eta, 1.0, &bounds, &mut rng);
                (x[0] - y) / range
            })
            .collect();
        let d = ks(steps, cdf);
        assert!(d < 1.95 / (n as f64).sqrt(), "KS {d}");
        // With p = 0.3, 30 % of the genes move.
        let moved = (0..n)
            .filter(|_| {
                let mut x = vec![y];
                polynomial(&mut x, eta, 0.3, &bounds, &mut rng);
                x[0] != y
            })
            .count() as f64
            / n as f64;
        assert!((moved - 0.3).abs() < 0.015, "{moved}");
    }

    /// Survival keeps exactly `population` of parents and children, and never drops one that
    /// dominates one it keeps (it would be in an earlier front, admitted whole).
    #[test]
    fn survival_keeps_the_population_size_and_no_dropped_member_dominates_a_kept_one() {
        let dominates = |a: &[f64], b: &[f64]| {
            a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
        };
        let f = |x: &[f64]| vec![x[0], (1.0 + x[1]) * (1.0 - x[0].sqrt()) + x[1]];
        let b = Bounds::new(vec![0.0; 2], vec![1.0; 2]).unwrap();
        let mut ga = Nsga2::new(12, 8, Operators::default(), b, 21).unwrap();
        for generation in 0..8 {
            let parents: Vec<(Vec<f64>, Vec<f64>)> = ga
                .members()
                .iter()
                .map(|m| (m.x.clone(), m.objectives.clone()))
                .collect();
            let batch = ga.ask();
            let objectives: Vec<Vec<f64>> = batch.iter().map(|x| f(x)).collect();
            ga.tell(objectives.iter().map(|o| (o.clone(), 0.0)).collect());
            let kept: Vec<(Vec<f64>, Vec<f64>)> = ga
                .members()
                .iter()
                .map(|m| (m.x.clone(), m.objectives.clone()))
                .collect();
            assert_eq!(kept.len(), 12, "generation {generation}");
            let all: Vec<(Vec<f64>, Vec<f64>)> = parents
                .into_iter()
                .chain(batch.into_iter().zip(objectives))
                .collect();
            for (x, o) in all.iter().filter(|m| !kept.contains(m)) {
                for (kx, ko) in &kept {
                    assert!(
                        !dominates(o, ko),
                        "generation {generation}: dropped {x:?} {o:?} dominates kept {kx:?} {ko:?}"
                    );
                }
            }
        }
    }

    /// The binary tournament with the crowded comparison (Deb et al. 2002): of two members
    /// drawn with replacement, the lower front wins, then the larger crowding distance, and a
    /// full tie is a coin toss. Each member's frequency of winning against its probability,
    /// enumerated here over all ordered pairs from the rule as written, within 5 σ.
    #[test]
    fn the_tournament_prefers_the_lower_front_then_the_larger_crowding_distance() {
        let b = Bounds::new(vec![0.0], vec![1.0]).unwrap();
        let mut ga = Nsga2::new(6, 1, Operators::default(), b, 77).unwrap();
        let front = vec![1, 0, 0, 2, 1, 0];
        let crowding = vec![f64::INFINITY, 0.5, 2.0, f64::INFINITY, 0.3, 0.5];
        let n = front.len();
        let member = Member {
            x: vec![0.5],
            objectives: vec![0.0, 0.0],
            violation: 0.0,
        };
        ga.members = vec![member; n];
        ga.front = front.clone();
        ga.crowding = crowding.clone();
        let mut want = vec![0.0; n];
        for a in 0..n {
            for b in 0..n {
                let better = |i: usize, j: usize| {
                    front[i] < front[j] || (front[i] == front[j] && crowding[i] > crowding[j])
                };
                let p = 1.0 / (n * n) as f64;
                if better(a, b) {
                    want[a] += p;
                } else if better(b, a) {
                    want[b] += p;
                } else {
                    want[a] += p / 2.0;
                    want[b] += p / 2.0;
                }
            }
        }
        let draws = 60_000;
        let mut won = vec![0usize; n];
        for _ in 0..draws {
            won[ga.tournament()] += 1;
        }
        for i in 0..n {
            let got = won[i] as f64 / draws as f64;
            let sigma = (want[i] * (1.0 - want[i]) / draws as f64).sqrt();
            assert!(
                (got - want[i]).abs() < 5.0 * sigma.max(1e-9),
                "member {i} (front {}, crowding {}): won {got:.4}, expected {:.4}",
                front[i],
                crowding[i],
                want[i]
            );
        }
        // The worst front wins only against itself; the best-crowded of front 0 always.
        assert!((want[3] - 1.0 / 36.0).abs() < 1e-15);
        assert!((want[2] - 11.0 / 36.0).abs() < 1e-15);
    }
}
