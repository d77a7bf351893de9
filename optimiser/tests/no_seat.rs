//! The engine knows no model: no module of the optimiser names the seat's variables (`k_se`,
//! `c_se`, `x_b`, `v_b`, `a_b`) or the paper, in its code, its doc comments or its messages.
//! The seat's studies, the paper's published numbers and figures, its floors' settings and a
//! CSV floor's columns are data in seat.fmu's `resources/studies.toml`.

use std::path::{Path, PathBuf};

/// Whether `text` names one of the seat's variables or the paper as a word.
fn names_the_seat(text: &str) -> Option<String> {
    for line in text.lines() {
        for word in line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            let w = word.to_ascii_lowercase();
            let paper = w == "paper" || w == "papers" || w.starts_with("paper_");
            if paper || ["k_se", "c_se", "x_b", "v_b", "a_b"].contains(&word) {
                return Some(line.trim().to_string());
            }
        }
    }
    None
}

/// A source file's code before its unit tests (`#[cfg(test)]`), with `//` comments kept:
/// doc comments are what a reader of the module is told.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .take_while(|l| !l.trim_start().starts_with("#[cfg(test)]"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs")
            && p.file_name().is_some_and(|n| n != "tests.rs")
        {
            out.push(p);
        }
    }
}

#[test]
fn no_generic_module_names_the_seat_or_the_paper() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    sources(&src, &mut files);
    files.sort();
    let mut wrong = vec![];
    for f in &files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if let Some(line) = names_the_seat(&code(f)) {
            wrong.push(format!("{rel}: {line}"));
        }
    }
    assert!(files.len() > 50, "the sources were not found: {files:?}");
    assert!(
        wrong.is_empty(),
        "generic modules name the seat or the paper (its settings belong in seat.fmu's \
         resources/studies.toml):\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_check_sees_the_seat_as_a_word_only() {
    assert!(names_the_seat("let k = \"k_se\";").is_some());
    assert!(names_the_seat("/// the paper's optimum").is_some());
    assert!(names_the_seat("use crate::paper;").is_some());
    assert!(names_the_seat("bind x_b=x").is_some());
    assert!(names_the_seat("csv = \"x=x_b,v=v_b,a=a_b\"").is_some());
    assert!(names_the_seat(".max_by(|a, b| a.0.total_cmp(&b.0))").is_none());
    assert!(names_the_seat("let vb = v_base; // newspaper").is_none());
}
