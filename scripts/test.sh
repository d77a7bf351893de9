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
cargo test --workspace --all-targets
# --engine mpi under mpirun, and under srun in a single-node Slurm (sbatch): the optimiser
# built with its cargo feature mpi, once for both.
cargo test -p optimiser --features mpi --test mpi --test slurm
target/venv/bin/python -m pytest -v -s tests
