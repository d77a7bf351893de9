//! Compiles the FMI logger callback: it is C-variadic, which stable Rust cannot define.
fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .compile("optimiser_fmu_logger");
}
