#!/usr/bin/env bash
# Regenerates docs/report/ (report.md and its figures, shown in the README and docs) from the main
# job, so the README shows what `scripts/run.sh` produces. A test checks docs/ is current.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
rm -rf docs/report
scripts/run.sh --report docs/report
