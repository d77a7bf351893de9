//! CSV tables of signals against time, as floors (`csv:FILE`) and measured data (`--data
//! FILE`) are given: a header naming the columns, one of them `time` (s), optionally units
//! (a second line of units, or `NAME [UNIT]` headers), then rows of numbers.
//!
//! Read with the `csv` crate: cells may be padded with spaces, blank lines and lines starting
//! with `#` are skipped, and line numbers in messages count every line of the file, so a
//! message can point at the line to fix.

use std::path::{Path, PathBuf};

/// A table as read: the columns' names and units, and each row's cells with its line.
#[derive(Clone, Debug)]
pub struct Table {
    pub path: PathBuf,
    /// The column names, units taken off.
    pub names: Vec<String>,
    /// Each column's unit, when the file gives one.
    pub units: Vec<Option<String>>,
    /// The header's line (1-based).
    pub header_line: usize,
    rows: Vec<(usize, Vec<String>)>,
}

/// A number as a message shows it: `1e-300`, not three hundred zeros (as the expression
/// language prints its numbers).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `NAME [UNIT]` (or `NAME[UNIT]`) into its name and unit.
fn split_unit(h: &str) -> (String, Option<String>) {
    match (h.find('['), h.strip_suffix(']')) {
        (Some(i), Some(_)) if i > 0 => (
            h[..i].trim().to_string(),
            Some(h[i + 1..h.len() - 1].trim().to_string()).filter(|u| !u.is_empty()),
        ),
        _ => (h.to_string(), None),
    }
}

impl Table {
    /// Reads `path`; `what` names the kind of file in messages (`csv`, `data`) and `example`
    /// is a header to suggest for an empty file. Refuses an empty file, a header without a
    /// `time` column, a column named twice, and fewer than two rows.
    pub fn read(path: &Path, example: &str) -> Result<Table, String> {
        let text = std::fs::read(path).map_err(|e| format!("cannot read it: {e}"))?;
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(true)
            .comment(Some(b'#'))
            .from_reader(text.as_slice());
        let mut lines = Lines::new(&text);
        let mut csv_err = |e: csv::Error| {
            let line = e
                .position()
                .map(|p| format!("line {}: ", lines.of(p.byte() as usize)));
            let what = match e.kind() {
                csv::ErrorKind::Utf8 { .. } => "it is not UTF-8 text".into(),
                _ => e.to_string(),
            };
            format!("{}{what}", line.unwrap_or_default())
        };
        let header: Vec<String> = rdr
            .headers()
            .map_err(&mut csv_err)?
            .iter()
            .map(String::from)
            .collect();
        if header.iter().all(|h| h.is_empty()) {
            return Err(format!(
                "it is empty: expected a header line such as {example}"
            ));
        }
        let header_line = Lines::new(&text).of(0);
        let (names, mut units): (Vec<String>, Vec<Option<String>>) =
            header.iter().map(|h| split_unit(h)).unzip();
        for (j, n) in names.iter().enumerate() {
            if let Some(i) = names[..j].iter().position(|m| m == n) {
                return Err(format!(
                    "line {header_line}: the column \"{n}\" is named twice (columns {} and {}): \
                     expected each name once",
                    i + 1,
                    j + 1
                ));
            }
        }
        let ti = names
            .iter()
            .position(|h| h == "time")
            .ok_or_else(|| format!("no \"time\" column in the header {header:?}"))?;
        let mut rows = vec![];
        let mut lines = Lines::new(&text);
        for record in rdr.records() {
            let record = record.map_err(&mut csv_err)?;
            if record.iter().all(str::is_empty) {
                continue; // a line of spaces
            }
            let line = lines.of(record.position().map_or(0, |p| p.byte() as usize));
            let cells: Vec<String> = record.iter().map(String::from).collect();
            // A line of units under the header: its time cell is not a number.
            let unit_row = rows.is_empty()
                && units.iter().all(Option::is_none)
                && cells.get(ti).is_some_and(|c| {
                    let c = c.trim_matches(['[', ']']);
                    !c.is_empty() && c.parse::<f64>().is_err() && c.chars().any(char::is_alphabetic)
                });
            if unit_row && !names.iter().any(|n| n.is_empty()) {
                units = (0..names.len())
                    .map(|i| {
                        cells
                            .get(i)
                            .map(|c| c.trim_matches(['[', ']']).trim().to_string())
                            .filter(|c| !c.is_empty())
                    })
                    .collect();
                continue;
            }
            rows.push((line, cells));
        }
        if rows.len() < 2 {
            return Err("expected at least two rows".into());
        }
        Ok(Table {
            path: path.to_path_buf(),
            names,
            units,
            header_line,
            rows,
        })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|h| h == name)
    }

    /// Column `i`'s values, each a finite number (else the message names its line).
    pub fn values(&self, i: usize) -> Result<Vec<f64>, String> {
        let name = &self.names[i];
        self.rows
            .iter()
            .map(|(line, cells)| {
                let s = cells
                    .get(i)
                    .ok_or_else(|| format!("line {line}: no {name} value"))?;
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("line {line}: {name} = \"{s}\" is not a finite number"))
            })
            .collect()
    }

    /// The `time` column, checked to increase from row to row.
    pub fn times(&self) -> Result<Vec<f64>, String> {
        let ti = self.column("time").expect("checked when read");
        let t = self.values(ti)?;
        for (k, w) in t.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(format!(
                    "line {}: time {} does not increase (after {})",
                    self.rows[k + 1].0,
                    show(w[1]),
                    show(w[0])
                ));
            }
        }
        Ok(t)
    }

    /// The line of row `k` (from 0).
    pub fn line(&self, k: usize) -> usize {
        self.rows[k].0
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

/// Line numbers of records in a CSV text, counting every line. The `csv` crate places a record
/// at the end of the one before it, blank and comment lines in between included, so the
/// record's own line is the first after that which is neither.
struct Lines<'a> {
    text: &'a [u8],
    /// A byte offset and the line it lies on, to count on from.
    at: (usize, usize),
}

impl<'a> Lines<'a> {
    fn new(text: &'a [u8]) -> Self {
        Lines { text, at: (0, 1) }
    }

    /// The line of the record placed at byte `from`.
    fn of(&mut self, from: usize) -> usize {
        let t = self.text;
        let mut i = from.min(t.len());
        loop {
            while i < t.len() && matches!(t[i], b'\r' | b'\n') {
                i += 1;
            }
            let start = i;
            let end = t[i..]
                .iter()
                .position(|&c| c == b'\n')
                .map_or(t.len(), |e| i + e);
            let blank = t[i..end].iter().all(|c| c.is_ascii_whitespace());
            if end < t.len() && (t.get(i) == Some(&b'#') || blank) {
                i = end;
            } else {
                i = start;
                break;
            }
        }
        let (mut b, mut line) = if i >= self.at.0 { self.at } else { (0, 1) };
        line += t[b..i].iter().filter(|&&c| c == b'\n').count();
        b = i;
        self.at = (b, line);
        line
    }
}

/// Central differences of `y` over `t` inside, one-sided at the ends; a value that is not
/// finite (the difference overflows) is refused at the line of its row.
pub fn derivative(table: &Table, t: &[f64], y: &[f64], of: &str) -> Result<Vec<f64>, String> {
    let n = t.len();
    (0..n)
        .map(|i| {
            let (p, q) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let d = (y[q] - y[p]) / (t[q] - t[p]);
            if d.is_finite() {
                Ok(d)
            } else {
                Err(format!(
                    "line {}: the derivative of {of} there, ({} - {}) / ({} - {}), is not a \
                     finite number: expected values whose differences fit a double",
                    table.line(i),
                    show(y[q]),
                    show(y[p]),
                    show(t[q]),
                    show(t[p])
                ))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> Result<Table, String> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, text).unwrap();
        Table::read(&p, "time,a1")
    }

    #[test]
    fn units_from_a_unit_row_or_the_headers() {
        let t = table("time,a1,x\ns,m/s2,[m]\n0,1,2\n1,3,4\n").unwrap();
        assert_eq!(t.names, ["time", "a1", "x"]);
        assert_eq!(
            t.units,
            [Some("s".into()), Some("m/s2".into()), Some("m".into())]
        );
        assert_eq!(t.values(1).unwrap(), [1.0, 3.0]);
        assert_eq!(t.line(0), 3);
        let t = table("# m\ntime [s], a1[m/s2], x\n0,1,2\n1,3,4\n").unwrap();
        assert_eq!(t.names, ["time", "a1", "x"]);
        assert_eq!(t.units, [Some("s".into()), Some("m/s2".into()), None]);
        assert_eq!(t.header_line, 2);
    }

    #[test]
    fn bad_tables_name_the_line() {
        let e = table("time,x_b,x_b\n0,0,0\n1,1,1\n").unwrap_err();
        assert!(
            e.contains("line 1: the column \"x_b\" is named twice (columns 2 and 3)"),
            "{e}"
        );
        let t = table("time,a\n0,1\n1,nan\n").unwrap();
        let e = t.values(1).unwrap_err();
        assert!(
            e.contains("line 3: a = \"nan\" is not a finite number"),
            "{e}"
        );
        let t = table("time,a\n0,1\n\n1e-300,2\n").unwrap();
        assert_eq!(t.times().unwrap(), [0.0, 1e-300]);
        let t = table("time,a\n1e-300,1\n\n1e-300,2\n").unwrap();
        let e = t.times().unwrap_err();
        assert!(
            e.contains("line 4: time 1e-300 does not increase (after 1e-300)"),
            "{e}"
        );
        let t = table("time,x\n0,1e308\n1,-1e308\n2,0\n").unwrap();
        let (tt, x) = (t.times().unwrap(), t.values(1).unwrap());
        let e = derivative(&t, &tt, &x, "x").unwrap_err();
        assert!(e.starts_with("line 2: the derivative of x"), "{e}");
    }
}
