//! `optimiser --fmu seat.fmu`: parses the flags and runs; see `optimiser::cli`.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let args = optimiser::cli::Args::parse();
    std::process::ExitCode::from(optimiser::cli::main(args))
}
