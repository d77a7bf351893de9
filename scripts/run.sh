#!/usr/bin/env bash
# The main job: builds seat.fmu and the optimiser, and runs the paper's two studies
# (sinusoidal and step floor) with `optimiser --fmu seat.fmu`: the optimum seat k_se, c_se
# beside the passive seat and the paper's Tables 4 and 6; results in results/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh
scripts/build-fmu.sh
cargo build --release -q -p optimiser
target/release/optimiser --fmu target/fmu/seat.fmu --out results "$@"
