#!/usr/bin/env bash
# The same work done by ours and by what a user would pick instead, in one run on this machine,
# with the ratios (docs/speed.md): one seat evaluation (ours against FMPy's simulate_fmu and an
# FMPy FMU2Slave loop), one vehicle+seat system evaluation (ours against libcosim on the same
# SSP), and an NSGA-II study of the seat (ours against pymoo's NSGA-II evaluating through
# FMPy). Takes about two minutes; not part of CI (it measures, it does not test).
# Usage: scripts/bench-peers.sh [--quick]   (--quick: fewer repetitions, for a smoke run)
# Needs the release FMUs (scripts/build-fmu.sh) and the test venv (scripts/setup.sh --tests);
# builds the release optimiser.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
for f in target/fmu/seat.fmu target/fmu/vehicle_seat.ssp; do
  if [ ! -f "$f" ]; then
    echo "bench-peers: $f is missing: run scripts/build-fmu.sh first" >&2
    exit 2
  fi
done
if [ ! -x target/venv/bin/python ]; then
  echo "bench-peers: no test venv at target/venv: run scripts/setup.sh --tests first" >&2
  exit 2
fi
cargo build --release -q -p optimiser --bin optimiser
exec target/venv/bin/python scripts/bench_peers.py --optimiser target/release/optimiser \
  --fmus target/fmu "$@"
