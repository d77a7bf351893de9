//! Holds the layer table of the crate's documentation (`lib.rs`) to the code: every
//! `crate::MODULE` path outside tests must name a module of a lower layer.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The table's layers: module name to layer number.
fn table(lib: &str) -> BTreeMap<String, usize> {
    let mut layers = BTreeMap::new();
    for line in lib.lines() {
        let Some(row) = line.strip_prefix("//! | ") else {
            continue;
        };
        let mut cells = row.split(" | ");
        let Some(n) = cells.next().and_then(|c| c.trim().parse::<usize>().ok()) else {
            continue;
        };
        for m in cells.next().unwrap_or("").split(',') {
            let name = m.trim().trim_start_matches("[`").trim_end_matches("`]");
            layers.insert(name.to_string(), n);
        }
    }
    layers
}

/// The crate modules a file's code (before its tests, outside comments) names.
fn imports(text: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        let code = line.split("//").next().unwrap_or("");
        for (i, _) in code.match_indices("crate::") {
            let name: String = code[i + 7..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            found.insert(name);
        }
    }
    found
}

/// Every `.rs` file under `dir` but test files, with the top-level module it belongs to.
fn files(src: &Path, dir: &Path, out: &mut Vec<(String, std::path::PathBuf)>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if path.is_dir() {
            files(src, &path, out);
        } else if path.extension().is_some_and(|x| x == "rs")
            && path.file_name().is_some_and(|n| n != "tests.rs")
        {
            let rel = path.strip_prefix(src).unwrap();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            let top = first.trim_end_matches(".rs").to_string();
            out.push((top, path));
        }
    }
}

#[test]
fn modules_import_only_from_the_layers_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let layers = table(&lib);
    // Every public module is in the table.
    for line in lib.lines() {
        if let Some(m) = line.strip_prefix("pub mod ") {
            let m = m.trim_end_matches(';');
            assert!(
                layers.contains_key(m),
                "module {m} is in no layer of lib.rs"
            );
        }
    }
    let mut all = vec![];
    files(&src, &src, &mut all);
    let mut wrong = vec![];
    for (top, path) in &all {
        if top == "lib" || top == "main" || top == "layers" {
            continue;
        }
        let here = layers[top.as_str()];
        for m in imports(&std::fs::read_to_string(path).unwrap()) {
            if m == *top {
                continue;
            }
            let there = *layers
                .get(&m)
                .unwrap_or_else(|| panic!("{}: crate::{m} is no module", path.display()));
            if there <= here {
                wrong.push(format!(
                    "{} (layer {here}) uses crate::{m} (layer {there})",
                    path.display()
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_check_sees_an_import_upwards_and_ignores_comments_and_tests() {
    let text = "use crate::a::B;\n// crate::c\nfn f() { crate::d::e() } // crate::f\n#[cfg(test)]\nuse crate::g;";
    let found: Vec<String> = imports(text).into_iter().collect();
    assert_eq!(found, ["a", "d"]);
    let t = table("//! | 1 | [`cli`] | x |\n//! | 2 | [`a`], [`b`] | y |\n//! not | 3 |");
    assert_eq!(t.len(), 3);
    assert_eq!((t["cli"], t["a"], t["b"]), (1, 2, 2));
}
