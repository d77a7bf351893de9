//! The machine-readable results: a JSON result and a per-generation CSV per study.

use crate::run::StudyResult;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Writes `DIR/NAME.json` and `DIR/NAME-generations.csv`; returns their paths.
pub fn write(dir: &Path, r: &StudyResult) -> io::Result<(PathBuf, PathBuf)> {
    std::fs::create_dir_all(dir)?;
    let json = dir.join(format!("{}.json", r.study.name));
    let text = serde_json::to_string_pretty(r).map_err(io::Error::other)?;
    std::fs::write(&json, text + "\n")?;
    let csv = dir.join(format!("{}-generations.csv", r.study.name));
    let mut f = io::BufWriter::new(std::fs::File::create(&csv)?);
    writeln!(f, "generation,best,mean,worst,evaluations,time_s")?;
    for g in &r.records {
        writeln!(
            f,
            "{},{},{},{},{},{:.6}",
            g.generation, g.best, g.mean, g.worst, g.evaluations, g.time
        )?;
    }
    f.flush()?;
    Ok((json, csv))
}
