#!/usr/bin/env bash
# Builds seat.fmu: the release cdylib zipped with its model description, as FMI 2.0 lays it
# out (modelDescription.xml, binaries/linux64/seat.so, documentation/index.html).
# Usage: scripts/build-fmu.sh [OUTPUT]   (default target/fmu/seat.fmu)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/target/fmu/seat.fmu}
case "$out" in /*) ;; *) out=$PWD/$out ;; esac

cargo build --release -p fmu-seat --manifest-path "$root/Cargo.toml"

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/binaries/linux64" "$stage/documentation"
cp "$root/modelDescription/modelDescription.xml" "$stage/"
cp "$root/target/release/libseat.so" "$stage/binaries/linux64/seat.so"
python3 "$root/scripts/describe.py" html > "$stage/documentation/index.html"
mkdir -p "$(dirname "$out")"
rm -f "$out"
(cd "$stage" && python3 -m zipfile -c "$out" modelDescription.xml binaries documentation)
echo "built $out"
