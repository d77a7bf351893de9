//! Measured data (`--data FILE.csv`): a table with a `time` column (s) and named signals,
//! each column a signal of the expression language, `data.NAME` (the study's one data file)
//! or `FILE.NAME` (FILE the file's stem, when there are several), interpolated linearly onto
//! the communication points. A fit objective compares a simulated signal with a measured one,
//! e.g. `rms(a1 - data.a1)`.

use crate::table::{self, Table};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One column of a data file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Column {
    pub name: String,
    /// As the file gives it (`[m/s2]` header or unit row).
    pub unit: Option<String>,
    pub values: Vec<f64>,
}

/// A data file as read, checked: times increasing, every value finite. Serialised whole (a
/// worker gets its samples, not its path to read).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Data {
    /// How expressions name it: its file's stem (`meas` for `meas.csv`).
    pub name: String,
    pub path: PathBuf,
    pub t: Vec<f64>,
    pub columns: Vec<Column>,
    /// The header's line, for messages about a column.
    pub header_line: usize,
}

impl Data {
    /// Reads `path`; every message names the file (and the line, where there is one).
    pub fn read(path: &Path) -> Result<Data, String> {
        let err = |what: String| format!("data {}: {what}", path.display());
        let tab = Table::read(path, "time,a1 [m/s2]").map_err(err)?;
        let t = tab.times().map_err(err)?;
        let mut columns = vec![];
        for (i, name) in tab.names.iter().enumerate() {
            if name == "time" {
                continue;
            }
            if name.is_empty() {
                return Err(err(format!(
                    "line {}: column {} has no name: expected a name for every column",
                    tab.header_line,
                    i + 1
                )));
            }
            columns.push(Column {
                name: name.clone(),
                unit: tab.units[i].clone(),
                values: tab.values(i).map_err(err)?,
            });
        }
        if columns.is_empty() {
            return Err(err(
                "it has only a time column: expected named signals beside it, e.g. time,a1".into(),
            ));
        }
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "data".into());
        Ok(Data {
            name,
            path: path.to_path_buf(),
            t,
            columns,
            header_line: tab.header_line,
        })
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The first and last time (s).
    pub fn range(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// Column `c` at `t_k = k h`, `k = 0..=steps`, linear between the rows; NaN outside
    /// the file's times (a metric that needs those points is refused before it starts).
    pub fn sample(&self, c: &Column, h: f64, steps: usize) -> Vec<f64> {
        let (first, last) = self.range();
        let ts = &self.t;
        (0..=steps)
            .map(|k| {
                let t = k as f64 * h;
                let tol = 1e-9 * h;
                if t < first - tol || t > last + tol {
                    return f64::NAN;
                }
                let i = ts.partition_point(|&s| s <= t).clamp(1, ts.len() - 1);
                let f = ((t - ts[i - 1]) / (ts[i] - ts[i - 1])).clamp(0.0, 1.0);
                let y = &c.values;
                y[i - 1] + f * (y[i] - y[i - 1])
            })
            .collect()
    }

    /// Why the file cannot give samples over `from..to` s, if it cannot.
    pub fn check_covers(&self, from: f64, to: f64, h: f64) -> Result<(), String> {
        let (first, last) = self.range();
        let tol = 1e-9 * h;
        if from < first - tol || to > last + tol {
            return Err(format!(
                "data {} covers {}..{} s, but the metric needs {}..{} s: expected a file \
                 that covers the window (or a window inside the file's times)",
                self.path.display(),
                table::show(first),
                table::show(last),
                table::show(from),
                table::show(to)
            ));
        }
        Ok(())
    }
}

/// The data files of a study, named for expressions: the stems must differ, and with one
/// file `data.NAME` names its columns too.
pub fn check_names(files: &[Data]) -> Result<(), String> {
    for (j, d) in files.iter().enumerate() {
        if let Some(o) = files[..j].iter().find(|o| o.name == d.name) {
            return Err(format!(
                "--data {} and {}: both are named \"{}\" in expressions (the file's stem): \
                 expected files of different names",
                o.path.display(),
                d.path.display(),
                d.name
            ));
        }
        if d.name == "exc" {
            return Err(format!(
                "--data {}: \"exc\" names the floor's signals: expected a file of another name",
                d.path.display()
            ));
        }
    }
    Ok(())
}

/// The file an expression's `file.column` names among `files`: `data` is the only file.
pub fn find<'a>(files: &'a [Data], file: &str) -> Result<&'a Data, String> {
    if file == "data" {
        if let Some(d) = files.iter().find(|d| d.name == "data") {
            return Ok(d);
        }
        return match files {
            [one] => Ok(one),
            [] => Err("the study has no measured data: pass --data FILE.csv (or data = \"FILE.csv\" in the study file)".into()),
            many => Err(format!(
                "the study has {} data files, so data.NAME is ambiguous: name the file, e.g. {}",
                many.len(),
                many.iter()
                    .map(|d| format!("{}.NAME", d.name))
                    .collect::<Vec<_>>()
                    .join(" or ")
            )),
        };
    }
    files
        .iter()
        .find(|d| d.name == file)
        .ok_or_else(|| format!("no data file is named \"{file}\""))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn interpolation_onto_the_communication_points_by_hand() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "meas.csv",
            "time,a1 [m/s2],x\n0,1,0\n0.25,2,5\n0.75,-1,5\n1,0,7\n",
        );
        let d = Data::read(&p).unwrap();
        assert_eq!(d.name, "meas");
        let a = d.column("a1").unwrap();
        assert_eq!(a.unit.as_deref(), Some("m/s2"));
        // h = 0.1: t = 0.1 is 0.4 of the way from 1 to 2; 0.3 is 0.1 of the way from 2 to -1
        // (0.05 of 0.5 s); 0.8 is 0.2 of the way from -1 to 0.
        let s = d.sample(a, 0.1, 10);
        let hand = [
            1.0,
            1.4,
            1.8,
            2.0 - 3.0 * 0.1,
            2.0 - 3.0 * 0.3,
            2.0 - 3.0 * 0.5,
            2.0 - 3.0 * 0.7,
            2.0 - 3.0 * 0.9,
            -1.0 + 0.2,
            -1.0 + 0.6,
            0.0,
        ];
        for (k, (g, w)) in s.iter().zip(hand).enumerate() {
            assert!((g - w).abs() < 1e-12, "k = {k}: {g} vs {w}");
        }
        assert!(d.sample(a, 0.1, 11)[11].is_nan());
        let e = d.check_covers(0.0, 1.5, 0.1).unwrap_err();
        assert!(
            e.contains("covers 0..1 s, but the metric needs 0..1.5 s"),
            "{e}"
        );
    }

    #[test]
    fn bad_files_name_the_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        for (text, words) in [
            ("time,a1\n0,1\n0,2\n", "line 3: time 0 does not increase"),
            (
                "time,a1\n0,1\n1,NaN\n",
                "line 3: a1 = \"NaN\" is not a finite number",
            ),
            (
                "time,a1,a1\n0,1,1\n1,2,2\n",
                "line 1: the column \"a1\" is named twice",
            ),
            ("t,a1\n0,1\n1,2\n", "no \"time\" column"),
            ("time\n0\n1\n", "only a time column"),
        ] {
            let p = write(dir.path(), "bad.csv", text);
            let e = Data::read(&p).unwrap_err();
            assert!(e.starts_with(&format!("data {}: ", p.display())), "{e}");
            assert!(e.contains(words), "{text}: {e}");
        }
    }
}
