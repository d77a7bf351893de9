//! No Rust file of the workspace compiles another by a `#[path]` attribute: code shared by
//! tests, benchmarks and examples lives in the test-support crate, a module in its own file
//! beside its parent, so nothing is compiled twice and every file has one owner.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy();
        if p.is_dir() {
            if name != "target" && !name.starts_with('.') {
                rust_files(&p, out);
            }
        } else if name.ends_with(".rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_file_is_included_by_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![];
    rust_files(&root, &mut files);
    assert!(
        files.len() > 100,
        "the workspace's sources were not found: {} files",
        files.len()
    );
    // Spelt in two pieces so that this file does not name it.
    let attribute = concat!("#[", "path");
    let found: Vec<String> = files
        .iter()
        .flat_map(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            text.lines()
                .enumerate()
                .filter(|(_, l)| l.trim_start().starts_with(attribute))
                .map(|(i, l)| format!("{}:{}: {}", f.display(), i + 1, l.trim()))
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(
        found.is_empty(),
        "files included by path (share them through the test-support crate instead):\n{}",
        found.join("\n")
    );
}
