#!/usr/bin/env python3
"""Writes the FMI Cross-Check package of seat.fmu and vehicle.fmu, in the layout of the
Modelica Association's fmi-cross-check repository:

  OUT/fmus/<2.0|3.0>/<cs|me>/<linux64|win64>/seat-fmu/<version>/<seat|vehicle>/
      <model>.fmu       the archive (one per interface and platform, as the layout wants)
      <model>_in.csv    the inputs (the paper's sine floor; a seat force about its static value)
      <model>_ref.csv   the reference result, from the exact solution (not from the FMU)
      <model>_ref.opt   StartTime, StopTime, StepSize, RelTol
      ReadMe.txt        what the model is, how the reference was made and the command

Usage: target/venv/bin/python scripts/cross_check.py [--fmus target/fmu] [--out target/cross-check]

Every archive found is packaged: target/fmu/{seat,vehicle}.fmu (FMI 2.0) and
target/fmu/fmi3/{seat,vehicle}.fmu (FMI 3.0), under each interface their model description
offers (Co-Simulation, Model Exchange) and each platform they hold a binary for.

The reference is the exact solution of the model's equations, written independently of the
FMU in tests/test_fmpy.py (the seat: its 16 states from the paper's equations, scipy's matrix
exponential) and tests/test_system.py (the quarter car), for the way an importer drives it:
for Co-Simulation the inputs held over each step (FMPy sets no input derivatives), for Model
Exchange the inputs linear between the samples of _in.csv (as FMPy interpolates them). The
vehicle's ISO 8608 road is its own random road: the reference takes the road heights the FMU
reports (`z_r`, its generator is checked against ISO 8608 elsewhere) and solves the car's
dynamics exactly. tests/test_cross_check.py validates the package with FMPy's cross-check
functions and runs `python -m fmpy.cross_check --simulate` on it."""
import argparse
import re
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
from scipy.linalg import expm

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
import test_fmpy as seat_oracle  # noqa: E402  (the seat's exact solution)
import test_system as vehicle_oracle  # noqa: E402  (the quarter car's)

TOOL = "seat-fmu"
STOP, STEP = 5.0, 1e-3
# Model Exchange: an importer integrates between its own communication points and sets the
# inputs only there (FMPy's cross-check does: it picks StepSize as its output interval,
# doubled until at most 1000 points, and holds the inputs in between, whatever RelTol says).
# So the Model Exchange experiments last 1000 steps, and its communication points are the
# samples of _in.csv: the input it holds between them then differs from the linear one of
# the reference by one sample's change (about 1 % of each peak), not by eight.
STOP_ME = 1000 * STEP


def stop_of(kind):
    return STOP if kind == "cs" else STOP_ME
SEAT_OUT = ["x_se", "a_se", "x1", "a1", "x7", "ssws", "F_b", "F_total"]
VEHICLE_OUT = ["x_floor", "v_floor", "a_floor", "x_u", "v_u", "d_tyre"]
# binaries/<folder> for each cross-check platform, by FMI version.
PLATFORMS = {"2.0": {"linux64": "linux64", "win64": "win64"},
             "3.0": {"linux64": "x86_64-linux", "win64": "x86_64-windows"}}


def version():
    text = (ROOT / "Cargo.toml").read_text()
    return re.search(r'\[workspace\.package\][^\[]*?version\s*=\s*"([^"]+)"', text, re.S).group(1)


def describe(fmu):
    """(fmiVersion, interfaces 'cs'/'me', platforms, start values of the parameters)."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        names = z.namelist()
    ver = root.get("fmiVersion")
    kinds = [k for k, tag in (("cs", "CoSimulation"), ("me", "ModelExchange")) if root.find(tag) is not None]
    plats = [p for p, folder in PLATFORMS[ver].items()
             if any(n.startswith(f"binaries/{folder}/") for n in names)]
    starts = {}
    if ver == "2.0":
        for sv in root.iter("ScalarVariable"):
            r = sv.find("Real")
            if sv.get("causality") == "parameter" and r is not None and r.get("start") is not None:
                starts[sv.get("name")] = float(r.get("start"))
    else:
        for v in root.find("ModelVariables"):
            if v.get("causality") == "parameter" and v.get("start") is not None and v.tag == "Float64":
                starts[v.get("name")] = float(v.get("start"))
    return ver, kinds, plats, starts


def seat_reference(kind, p):
    t = np.round(np.arange(0.0, stop_of(kind) + STEP / 2, STEP), 12)
    xb, vb = seat_oracle.sine_floor(t)
    ref = seat_oracle.reference(p, t, xb, vb, STEP, hold="zoh" if kind == "cs" else "foh")
    inputs = {"x_b": xb, "v_b": vb}
    return t, inputs, {n: ref[n] for n in SEAT_OUT}


def vehicle_reference(fmu, kind, p):
    """The car under a seat force about its static value, on its own road (z_r from the FMU)."""
    from fmpy import simulate_fmu
    stop = stop_of(kind)
    t = np.round(np.arange(0.0, stop + STEP / 2, STEP), 12)
    f = p["F_static"] + 150.0 * np.sin(2 * np.pi * 1.7 * t) + 40.0 * np.cos(2 * np.pi * 6.1 * t)
    signal = np.array(list(zip(t, f)), dtype=[("time", float), ("F_seat", float)])
    road = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=stop, step_size=STEP,
                        output_interval=STEP, input=signal, output=["z_r"])
    zr = road["z_r"]
    Av, B0v, B1v = vehicle_oracle.vehicle_matrices(p)
    Phi, G0, G1 = vehicle_oracle.van_loan(Av, B0v, B1v, STEP)
    df = f[0] - p["F_static"]
    z = np.array([df / p["k_t"] + df / p["k_s"], df / p["k_t"], 0, 0])
    rows = [vehicle_oracle.vehicle_outputs(p, z, zr[0], f[0])]
    for k in range(len(t) - 1):
        # Co-Simulation holds F_seat; Model Exchange sees it linear between the samples.
        df1 = (f[k + 1] - f[k]) / STEP if kind == "me" else 0.0
        z = Phi @ z + G0 @ [zr[k], f[k] - p["F_static"]] + G1 @ [(zr[k + 1] - zr[k]) / STEP, df1]
        rows.append(vehicle_oracle.vehicle_outputs(p, z, zr[k + 1], f[k + 1] if kind == "me" else f[k]))
    ref = {n: np.array([r[n] for r in rows]) for n in VEHICLE_OUT}
    return t, {"F_seat": f}, ref


def write_csv(path, t, cols):
    names = ["time"] + list(cols)
    data = np.column_stack([t] + [cols[n] for n in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(f'"{n}"' for n in names), comments="", fmt="%.12g")


README = """{model}: {what}
FMI {ver} {kind_long}, platform {platform}, exported by {tool} {tool_version}
(the model's manual is documentation/index.html inside the FMU).

Simulation: 0 to {stop:g} s, communication step {step:g} s ({model}_ref.opt), inputs from
{model}_in.csv: {inputs}.

The reference {model}_ref.csv is not a simulation of this FMU: it is the exact solution of the
model's linear equations, written independently of the FMU's code with numpy and scipy
(matrix exponential of the state matrix augmented with the inputs), for {hold}.{road}

Command that made this package and its reference (from the repository's root, after
scripts/build-fmu.sh):

    {command}
"""


def package(fmu, model, out, tool_version, command):
    ver, kinds, plats, starts = describe(fmu)
    made = []
    for kind in kinds:
        if model == "seat":
            p = dict(seat_oracle.P, **{k: v for k, v in starts.items() if k in seat_oracle.P})
            t, inputs, ref = seat_reference(kind, p)
            what = "8-DOF seated driver on a seat suspension, driven by the floor's motion (the paper's sine: A = 0.025 m, D = 0.8 m, V = 6.38 m/s)"
            road = ""
        else:
            p = {k: starts[k] for k in ("m_s", "m_u", "k_s", "c_s", "k_t", "c_t", "F_static")}
            t, inputs, ref = vehicle_reference(fmu, kind, p)
            what = "quarter car on its own ISO 8608 road (class C, 20 m/s, seed 1), loaded by the seat's force"
            road = ("\nThe road is the FMU's own random ISO 8608 road: the reference takes its heights\n"
                    "z_r at the communication points from the FMU and solves the car's dynamics exactly.")
        for platform in plats:
            d = out / "fmus" / ver / kind / platform / TOOL / tool_version / model
            d.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(fmu, d / f"{model}.fmu")
            write_csv(d / f"{model}_in.csv", t, inputs)
            write_csv(d / f"{model}_ref.csv", t, ref)
            (d / f"{model}_ref.opt").write_text(
                f"StartTime, 0.0\nStopTime, {stop_of(kind)}\nStepSize, {STEP}\nRelTol, 1e-06\n")
            (d / "ReadMe.txt").write_text(README.format(
                model=model, what=what, ver=ver,
                kind_long="Co-Simulation" if kind == "cs" else "Model Exchange",
                platform=platform, tool=TOOL, tool_version=tool_version, stop=stop_of(kind), step=STEP,
                inputs=", ".join(inputs),
                hold=("inputs held over each communication step (no input derivatives)" if kind == "cs"
                      else "inputs linear between the samples of the input file"),
                road=road, command=command))
            made.append(d)
    return made


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmus", type=Path, default=ROOT / "target" / "fmu", help="where the archives are")
    ap.add_argument("--out", type=Path, default=ROOT / "target" / "cross-check", help="package folder")
    args = ap.parse_args(argv)
    command = "target/venv/bin/python scripts/cross_check.py" + (
        "" if args.fmus == ROOT / "target" / "fmu" else f" --fmus {args.fmus}") + (
        "" if args.out == ROOT / "target" / "cross-check" else f" --out {args.out}")
    found = [(args.fmus / sub / f"{m}.fmu", m) for sub in ("", "fmi3") for m in ("seat", "vehicle")]
    found = [(f, m) for f, m in found if f.is_file()]
    if not found:
        print(f"cross_check: no seat.fmu or vehicle.fmu in {args.fmus} (run scripts/build-fmu.sh)",
              file=sys.stderr)
        return 2
    if (args.out / "fmus").exists():
        shutil.rmtree(args.out / "fmus")
    tool_version = version()
    for fmu, model in found:
        for d in package(fmu, model, args.out, tool_version, command):
            print(f"cross_check: wrote {d.relative_to(args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
