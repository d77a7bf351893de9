#!/usr/bin/env bash
# The seat optimised inside the vehicle, beside the same seat optimised on the floor motion
# imposed: vehicle_seat.ssp on the vehicle's own ISO 8608 class C road at 20 m/s (its start
# values), 10 s at 1 ms, objective rms(wk(seat.a1)) (ISO 2631-1), travel peak(ssws) <= 0.02 m.
#
#   1. the passive seat in the vehicle: its floor motion (vehicle.x_floor, v_floor, a_floor)
#      recorded to OUT/floor.csv;
#   2. the one-way study: seat.fmu alone, that floor imposed (--excitation csv:OUT/floor.csv);
#   3. the coupled study: the system, the seat's force fed back to the vehicle, with the
#      one-way optimum scored beside its own (--reference);
#   4. the one-way study again with the coupled optimum scored beside (cheap, same result);
#   then the table OUT/summary.md; the reports of the two studies (objective maps on a 21 x 21
#   grid, histories, comfort) in OUT/report-coupled and OUT/report-one-way. Extra arguments go to both studies (e.g. --threads 1).
# Usage: scripts/system-study.sh [OUT] [optimiser flags...]   (OUT default results/system)
# SAG_LIMIT=0.05 (m) adds the static-deflection limit peak(sag) <= SAG_LIMIT to both studies.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=${1:-results/system}
shift || true
[ -f target/fmu/vehicle_seat.ssp ] || FMU_PLATFORMS=${FMU_PLATFORMS:-linux64} scripts/build-fmu.sh
cargo build --release -q -p optimiser
opt=target/release/optimiser
ssp=target/fmu/vehicle_seat.ssp
common=(--objective "rms(wk(a1))" --constraint "peak(ssws) <= 0.02" --seed 1 --no-progress)
system=(--param seat.k_se=5000..300000 --param seat.c_se=50..3000
        --objective "rms(wk(seat.a1))" --constraint "peak(seat.ssws) <= 0.02" --seed 1 --no-progress)
seat=(--param k_se=5000..300000 --param c_se=50..3000 "${common[@]}")
if [ -n "${SAG_LIMIT:-}" ]; then
  seat+=(--constraint "peak(sag) <= $SAG_LIMIT")
  system+=(--constraint "peak(seat.sag) <= $SAG_LIMIT")
fi
mkdir -p "$out"

# 1. The floor under the passive seat (a short GA; only the passive design's histories are used).
$opt --fmu $ssp --excitation none "${system[@]}" --population 6 --generations 1 --save-histories \
    --no-report --out "$out/floor-run" > /dev/null
python3 scripts/system_study.py floor "$out/floor-run/none-histories.csv" "$out/floor.csv"

# 2. One way: the recorded floor imposed on seat.fmu.
$opt --fmu target/fmu/seat.fmu --excitation "csv:$out/floor.csv" "${seat[@]}" --no-report --out "$out/one-way" "$@" > /dev/null
oneway=$(python3 scripts/system_study.py optimum "$out/one-way/floor.json" seat.)

# 3. Coupled: the seat in the vehicle, the one-way optimum scored there too.
$opt --fmu $ssp --excitation none "${system[@]}" --reference "$oneway" --save-histories \
    --report "$out/report-coupled" --report-grid 21 --out "$out/coupled" "$@"
coupled=$(python3 scripts/system_study.py optimum "$out/coupled/none.json" seat.)

# 4. The one-way study with the coupled optimum scored on the imposed floor.
$opt --fmu target/fmu/seat.fmu --excitation "csv:$out/floor.csv" "${seat[@]}" --reference "$coupled" \
    --report "$out/report-one-way" --report-grid 21 --out "$out/one-way" "$@"
echo
python3 scripts/system_study.py summary "$out"
