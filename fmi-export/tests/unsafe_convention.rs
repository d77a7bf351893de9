//! The unsafe convention, checked on the source: all of the layer's unsafe code is in
//! `abi.rs`, `abi3.rs` and the export macros (`lib.rs`), every other module forbids it, and every
//! `unsafe` block has a `// SAFETY:` comment on one of the lines just above it.

use std::path::Path;

fn source(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(name)).unwrap()
}

#[test]
fn every_unsafe_block_says_why_it_is_sound() {
    let mut blocks = 0;
    for file in ["abi.rs", "abi3.rs", "lib.rs", "logger.rs"] {
        let text = source(file);
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let code = line.split("//").next().unwrap();
            if !(code.contains("unsafe {") || code.contains("unsafe { &")) {
                continue;
            }
            blocks += 1;
            let above = &lines[i.saturating_sub(3)..i];
            assert!(
                above
                    .iter()
                    .any(|l| l.trim_start().starts_with("// SAFETY:"))
                    || line.contains("// SAFETY:"),
                "{file}:{}: an unsafe block without a // SAFETY: line: {line}",
                i + 1
            );
        }
    }
    assert!(
        blocks > 60,
        "only {blocks} unsafe blocks found: is the check reading the code?"
    );
}

#[test]
fn the_other_modules_forbid_unsafe_code() {
    for file in [
        "description.rs",
        "model.rs",
        "instance.rs",
        "lifecycle.rs",
        "states.rs",
        "build.rs",
    ] {
        assert!(
            source(file).contains("#![forbid(unsafe_code)]"),
            "{file} does not forbid unsafe code"
        );
    }
}
