#!/usr/bin/env bash
# Runs every test: installs what they need, builds seat.fmu (linux64 and win64), runs the
# Rust tests (model, FMI layer through the C API, benchmarks once each as smoke tests, the
# optimiser's MPI engine under mpirun and Slurm), the
# FMPy cross-checks and the platform tests (tests/platform: the win64 binary under Wine
# against the linux64 one).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh --tests
scripts/build-fmu.sh
export SEAT_FMU=$root/target/fmu/seat.fmu
# One build for every test: the optimiser with its cargo feature mpi, so that the --engine mpi
# tests (tests/mpi.rs under mpirun, tests/slurm.rs under srun in a single-node Slurm) run
# with the rest and nothing is compiled twice. The feature only adds code: the other engines
# are the same as in the default build (scripts/run.sh builds without it).
cargo test --workspace --all-targets --features optimiser/mpi
# The Python tests use the optimiser that build made (without OPTIMISER they would build it
# again, without the feature).
export OPTIMISER=$root/target/debug/optimiser
target/venv/bin/python -m pytest -v -s tests
