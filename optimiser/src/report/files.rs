//! The machine-readable results: a JSON result and a per-generation CSV per study, and on
//! request the time histories as CSV. Each file is written atomically.

use crate::atomic;
use crate::results::{StudyResult, Traces};
use std::io;
use std::path::{Path, PathBuf};

/// Writes `DIR/NAME.json` and `DIR/NAME-generations.csv`; returns their paths.
pub fn write(dir: &Path, r: &StudyResult) -> io::Result<(PathBuf, PathBuf)> {
    std::fs::create_dir_all(dir)?;
    let json = dir.join(format!("{}.json", r.study.name));
    let text = serde_json::to_string_pretty(r).map_err(io::Error::other)?;
    atomic::write_bytes(&json, (text + "\n").as_bytes())?;
    let csv = dir.join(format!("{}-generations.csv", r.study.name));
    if r.study.is_pareto() {
        atomic::write(&csv, |f| {
            writeln!(
                f,
                "generation,front,feasible,hypervolume,evaluations,time_s"
            )?;
            for g in &r.pareto_records {
                writeln!(
                    f,
                    "{},{},{},{},{},{:.6}",
                    g.generation, g.front, g.feasible, g.hypervolume, g.evaluations, g.time
                )?;
            }
            Ok(())
        })?;
        write_front(dir, r)?;
        return Ok((json, csv));
    }
    atomic::write(&csv, |f| {
        // With constraints, the best design's violation and the feasible count as well.
        let constrained = !r.study.constraints.is_empty();
        if constrained {
            writeln!(
                f,
                "generation,best,mean,worst,best_violation,feasible,evaluations,time_s"
            )?;
        } else {
            writeln!(f, "generation,best,mean,worst,evaluations,time_s")?;
        }
        for g in &r.records {
            write!(f, "{},{},{},{},", g.generation, g.best, g.mean, g.worst)?;
            if constrained {
                write!(f, "{},{},", g.violation, g.feasible)?;
            }
            writeln!(f, "{},{:.6}", g.evaluations, g.time)?;
        }
        Ok(())
    })?;
    Ok((json, csv))
}

/// Writes `DIR/NAME-pareto.csv`: the parameter names, one column per objective (headed by
/// its expression, in the order given), then each constraint's value (headed by the
/// constraint), and with load cases every case's metrics; one row per feasible
/// non-dominated design. Returns its path.
pub fn write_front(dir: &Path, r: &StudyResult) -> io::Result<PathBuf> {
    let path = dir.join(format!("{}-pareto.csv", r.study.name));
    atomic::write(&path, |f| {
        let mut w = csv::Writer::from_writer(f);
        let s = &r.study;
        let header: Vec<String> = s
            .params
            .iter()
            .map(|p| p.name.clone())
            .chain(s.objectives().iter().map(|o| o.to_string()))
            .chain(s.constraints.iter().map(|c| c.to_string()))
            // With load cases, every case's metrics too (`rms(wk(a1))@heavy`).
            .chain(
                r.front
                    .first()
                    .filter(|_| s.has_cases())
                    .into_iter()
                    .flat_map(|p| p.metrics.iter().map(|m| m.name.clone())),
            )
            .collect();
        w.write_record(&header)?;
        for p in &r.front {
            let row: Vec<String> = p
                .params
                .iter()
                .chain(&p.objectives)
                .map(|n| n.value.to_string())
                .chain(p.constraints.iter().map(|c| c.value.to_string()))
                .chain(
                    p.metrics
                        .iter()
                        .filter(|_| s.has_cases())
                        .map(|m| m.value.to_string()),
                )
                .collect();
            w.write_record(&row)?;
        }
        w.flush()
    })?;
    Ok(path)
}

/// Writes `DIR/NAME-histories.csv`: `time [s]`, then for each output its passive history
/// (when there is one) and its optimum's, headed `NAME passive [UNIT]`, `NAME optimum [UNIT]`;
/// one row per communication point. Returns its path.
pub fn write_histories(dir: &Path, name: &str, tr: &Traces) -> io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{name}-histories.csv"));
    let head = |output: &str, which: &str, unit: &str| {
        if unit.is_empty() {
            format!("{output} {which}")
        } else {
            format!("{output} {which} [{unit}]")
        }
    };
    atomic::write(&path, |f| {
        let mut w = csv::Writer::from_writer(f);
        let mut header = vec!["time [s]".to_string()];
        for (n, u) in tr.names.iter().zip(&tr.units) {
            if tr.passive.is_some() {
                header.push(head(n, "passive", u));
            }
            header.push(head(n, "optimum", u));
        }
        w.write_record(&header)?;
        for (k, t) in tr.t.iter().enumerate() {
            let mut row = vec![t.to_string()];
            for j in 0..tr.names.len() {
                if let Some(p) = &tr.passive {
                    row.push(p[j][k].to_string());
                }
                row.push(tr.optimum[j][k].to_string());
            }
            w.write_record(&row)?;
        }
        w.flush()
    })?;
    Ok(path)
}
