#!/usr/bin/env bash
# Installs what building and testing need on a fresh Debian machine:
#   - libclang (bindgen, through the fmi-sys crate, turns the FMI C headers into Rust);
#   - with --python: a venv at target/venv with FMPy, numpy, scipy and pytest (the
#     independent test harness), from tests/requirements.txt.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

if ! ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so'; then
  echo "setup: installing libclang-dev (needed by bindgen)"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libclang-dev >/dev/null
fi

if [ "${1:-}" = "--python" ]; then
  venv=$root/target/venv
  if [ ! -x "$venv/bin/python" ]; then
    echo "setup: creating $venv"
    python3 -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/tests/requirements.txt"
fi
