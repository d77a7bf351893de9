#!/usr/bin/env bash
# Fetches uPlot (the plotting library of report.html) from the npm registry at the pinned
# version, checks the package's integrity, and writes its minified script, its style sheet and
# its licence to optimiser/src/report/vendor/uplot/, where the optimiser includes them in its
# binary. Run it only to move to another version (change both pins below); the files are
# committed, so building needs no network.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
version=1.6.32
integrity=sha512-KIMVnG68zvu5XXUbC4LQEPnhwOxBuLyW1AHtpm6IKTXImkbLgkMy+jabjLgSLMasNuGGzQm/ep3tOkyTxpiQIw==
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
npm pack --silent "uplot@$version" >/dev/null
got=$(npm view "uplot@$version" dist.integrity)
want=sha512-$(openssl dgst -sha512 -binary "uplot-$version.tgz" | base64 -w0)
[ "$got" = "$integrity" ] && [ "$want" = "$integrity" ] || {
  echo "vendor-uplot: uplot@$version integrity $want, expected $integrity" >&2; exit 1; }
tar xzf "uplot-$version.tgz"
out=$root/optimiser/src/report/vendor/uplot
mkdir -p "$out"
cp package/dist/uPlot.iife.min.js package/dist/uPlot.min.css package/LICENSE "$out/"
echo "$version" >"$out/VERSION"
echo "vendor-uplot: uplot $version in $out"
