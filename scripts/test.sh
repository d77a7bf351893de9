#!/usr/bin/env bash
# Runs every test: installs what they need, builds seat.fmu, runs the Rust tests (model,
# FMI layer through the C API, benchmarks once each as smoke tests) and the FMPy
# cross-checks.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh --python
scripts/build-fmu.sh
export SEAT_FMU=$root/target/fmu/seat.fmu
cargo test --workspace --all-targets
target/venv/bin/python -m pytest -v -s tests
