#!/usr/bin/env python3
"""The Model Exchange figure of docs/fmi3.md: seat.fmu on the paper's 5 s sine floor in FMPy,
Model Exchange with CVODE (rtol 1e-10, the floor given to the solver continuously) against
FMPy's Co-Simulation of the same FMU (inputs held over each 1 ms step, as FMPy sets them;
its input derivatives fail in FMPy 0.3.32 for two inputs), each timed and each against the
exact solution of tests/test_fmpy.py for its own input (linear between the 1 ms points for
ME, held for CS).

Usage: target/venv/bin/python scripts/interop_figures.py [FMU]   (default target/fmu/seat.fmu;
target/fmu/fmi3/seat.fmu for FMI 3.0)
"""
import sys
import time
from pathlib import Path

import numpy as np
import fmpy.sundials
from fmpy import simulate_fmu

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from test_fmpy import P, reference, sine_floor  # noqa: E402

fmu = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "fmu" / "seat.fmu")
rhs = fmpy.sundials.CVodeSolver.f


def continuous(self, t, y, ydot, user_data):
    self.input.apply(t)
    return rhs(self, t, y, ydot, user_data)


fmpy.sundials.CVodeSolver.f = continuous
t = np.arange(0.0, 5.0 + 5e-4, 1e-3)
xb, vb = sine_floor(t)
signals = np.array(list(zip(t, xb, vb)), dtype=[("time", float), ("x_b", float), ("v_b", float)])
names = ["a1", "a_se", "ssws", "x1"]
exact = {"ModelExchange": reference(P, t, xb, vb, 1e-3, hold="foh"),
         "CoSimulation": reference(P, t, xb, vb, 1e-3, hold="zoh")}
runs = {}
for kind, kw in [("ModelExchange", dict(solver="CVode", relative_tolerance=1e-10)),
                 ("CoSimulation", {})]:
    start = time.perf_counter()
    r = simulate_fmu(fmu, fmi_type=kind, stop_time=5.0, output_interval=1e-3, input=signals,
                     output=names, **kw)
    runs[kind] = (time.perf_counter() - start, r)
print(f"{fmu}: 5 s of the sine floor, output every 1 ms")
print(f"| run | wall time (s) | max error / peak vs exact ({', '.join(names)}) |")
print("|---|---|---|")
for kind, (secs, r) in runs.items():
    ref = exact[kind]
    errs = [np.max(np.abs(r[n] - ref[n])) / np.max(np.abs(ref[n])) for n in names]
    print(f"| FMPy {kind} | {secs:.2f} | {' / '.join(f'{e:.1e}' for e in errs)} |")
print(f"ME takes {runs['ModelExchange'][0] / runs['CoSimulation'][0]:.0f} times as long as CS")
