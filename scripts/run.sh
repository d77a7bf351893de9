#!/usr/bin/env bash
# The main job: builds seat.fmu and simulates the paper's passive seat on the sinusoidal
# floor through the FMI C API, printing the peak responses beside the paper's Table 6.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh
scripts/build-fmu.sh
cargo run --release -q -p fmu-seat --example passive -- "$root/target/fmu/seat.fmu"
