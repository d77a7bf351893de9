#!/usr/bin/env bash
# Builds seat.fmu and vehicle.fmu for every platform: the release cdylibs of fmu-seat and
# fmu-vehicle for each, zipped with their model descriptions, as FMI 2.0 lays it out:
#   modelDescription.xml
#   binaries/linux64/seat.so    x86_64 Linux, needs glibc 2.17 or newer (cargo zigbuild)
#   binaries/win64/seat.dll     x86_64 Windows, needs only system DLLs (mingw-w64)
#   documentation/index.html
#   documentation/license.txt
#   resources/studies.toml      the seat's default studies (modelDescription/resources/)
# (vehicle.so, vehicle.dll likewise), then the system vehicle_seat.ssp (SSP 1.0: the two FMUs
# under resources/ and SystemStructure.ssd, scripts/make_ssp.py), all in one folder; and the
# FMI 3.0 archives fmi3/seat.fmu and fmi3/vehicle.fmu beside them: the same binaries (they
# export fmi2* and fmi3*) under FMI 3.0's platform folders (binaries/x86_64-linux,
# binaries/x86_64-windows), with the FMI 3.0 model description written from the FMI 2.0 source
# by fmi-export's fmi3-description, and their system fmi3/vehicle_seat.ssp.
# Usage: scripts/build-fmu.sh [OUTPUT]   (default target/fmu/seat.fmu; vehicle.fmu and
# vehicle_seat.ssp go beside it)
# FMU_PLATFORMS="linux64" (a subset of "linux64 win64", the default) builds fewer binaries.
# The toolchains come from scripts/setup.sh, which this runs first (quick when installed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/target/fmu/seat.fmu}
case "$out" in /*) ;; *) out=$PWD/$out ;; esac
platforms=${FMU_PLATFORMS:-linux64 win64}
glibc=2.17

"$root/scripts/setup.sh"
cd "$root" # .cargo/config.toml holds the cross-build settings

stage=$(mktemp -d)
vstage=$(mktemp -d)
trap 'rm -rf "$stage" "$vstage"' EXIT
for platform in $platforms; do
  mkdir -p "$stage/binaries/$platform" "$vstage/binaries/$platform"
  case $platform in
    linux64)
      zig_python=$root/target/tools/bin/python
      export CARGO_ZIGBUILD_PYTHON_PATH=$zig_python
      # bindgen (fmi-sys) parses the FMI headers against Zig's glibc headers. cargo-zigbuild
      # passes it their directories as Zig prints them, relative to the current directory
      # when below it, which bindgen (run elsewhere) cannot use: give them again, absolute.
      includes=$(cd / && "$zig_python" -m ziglang cc -target "x86_64-linux-gnu.$glibc" \
        -E -v -x c /dev/null 2>&1 >/dev/null |
        sed -n "/<\.\.\.> search starts here/,/End of search list/s/^ \(\/.*\)/-isystem '\1'/p" |
        tr '\n' ' ')
      if [ -z "$includes" ]; then
        echo "build-fmu: zig cc printed no include directory for x86_64-linux-gnu.$glibc" >&2
        exit 1
      fi
      BINDGEN_EXTRA_CLANG_ARGS=$includes \
        cargo zigbuild --release -p fmu-seat -p fmu-vehicle --target "x86_64-unknown-linux-gnu.$glibc"
      cp target/x86_64-unknown-linux-gnu/release/libseat.so "$stage/binaries/linux64/seat.so"
      cp target/x86_64-unknown-linux-gnu/release/libvehicle.so "$vstage/binaries/linux64/vehicle.so"
      ;;
    win64)
      # libclang finds the mingw-w64 headers but not the compiler's own (mm_malloc.h).
      BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu="-isystem $(x86_64-w64-mingw32-gcc -print-file-name=include)" \
        cargo build --release -p fmu-seat -p fmu-vehicle --target x86_64-pc-windows-gnu
      cp target/x86_64-pc-windows-gnu/release/seat.dll "$stage/binaries/win64/seat.dll"
      cp target/x86_64-pc-windows-gnu/release/vehicle.dll "$vstage/binaries/win64/vehicle.dll"
      ;;
    *)
      echo "build-fmu: unknown platform $platform in FMU_PLATFORMS (expected linux64, win64)" >&2
      exit 2
      ;;
  esac
done

# The licence (MIT OR Apache-2.0, both texts) as one file, for documentation/license.txt
# (FMI 2.0: beside index.html; FMI 3.0 names it documentation/licenses/license.txt).
license() { printf 'seat-fmu is licensed under MIT OR Apache-2.0, at your option.\n\n'; cat LICENSE-MIT; printf '\n\n'; cat LICENSE-APACHE; }

mkdir -p "$stage/documentation"
license > "$stage/documentation/license.txt"
cp modelDescription/modelDescription.xml "$stage/"
cp -r modelDescription/resources "$stage/"
python3 scripts/describe.py html > "$stage/documentation/index.html"
mkdir -p "$(dirname "$out")"
rm -f "$out"
(cd "$stage" && python3 -m zipfile -c "$out" modelDescription.xml binaries documentation resources)
echo "built $out ($platforms)"

dir=$(dirname "$out")
mkdir -p "$vstage/documentation"
license > "$vstage/documentation/license.txt"
cp modelDescription/vehicle/modelDescription.xml "$vstage/"
python3 scripts/describe_vehicle.py html > "$vstage/documentation/index.html"
rm -f "$dir/vehicle.fmu"
(cd "$vstage" && python3 -m zipfile -c "$dir/vehicle.fmu" modelDescription.xml binaries documentation)
echo "built $dir/vehicle.fmu ($platforms)"
python3 scripts/make_ssp.py "$dir/vehicle.fmu" "$out" "$dir/vehicle_seat.ssp"
echo "built $dir/vehicle_seat.ssp"

cargo build -q -p fmi-export --features build --bin fmi3-description
mkdir -p "$dir/fmi3"
for fmu in seat vehicle; do
  from=$stage xml=modelDescription/modelDescription.xml
  if [ $fmu = vehicle ]; then from=$vstage xml=modelDescription/vehicle/modelDescription.xml; fi
  s3=$(mktemp -d)
  for platform in $platforms; do
    case $platform in
      linux64) mkdir -p "$s3/binaries/x86_64-linux" && cp "$from/binaries/linux64/$fmu.so" "$s3/binaries/x86_64-linux/" ;;
      win64) mkdir -p "$s3/binaries/x86_64-windows" && cp "$from/binaries/win64/$fmu.dll" "$s3/binaries/x86_64-windows/" ;;
    esac
  done
  cp -r "$from/documentation" "$s3/"
  # FMI 3.0 keeps licences in documentation/licenses/.
  mkdir -p "$s3/documentation/licenses"
  mv "$s3/documentation/license.txt" "$s3/documentation/licenses/license.txt"
  target/debug/fmi3-description "$xml" "$s3/modelDescription.xml"
  rm -f "$dir/fmi3/$fmu.fmu"
  (cd "$s3" && python3 -m zipfile -c "$dir/fmi3/$fmu.fmu" modelDescription.xml binaries documentation)
  rm -rf "$s3"
  echo "built $dir/fmi3/$fmu.fmu (FMI 3.0, $platforms)"
done
python3 scripts/make_ssp.py "$dir/fmi3/vehicle.fmu" "$dir/fmi3/seat.fmu" "$dir/fmi3/vehicle_seat.ssp"
echo "built $dir/fmi3/vehicle_seat.ssp (SSP 1.0 of the FMI 3.0 archives)"
