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
use crate::study::{Case, Study};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Which FMU (or SSP) a study runs: where it is and what its bytes are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FmuIdentity {
    /// Absolute, so that it names the same file from any folder. As JSON: text, or its
    /// bytes when it is not UTF-8.
    #[serde(with = "path_json")]
    pub path: PathBuf,
    /// SHA-256 of the archive, lower-case hex.
    pub sha256: String,
    /// For an SSP: each component archive (`.fmu`) inside it, by its name in the SSP, with
    /// its SHA-256; empty for an FMU.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub components: Vec<(String, String)>,
}

/// A path as JSON text, or as its bytes when it is not UTF-8 (a path on Unix is bytes).
mod path_json {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::path::{Path, PathBuf};

    pub fn serialize<S: Serializer>(p: &Path, s: S) -> Result<S::Ok, S::Error> {
        match p.to_str() {
            Some(t) => s.serialize_str(t),
            None => {
                #[cfg(unix)]
                {
                    use std::os::unix::ffi::OsStrExt;
                    s.collect_seq(p.as_os_str().as_bytes())
                }
                #[cfg(not(unix))]
                s.serialize_str(&p.to_string_lossy())
            }
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Text {
        Text(String),
        Bytes(Vec<u8>),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<PathBuf, D::Error> {
        Ok(match Text::deserialize(d)? {
            Text::Text(t) => PathBuf::from(t),
            #[cfg(unix)]
            Text::Bytes(b) => {
                use std::os::unix::ffi::OsStringExt;
                PathBuf::from(std::ffi::OsString::from_vec(b))
            }
            #[cfg(not(unix))]
            Text::Bytes(b) => PathBuf::from(String::from_utf8_lossy(&b).into_owned()),
        })
    }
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

/// SHA-256 of a CSV floor's samples (of their JSON, every number bit for bit); `None` for a
/// floor that is not read from a file.
pub fn floor_sha256(sim: &Simulation) -> Option<String> {
    matches!(sim.excitation, crate::excitation::Excitation::Csv { .. }).then(|| {
        let json = serde_json::to_vec(&sim.excitation).expect("a floor serialises");
        hash(&json[..]).expect("hashing bytes in memory")
    })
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
    /// The load cases (each a simulation of every candidate); none: `simulation` alone.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cases: Vec<Case>,
    /// Communication step (s).
    pub step: f64,
}

impl ResolvedStudy {
    /// Its load cases, or its simulation as its one unnamed case.
    pub fn simulations(&self) -> Vec<Case> {
        if !self.cases.is_empty() {
            return self.cases.clone();
        }
        vec![Case {
            name: String::new(),
            simulation: self.simulation.clone(),
        }]
    }

    /// `study` on the FMU `fmu`.
    pub fn new(study: &Study, fmu: FmuIdentity) -> ResolvedStudy {
        ResolvedStudy {
            name: study.name.clone(),
            fmu,
            params: study.params.iter().map(|p| p.name.clone()).collect(),
            objectives: study.objectives().into_iter().cloned().collect(),
            constraints: study.constraints.clone(),
            simulation: study.simulation.clone(),
            cases: study.cases.clone(),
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
            &self.simulations(),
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
        &study.simulations(),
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
    cases: &[Case],
    step: f64,
    fmu: Arc<Fmu>,
    echo_log: bool,
) -> Result<Problem, String> {
    let input = |e: &dyn std::fmt::Display| format!("study {name}: {e}");
    let setups = cases
        .iter()
        .map(|c| {
            let sim = &c.simulation;
            sim.check_window(step).map_err(|e| input(&c.named(e)))?;
            let floor = Floor::sample(&sim.excitation, sim.stop_time, step)
                .map_err(|e| input(&c.named(e.to_string())))?;
            Ok(crate::evaluate::CaseSetup {
                name: c.name.clone(),
                floor,
                drive: sim.drive(),
                window: sim.window,
                data: sim.data.clone(),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Problem::with_cases(fmu, params, objectives, constraints, setups, echo_log)
        .map_err(|e| input(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::{Args, Config};

    #[cfg(unix)]
    #[test]
    fn an_fmu_path_that_is_not_utf8_comes_back_as_it_was() {
        use std::os::unix::ffi::OsStrExt;
        for raw in [&b"/tmp/s\xe9at/a.fmu"[..], b"/tmp/plain/a.fmu"] {
            let id = FmuIdentity {
                path: PathBuf::from(std::ffi::OsStr::from_bytes(raw)),
                sha256: "ab".repeat(32),
                components: vec![],
            };
            let text = serde_json::to_string(&id).unwrap();
            let back: FmuIdentity = serde_json::from_str(&text).unwrap();
            assert_eq!(back.path.as_os_str().as_bytes(), raw, "{text}");
            assert_eq!(back, id);
        }
    }

    /// `sha256sum`'s digest of `path` (coreutils: an independent implementation).
    fn sha256sum(path: &Path) -> String {
        let out = std::process::Command::new("sha256sum")
            .arg(path)
            .output()
            .unwrap();
        String::from_utf8(out.stdout).unwrap()[..64].to_string()
    }

    #[test]
    fn an_fmu_and_an_ssps_components_are_identified_by_their_sha256() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join("a.fmu");
        std::fs::write(&fmu, b"not really a zip, but bytes to hash\n").unwrap();
        let id = FmuIdentity::of(&fmu).unwrap();
        assert_eq!(id.sha256, sha256sum(&fmu));
        assert!(id.components.is_empty() && id.path.is_absolute());
        id.check().unwrap();
        std::fs::write(&fmu, b"rebuilt").unwrap();
        let e = id.check().unwrap_err();
        assert!(e.contains(&id.sha256) && e.contains("changed"), "{e}");

        let ssp = dir.path().join("s.ssp");
        let parts: [(&str, &[u8]); 2] = [
            ("resources/seat.fmu", b"seat bytes"),
            ("resources/vehicle.fmu", b"vehicle bytes, longer"),
        ];
        {
            use std::io::Write;
            let mut z = zip::ZipWriter::new(std::fs::File::create(&ssp).unwrap());
            let opts = zip::write::SimpleFileOptions::default();
            z.start_file("SystemStructure.ssd", opts).unwrap();
            z.write_all(b"<ssd/>").unwrap();
            for (name, bytes) in parts {
                z.start_file(name, opts).unwrap();
                z.write_all(bytes).unwrap();
            }
            z.finish().unwrap();
        }
        let id = FmuIdentity::of(&ssp).unwrap();
        assert_eq!(id.sha256, sha256sum(&ssp));
        let expected: Vec<(String, String)> = parts
            .iter()
            .map(|(name, bytes)| {
                let f = dir.path().join("part");
                std::fs::write(&f, bytes).unwrap();
                (name.to_string(), sha256sum(&f))
            })
            .collect();
        assert_eq!(id.components, expected);
    }

    #[test]
    fn a_resolved_study_crosses_as_json_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("floor.csv");
        // Times and values with digits that a lossy float format would change.
        let mut text = String::from("time,z\n");
        for k in 0..=100 {
            let t = k as f64 * 0.01;
            text.push_str(&format!("{t},{}\n", (t * 7.3).sin() / 3.0));
        }
        std::fs::write(&csv, text).unwrap();
        let config = Config::from_args(Args {
            fmu: Some("some.fmu".into()),
            params: vec!["k=0.1..0.7".into(), "c=1e-3..2.5".into()],
            excitation: vec![
                "sine:a=0.0213,d=0.77,v=5.9".into(),
                "step:height=0.017,rise=0.0123".into(),
                "road:class=C,speed=13.7,seed=5".into(),
                format!("csv:{},x=z", csv.display()),
            ],
            inputs: vec!["u=x".into(), "w=-0.3".into()],
            sets: vec!["m1=81.7".into()],
            objective: vec![
                "rms(wk(a1), from=0.25) + 0.3*peak(y)".into(),
                "peak(z)".into(),
            ],
            constraints: vec!["peak(s) <= 0.04".into()],
            window: Some("0.1..".into()),
            stop_time: Some(0.9),
            step: Some(0.01),
            ..Default::default()
        })
        .unwrap();
        let identity = FmuIdentity {
            path: "/somewhere/some.fmu".into(),
            sha256: "ab".repeat(32),
            components: vec![("resources/x.fmu".into(), "cd".repeat(32))],
        };
        for study in &config.studies {
            let r = ResolvedStudy::new(study, identity.clone());
            let back = ResolvedStudy::from_json(&r.to_json()).unwrap();
            assert_eq!(back, r, "{}", study.name);
            // The floor a worker samples from it is the optimiser's, bit for bit.
            let floor = |s: &ResolvedStudy| {
                let f = Floor::sample(&s.simulation.excitation, s.simulation.stop_time, s.step)
                    .unwrap();
                [f.x, f.v, f.a, f.dx, f.dv, f.da]
                    .concat()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<u64>>()
            };
            assert_eq!(floor(&back), floor(&r), "{}", study.name);
            assert_eq!(back.objectives.len(), 2);
            assert_eq!(back.simulation.window.from, 0.1);
        }
        assert!(ResolvedStudy::from_json("{\"name\": 1}")
            .unwrap_err()
            .contains("not a resolved study"));
    }
}
