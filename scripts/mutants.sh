#!/usr/bin/env bash
# Mutation testing with cargo-mutants: small bugs are put into the code one at a time and the
# tests that concern it are run; a mutant the tests still pass is "missed". Per module below
# (the model, the FMI layer, the GA operators, the objective and metrics, the excitations, the
# study's evaluations and checkpoints) it runs only the fast tests that concern the module, and
# writes the score per module, caught / (caught + missed), to target/mutants/scores.md.
#
#   scripts/mutants.sh                    # every mutant (days of one core: docs/mutants.md)
#   scripts/mutants.sh --shard 0/10       # a deterministic sample: every 10th mutant per module
#   scripts/mutants.sh --in-diff main     # only mutants in lines changed against main
#   scripts/mutants.sh --missed           # re-run only what the history has as missed or timeout
#   scripts/mutants.sh --module ga,metrics --shard 3/10 -j 2
#   scripts/mutants.sh --scores           # only the table of what the runs so far found
#
# Modules: model, fmi, ga, metrics, excitation, study (default: all). Other options are passed on to
# cargo mutants (e.g. --re 'nsga2'). The builds happen in a copy of the tree, into their own
# target directory (target/mutants/build), so the work tree and target/debug are never mutated.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

modules=model,fmi,ga,metrics,excitation,study
jobs=1
missed=0
pass=()
while [ $# -gt 0 ]; do
    case "$1" in
    --module) modules=$2; shift 2 ;;
    --shard) pass+=(--shard "$2" --sharding round-robin); shift 2 ;;
    --in-diff)
        # Mutants only on the lines a diff against REV touches.
        diff=$root/target/mutants/in-diff.patch
        mkdir -p "$root/target/mutants"
        git diff "$2" -- '*.rs' >"$diff"
        pass+=(--in-diff "$diff"); shift 2 ;;
    --missed) missed=1; shift ;;
    --scores) modules=; shift ;; # only the table of what earlier runs found
    -j | --jobs) jobs=$2; shift 2 ;;
    -h | --help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) pass+=("$1"); shift ;;
    esac
done

# Slow tests made small: the fuzz test's number of random sequences.
export FUZZ_CASES=${FUZZ_CASES:-300}
export CARGO_INCREMENTAL=${CARGO_INCREMENTAL:-0}
export CARGO_TARGET_DIR=$root/target/mutants/build
out=$root/target/mutants
mkdir -p "$out"
# Two runs that build the same crate in one target directory overwrite each other's test
# binaries, so one run at a time.
if [ -n "$modules" ]; then
    exec 9>"$out/.lock"
    flock -n 9 || { echo "mutants.sh: another run holds $out/.lock; wait for it to finish" >&2; exit 1; }
fi

# The seat's tests through the C API, on the library this build made (never a prebuilt FMU, so
# that they see the mutant): the fast ones; fmi_state (a minute) only for the FMI layer.
capi=(--test=fmi_values --test=fmi_state_checks --test=fmi_lifecycle --test=fmi_hardening
    --test=fmi_static_load --test=fuzz_sequences --test=fuzz_interfaces --test=acceleration
    --test=fmi_model_exchange --test=fmi3)
unset SEAT_FMU

# Per module: files to mutate, packages whose tests run, cargo test arguments, test timeout (s).
# Only tests that need no prebuilt FMU: a mutant must reach the code under test.
spec() {
    case "$1" in
    model)
        files=(fmu-seat/src/model/'*.rs' 'lti/src/*.rs')
        tests=fmu-seat,lti
        targs=(--lib --test=model --test=fmi_in_process "${capi[@]}")
        timeout=240 ;;
    fmi)
        files=('fmi-export/src/*.rs' fmu-seat/src/fmu.rs)
        tests=fmi-export,fmu-seat
        targs=(--lib --test=layer --test=unsafe_convention --test=fmi_in_process "${capi[@]}"
            --test=fmi_state)
        timeout=300 ;;
    ga)
        files=('optimiser/src/ga/*.rs')
        tests=optimiser
        targs=(--lib --test=ga_analytic --test=nsga2_analytic)
        timeout=240 ;;
    metrics)
        files=(optimiser/src/objective.rs 'optimiser/src/comfort/*.rs' optimiser/src/expr/plan.rs
            optimiser/src/expr/ast.rs)
        tests=optimiser
        targs=(--lib)
        timeout=120 ;;
    excitation)
        files=(optimiser/src/excitation.rs optimiser/src/road.rs optimiser/src/drive.rs)
        tests=optimiser
        targs=(--lib --test=road)
        timeout=120 ;;
    study)
        # The evaluations' pool and cache and the checkpoints: the end-to-end studies and
        # their resumption.
        files=(optimiser/src/evaluate.rs optimiser/src/checkpoint.rs optimiser/src/run.rs)
        tests=optimiser
        targs=(--lib --test=e2e --test=resume)
        timeout=240 ;;
    *) echo "mutants.sh: unknown module '$1' (expected model, fmi, ga, metrics, excitation, study)" >&2
       exit 2 ;;
    esac
}

# Appends the last run's outcome of each mutant to the module's history.tsv (name, outcome).
record() {
    local d=$out/$1/mutants.out o
    for o in caught missed timeout unviable; do
        [ -f "$d/$o.txt" ] && sed "s/\$/\t$o/" "$d/$o.txt" >>"$out/$1/history.tsv"
    done
    return 0
}

mods=()
[ -n "$modules" ] && IFS=, read -ra mods <<<"$modules"
for m in ${mods[@]+"${mods[@]}"}; do spec "$m"; done # check the names before any long run
status=0
for m in ${mods[@]+"${mods[@]}"}; do
    spec "$m"
    fargs=()
    for f in "${files[@]}"; do fargs+=(-f "$f"); done
    # The test targets go to both the build and the test command (-C), so a mutant builds
    # only the tests that run.
    for a in "${targs[@]}"; do fargs+=(-C "$a"); done
    if [ "$missed" = 1 ]; then
        # Only what the module's history last saw missed or timed out, each by its exact name.
        mapfile -t again < <(awk -F'\t' '{ last[$1] = $2 }
            END { for (k in last) if (last[k] == "missed" || last[k] == "timeout") print k }' \
            "$out/$m/history.tsv" 2>/dev/null | sort)
        if [ ${#again[@]} = 0 ]; then echo "== $m: nothing missed"; continue; fi
        for k in "${again[@]}"; do
            fargs+=(--re "^$(printf '%s' "$k" | sed 's/[][\.*+?(){}|^$]/\\&/g')\$")
        done
        # cargo-mutants tests the unmutated tree with the mutated packages' tests only, where
        # a module's test list names another package's (the layer's C-API tests are the
        # seat's): the full run checked the unmutated tree already.
        fargs+=(--baseline=skip)
    fi
    echo "== $m"
    mkdir -p "$out/$m"
    start=$(date +%s)
    # Exit codes: 2 = some mutants missed, 3 = some timed out; both are results, not failures.
    rc=0
    cargo mutants --no-shuffle -j "$jobs" "${fargs[@]}" --test-package "$tests" \
        --timeout "$timeout" --build-timeout 900 --profile mutants \
        -o "$out/$m" "${pass[@]}" || rc=$?
    case $rc in 0 | 2 | 3) ;; *) status=$rc ;; esac
    tested=$(cat "$out/$m/mutants.out/"{caught,missed,timeout,unviable}.txt 2>/dev/null | grep -c . || true)
    echo "$(( $(date +%s) - start )) $tested" >"$out/$m/seconds"
    record "$m"
done

# The table: per module, the latest outcome of every mutant any run tested (so an --iterate
# run, which skips what was caught, adds to the run before it).
{
    echo "| module | caught | missed | timeout | unviable | score | s per mutant (last run) |"
    echo "|---|---:|---:|---:|---:|---:|---:|"
    for m in model fmi ga metrics excitation study; do
        [ -f "$out/$m/history.tsv" ] || continue
        secs=0 tested=0
        [ -f "$out/$m/seconds" ] && read -r secs tested <"$out/$m/seconds"
        awk -F'\t' -v m="$m" -v secs="${secs:-0}" -v n="${tested:-0}" '
            { last[$1] = $2 }
            END {
                for (k in last) count[last[k]]++
                c = count["caught"] + 0; s = count["missed"] + 0
                printf "| %s | %d | %d | %d | %d | %s | %s |\n", m, c, s, count["timeout"] + 0,
                    count["unviable"] + 0, (c + s) ? sprintf("%.1f %%", 100 * c / (c + s)) : "-",
                    n ? sprintf("%.0f", secs / n) : "-"
            }' "$out/$m/history.tsv"
    done
} | tee "$out/scores.md"
for m in ${mods[@]+"${mods[@]}"}; do
    [ -f "$out/$m/history.tsv" ] || continue
    awk -F'\t' '{ last[$1] = $2 } END { for (k in last) if (last[k] == "missed") print "missed: " k }' \
        "$out/$m/history.tsv" | sort
done
exit $status
