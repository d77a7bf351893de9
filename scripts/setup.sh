#!/usr/bin/env bash
# Installs what building and testing need on a fresh Debian machine with Rust (rustup), each
# piece only when it is missing, so a second run takes about a second:
#   - libclang (bindgen, through the fmi-sys crate, turns the FMI C headers into Rust);
#   - for binaries/win64: the Rust target x86_64-pc-windows-gnu and the mingw-w64 toolchain;
#   - for binaries/linux64 (glibc 2.17): cargo-zigbuild (crates.io) and Zig (the ziglang
#     package, PyPI) in a venv at target/tools;
#   - with --tests: OpenMPI (openmpi-bin, libopenmpi-dev: the optimiser's --engine mpi
#     tests under mpirun), Slurm and munge (slurm-wlm, munge: the sbatch test on a
#     single-node cluster, scripts/slurm-local.sh), Wine (runs the win64 binary in the platform test), Chromium
#     (opens report.html in the browser test), xmllint (libxml2-utils: the SSP schema test)
#     and a venv at target/venv with FMPy, numpy, scipy, pytest and websockets (the
#     independent test harness), from tests/requirements.txt.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
zigbuild_version=0.24.1
zig_version=0.15.2

tests=false
case "${1:-}" in
  "") ;;
  --tests | --python) tests=true ;; # --python: its former name
  *) echo "usage: scripts/setup.sh [--tests]" >&2; exit 2 ;;
esac

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q 'ok installed'; }
packages=()
ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so' || packages+=(libclang-dev)
# The win32-threads compiler: its libgcc needs no libwinpthread, so seat.dll needs none.
command -v x86_64-w64-mingw32-gcc >/dev/null || packages+=(gcc-mingw-w64-x86-64-win32)
if $tests; then
  for p in wine wine64 chromium openmpi-bin libopenmpi-dev slurm-wlm munge libxml2-utils; do installed $p || packages+=($p); done
fi
if [ ${#packages[@]} -gt 0 ]; then
  echo "setup: installing ${packages[*]}"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    -o DPkg::Lock::Timeout=600 "${packages[@]}" >/dev/null
fi

if [ ! -d "$(rustc --print sysroot)/lib/rustlib/x86_64-pc-windows-gnu/lib" ]; then
  echo "setup: adding the Rust target x86_64-pc-windows-gnu"
  rustup target add x86_64-pc-windows-gnu
fi

if ! cargo install --list | grep -qx "cargo-zigbuild v$zigbuild_version:"; then
  echo "setup: installing cargo-zigbuild $zigbuild_version"
  cargo install --locked --quiet --version "$zigbuild_version" cargo-zigbuild
fi

tools=$root/target/tools
if [ ! -x "$tools/bin/python" ]; then
  echo "setup: creating $tools"
  python3 -m venv "$tools"
fi
if ! "$tools/bin/python" -c "import importlib.metadata as m, sys
sys.exit(m.version('ziglang') != '$zig_version')" 2>/dev/null; then
  echo "setup: installing Zig $zig_version (ziglang) in $tools"
  "$tools/bin/python" -m pip install -q --disable-pip-version-check "ziglang==$zig_version"
fi

if $tests; then
  venv=$root/target/venv
  if [ ! -x "$venv/bin/python" ]; then
    echo "setup: creating $venv"
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/tests/requirements.txt"
fi
