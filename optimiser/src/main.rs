//! `optimiser --fmu seat.fmu`: parses the flags and runs; see `optimiser::cli`.

fn main() -> std::process::ExitCode {
    let args = optimiser::cli::Args::from_command_line(std::env::args_os().collect())
        .unwrap_or_else(|e| e.exit());
    std::process::ExitCode::from(optimiser::cli::main(args))
}
