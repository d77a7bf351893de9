#!/usr/bin/env bash
# Mutation testing with cargo-mutants: small bugs are put into the code one at a time and the
# tests that concern it are run; a mutant the tests still pass is "missed". Per module below
# (the model, the FMI layer, the GA operators, the objective and metrics, the excitations) it
# runs only the fast tests that concern the module, and writes the score per module,
# caught / (caught + missed), to target/mutants/scores.md.
#
#   scripts/mutants.sh                    # every mutant (hours: see README, "Mutation testing")
#   scripts/mutants.sh --shard 0/10       # a deterministic sample: every 10th mutant per module
#   scripts/mutants.sh --in-diff main     # only mutants in lines changed against main
#   scripts/mutants.sh --iterate ...      # re-run only what the last run did not catch
#   scripts/mutants.sh --module ga,metrics --shard 3/10 -j 2
#
# Modules: model, fmi, ga, metrics, excitation (default: all). Other options are passed on to
# cargo mutants (e.g. --re 'nsga2'). The builds happen in a copy of the tree, into their own
# target directory (target/mutants/build), so the work tree and target/debug are never mutated.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

modules=model,fmi,ga,metrics,excitation
jobs=1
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
    -j | --jobs) jobs=$2; shift 2 ;;
    -h | --help) sed -n 2,16p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) pass+=("$1"); shift ;;
    esac
done

# Slow tests made small: the fuzz test's number of random sequences.
export FUZZ_CASES=${FUZZ_CASES:-300}
export CARGO_INCREMENTAL=${CARGO_INCREMENTAL:-0}
export CARGO_TARGET_DIR=$root/target/mutants/build
out=$root/target/mutants

# Per module: files to mutate, packages whose tests run, cargo test arguments, test timeout (s).
# Only tests that need no prebuilt FMU: a mutant must reach the code under test.
spec() {
    case "$1" in
    model)
        files=(fmu-seat/src/model/'*.rs')
        tests=fmu-seat
        targs=(--lib --test=model --test=fmi_in_process)
        timeout=120 ;;
    fmi)
        files=('fmi-export/src/*.rs' fmu-seat/src/fmu.rs)
        tests=fmi-export,fmu-seat
        targs=(--lib --test=layer --test=unsafe_convention --test=fmi_in_process)
        timeout=120 ;;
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
    *) echo "mutants.sh: unknown module '$1' (expected model, fmi, ga, metrics, excitation)" >&2
       exit 2 ;;
    esac
}

count() { [ -f "$1" ] && grep -c . "$1" || echo 0; }

IFS=, read -ra mods <<<"$modules"
for m in "${mods[@]}"; do spec "$m"; done # check the names before any long run
status=0
for m in "${mods[@]}"; do
    spec "$m"
    fargs=()
    for f in "${files[@]}"; do fargs+=(-f "$f"); done
    # The test targets go to both the build and the test command (-C), so a mutant builds
    # only the tests that run.
    for a in "${targs[@]}"; do fargs+=(-C "$a"); done
    echo "== $m"
    mkdir -p "$out/$m"
    start=$(date +%s)
    # Exit codes: 2 = some mutants missed, 3 = some timed out; both are results, not failures.
    rc=0
    cargo mutants --no-shuffle -j "$jobs" "${fargs[@]}" --test-package "$tests" \
        --timeout "$timeout" --build-timeout 900 --profile mutants \
        -o "$out/$m" "${pass[@]}" || rc=$?
    case $rc in 0 | 2 | 3) ;; *) status=$rc ;; esac
    echo "$(( $(date +%s) - start ))" >"$out/$m/seconds"
done

# The table, from every module's last outcome files.
{
    echo "| module | caught | missed | timeout | unviable | score | seconds |"
    echo "|---|---:|---:|---:|---:|---:|---:|"
    for m in model fmi ga metrics excitation; do
        d=$out/$m/mutants.out
        [ -d "$d" ] || continue
        c=$(count "$d/caught.txt"); s=$(count "$d/missed.txt")
        t=$(count "$d/timeout.txt"); u=$(count "$d/unviable.txt")
        score=$(awk -v c="$c" -v s="$s" 'BEGIN { if (c + s) printf "%.1f %%", 100 * c / (c + s); else print "-" }')
        echo "| $m | $c | $s | $t | $u | $score | $(cat "$out/$m/seconds" 2>/dev/null || echo -) |"
    done
} | tee "$out/scores.md"
for m in "${mods[@]}"; do
    [ -s "$out/$m/mutants.out/missed.txt" ] && { echo "missed in $m:"; cat "$out/$m/mutants.out/missed.txt"; }
done
exit $status
