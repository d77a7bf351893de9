//! The study as data: everything a worker needs to simulate a study's candidates, resolved
//! by the optimiser and serialised both ways ([`ResolvedStudy`]). A worker builds its
//! [`Problem`] from this alone: it parses no command line and opens no study or CSV file
//! (a CSV floor travels as its samples, a random road as its generator). The FMU travels as
//! its path and the SHA-256 of its archive ([`FmuIdentity`]), and a worker refuses an FMU
//! whose hash differs.

use crate::constraint::Constraint;
use crate::evaluate::Problem;
use crate::excitation::Floor;
use crate::fmu::Fmu;
use crate::objective::Objective;
use crate::simulation::Simulation;
use crate::study::Study;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which FMU (or SSP) a study runs: where it is and what its bytes are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FmuIdentity {
    /// Absolute, so that it names the same file from any folder.
    pub path: PathBuf,
    /// SHA-256 of the archive, lower-case hex.
    pub sha256: String,
    /// For an SSP: each component archive (`.fmu`) inside it, by its name in the SSP, with
    /// its SHA-256; empty for an FMU.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub components: Vec<(String, String)>,
}

/// Lower-case hex of SHA-256 over everything `r` yields.
fn hash(mut r: impl Read) -> std::io::Result<String> {
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        match r.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => hasher.update(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

impl FmuIdentity {
    /// The identity of the archive at `path` (an SSP's components hashed as well).
    pub fn of(path: &Path) -> Result<FmuIdentity, String> {
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        let cannot = |e: &dyn std::fmt::Display| format!("{}: cannot hash: {e}", path.display());
        let file = std::fs::File::open(&path).map_err(|e| cannot(&e))?;
        let sha256 = hash(file).map_err(|e| cannot(&e))?;
        let mut components = vec![];
        if crate::fmu::is_ssp(&path) {
            let file = std::fs::File::open(&path).map_err(|e| cannot(&e))?;
            let mut zip = zip::ZipArchive::new(file).map_err(|e| cannot(&e))?;
            for i in 0..zip.len() {
                let entry = zip.by_index(i).map_err(|e| cannot(&e))?;
                let name = entry.name().to_string();
                if entry.is_file() && name.to_ascii_lowercase().ends_with(".fmu") {
                    components.push((name, hash(entry).map_err(|e| cannot(&e))?));
                }
            }
            components.sort();
        }
        Ok(FmuIdentity {
            path,
            sha256,
            components,
        })
    }

    /// Whether the archive at [`FmuIdentity::path`] is still the one identified; else why not.
    pub fn check(&self) -> Result<(), String> {
        let now = FmuIdentity::of(&self.path)?;
        if now.sha256 != self.sha256 {
            return Err(format!(
                "{}: its SHA-256 is {}, expected {}: the file changed since the study started",
                self.path.display(),
                now.sha256,
                self.sha256
            ));
        }
        if now.components != self.components {
            return Err(format!(
                "{}: its components changed since the study started (expected {:?}, found {:?})",
                self.path.display(),
                self.components,
                now.components
            ));
        }
        Ok(())
    }
}

/// A study resolved for its simulations: what a worker needs, and nothing of the search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResolvedStudy {
    pub name: String,
    pub fmu: FmuIdentity,
    /// The optimised parameters, in the order of a candidate's values.
    pub params: Vec<String>,
    /// Every objective, the one a single-objective study minimises first.
    pub objectives: Vec<Objective>,
    pub constraints: Vec<Constraint>,
    pub simulation: Simulation,
    /// Communication step (s).
    pub step: f64,
}

impl ResolvedStudy {
    /// `study` on the FMU `fmu`.
    pub fn new(study: &Study, fmu: FmuIdentity) -> ResolvedStudy {
        ResolvedStudy {
            name: study.name.clone(),
            fmu,
            params: study.params.iter().map(|p| p.name.clone()).collect(),
            objectives: study.objectives().into_iter().cloned().collect(),
            constraints: study.constraints.clone(),
            simulation: study.simulation.clone(),
            step: study.step,
        }
    }

    /// The study's simulation on `fmu` (already opened from [`FmuIdentity::path`]): its
    /// floor sampled, its variables resolved. The error names the study.
    pub fn problem(&self, fmu: Arc<Fmu>, echo_log: bool) -> Result<Problem, String> {
        build(
            &self.name,
            &self.params,
            &self.objectives,
            &self.constraints,
            &self.simulation,
            self.step,
            fmu,
            echo_log,
        )
    }

    /// As JSON (floats bit for bit).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a resolved study serialises")
    }

    pub fn from_json(text: &str) -> Result<ResolvedStudy, String> {
        serde_json::from_str(text).map_err(|e| format!("not a resolved study: {e}"))
    }
}

/// `study`'s simulation on `fmu`, as a worker given the study builds it
/// ([`ResolvedStudy::problem`]), for simulations in this process.
pub fn problem(study: &Study, fmu: Arc<Fmu>, echo_log: bool) -> Result<Problem, String> {
    let params: Vec<String> = study.params.iter().map(|p| p.name.clone()).collect();
    let objectives: Vec<Objective> = study.objectives().into_iter().cloned().collect();
    build(
        &study.name,
        &params,
        &objectives,
        &study.constraints,
        &study.simulation,
        study.step,
        fmu,
        echo_log,
    )
}

#[allow(clippy::too_many_arguments)]
fn build(
    name: &str,
    params: &[String],
    objectives: &[Objective],
    constraints: &[Constraint],
    sim: &Simulation,
    step: f64,
    fmu: Arc<Fmu>,
    echo_log: bool,
) -> Result<Problem, String> {
    let input = |e: &dyn std::fmt::Display| format!("study {name}: {e}");
    sim.check_window(step).map_err(|e| input(&e))?;
    let floor = Floor::sample(&sim.excitation, sim.stop_time, step).map_err(|e| input(&e))?;
    Problem::new(
        fmu,
        params,
        objectives,
        constraints,
        floor,
        &sim.drive(),
        sim.window,
        echo_log,
    )
    .map_err(|e| input(&e))
}
