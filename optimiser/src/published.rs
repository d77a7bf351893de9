//! Published results a study is compared with, as data: a study file or an FMU's default
//! studies give them (`[[published]]` tables, one per floor), and the tables, the console and
//! the report print them beside ours. Never used to tune anything. A study without them has
//! no comparison column.
//!
//! ```toml
//! [[published]]
//! excitation = "sine"                         # the floor they were obtained on
//! source = "Smith (2020)"                     # in sentences: "ours against Smith (2020)'s ..."
//! name = "Smith"                              # in column heads: "ours − Smith"
//! heads = ["Smith passive", "Smith optimum"]  # the two designs' column heads
//! reference = "Smith's optimum"               # the published optimum, scored on the FMU
//! passive = { k = 20000.0 }                   # the published designs' parameters
//! optimum = { k = 5000.0 }
//! peaks = { a = [8.8, 1.9] }                  # peak |y| of outputs: passive, optimum
//! ```

use serde::Deserialize;
use std::collections::BTreeMap;

/// One floor's published results, and how the tables and report name them.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Published {
    /// The floor (an `--excitation` spec) the values belong to.
    pub excitation: String,
    /// Who published them, as a sentence names them ("the authors").
    pub source: String,
    /// A short name for column heads ("ours − NAME").
    pub name: String,
    /// Column heads of the published passive and optimum designs.
    pub heads: [String; 2],
    /// How the published optimum is named when it is scored beside ours.
    pub reference: String,
    /// The report's title when every study has published values.
    #[serde(default)]
    pub title: Option<String>,
    /// Headings of the report's tables of settings and of peaks.
    #[serde(default)]
    pub settings_table: Option<String>,
    #[serde(default)]
    pub peaks_table: Option<String>,
    /// How the figures and the table of settings call the passive design.
    #[serde(default)]
    pub passive_label: Option<String>,
    /// The published passive design's and optimum's parameter values, by name.
    #[serde(default)]
    pub passive: BTreeMap<String, f64>,
    #[serde(default)]
    pub optimum: BTreeMap<String, f64>,
    /// Peak |y| of outputs, `[passive, optimum]`, by output name.
    #[serde(default)]
    pub peaks: BTreeMap<String, [f64; 2]>,
    /// The figures of time histories to draw, in order (else one figure per unit).
    #[serde(default, rename = "figure")]
    pub figures: Vec<Figure>,
    /// What an output is, for the tables and figures (else the FMU's description).
    #[serde(default)]
    pub labels: BTreeMap<String, String>,
}

/// A figure of time histories as the source drew it.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Figure {
    /// File stem, e.g. `accelerations`.
    pub stem: String,
    pub title: String,
    pub outputs: Vec<String>,
    pub caption: String,
}

impl Published {
    /// The published passive and optimum values of a parameter, where both are given.
    pub fn setting(&self, name: &str) -> Option<(f64, f64)> {
        Some((*self.passive.get(name)?, *self.optimum.get(name)?))
    }

    /// The published values of a metric labelled `peak(OUTPUT)`, passive and optimum.
    pub fn metric(&self, label: &str) -> Option<(f64, f64)> {
        let output = label.strip_prefix("peak(")?.strip_suffix(')')?;
        self.peak(output)
    }

    /// The published peak |y| of an output, passive and optimum.
    pub fn peak(&self, output: &str) -> Option<(f64, f64)> {
        self.peaks.get(output).map(|p| (p[0], p[1]))
    }

    /// The published optimum in the order of `params`, when it gives every one of them.
    pub fn optimum_of(&self, params: &[&str]) -> Option<Vec<f64>> {
        params
            .iter()
            .map(|p| self.optimum.get(*p).copied())
            .collect()
    }

    /// What an output is, where the source names it.
    pub fn label(&self, output: &str) -> Option<&str> {
        self.labels.get(output).map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_with_its_defaults_and_answers_by_name() {
        let p: Published = toml::from_str(
            r#"
            excitation = "hump"
            source = "the authors"
            name = "authors"
            heads = ["theirs passive", "theirs best"]
            reference = "their optimum"
            passive = { k = 12.5, c = 3.0 }
            optimum = { k = 7.25 }
            peaks = { y2 = [0.75, 0.5] }
            [[figure]]
            stem = "s"
            title = "T"
            outputs = ["y2"]
            caption = "C"
            "#,
        )
        .unwrap();
        assert_eq!(p.setting("k"), Some((12.5, 7.25)));
        assert_eq!(p.setting("c"), None, "no published optimum for c");
        assert_eq!(p.metric("peak(y2)"), Some((0.75, 0.5)));
        assert_eq!(p.metric("rms(y2)"), None);
        assert_eq!(p.peak("y3"), None);
        assert_eq!(p.optimum_of(&["k"]), Some(vec![7.25]));
        assert_eq!(p.optimum_of(&["k", "c"]), None);
        assert_eq!(p.figures[0].outputs, ["y2"]);
        assert!(p.title.is_none() && p.labels.is_empty());
        let bad = toml::from_str::<Published>("excitation = \"sine\"\nsorce = \"x\"");
        assert!(bad.is_err());
    }
}
