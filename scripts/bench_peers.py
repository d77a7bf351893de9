"""The same work done by ours and by its peers, timed in one run on one machine
(scripts/bench-peers.sh runs this; docs/speed.md shows its output).

- one seat evaluation: the paper's sine floor, 5 s at 1 ms, first-order hold of the inputs,
  rms(wk(a1)): `optimiser --evaluate` against FMPy's `simulate_fmu` (then Wk and the rms in
  scipy) and against an FMPy `FMU2Slave` loop doing what our master does (set x_b, v_b and
  their derivatives, step, get a1; Wk and rms in scipy);
- one vehicle+seat system evaluation: vehicle_seat.ssp, 10 s at 1 ms, rms(wk(seat.a1)):
  `optimiser --evaluate` against libcosim (libcosimpy, logging off, an observer on seat.a1);
- an NSGA-II study of the seat, objectives rms(wk(a1)) and peak(ssws), k_se and c_se within
  the default bounds: `optimiser` against pymoo's NSGA-II evaluating through the FMU2Slave
  loop, for a small budget, and the ratio projected to 100 x 100 (pymoo's time per
  evaluation times 10 000 against our measured 100 x 100).

Ours is the optimiser binary on one thread in process, timed from outside like the peers;
a per-evaluation time is the difference of two runs (N and 1 designs) over N - 1, so start-up
is left out on both sides (the peers' FMU loading is outside their timed loop too, except
libcosim's, which has no reset: its execution is made anew per evaluation, as a user must).
Every time is the best of a few repetitions (the machine is shared).
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from test_optimiser_reference import bilinear_sos, sine  # noqa: E402  (the tests' Wk and floor)

from scipy import signal  # noqa: E402

H = 1e-3
SEAT_STOP = 5.0
DESIGN = (19600.0, 2156.0)
BOUNDS = ((5000.0, 300000.0), (50.0, 1000.0))


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def rms_wk(a1):
    w = signal.sosfilt(bilinear_sos("wk", H), a1)
    return math.sqrt(np.mean(w * w))


# ---- ours ----

def ours(args, fmu, extra, designs):
    cmd = [str(args.optimiser), "--fmu", str(fmu), "--in-process", "--threads", "1",
           "--no-progress", "--no-report", "--out", tempfile.mkdtemp(prefix="bench-peers-")]
    cmd += extra
    for d in designs:
        cmd += ["--evaluate", d]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def ours_per_evaluation(args, fmu, extra, design, n, repeat):
    one = best(lambda: ours(args, fmu, extra, [design]), repeat)
    many = best(lambda: ours(args, fmu, extra, [design] * n), repeat)
    return (many - one) / (n - 1)


# ---- FMPy ----

def fmpy_simulate(fmu):
    from fmpy import simulate_fmu
    t = np.arange(0, round(SEAT_STOP / H) + 1) * H
    x, v, _ = sine(t)
    inputs = np.array(list(zip(t, x, v)), dtype=[("time", float), ("x_b", float), ("v_b", float)])

    def run():
        res = simulate_fmu(str(fmu), stop_time=SEAT_STOP, step_size=H, output_interval=H,
                           start_values={"k_se": DESIGN[0], "c_se": DESIGN[1]},
                           input=inputs, output=["a1"])
        return rms_wk(res["a1"])
    return run


class SeatSlave:
    """The seat through FMPy's FMU2Slave, driven as our master drives it."""

    def __init__(self, fmu):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.dir = extract(str(fmu))
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=self.dir,
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="peer")
        self.slave.instantiate()
        t = np.arange(0, round(SEAT_STOP / H) + 1) * H
        self.x, self.v, _ = sine(t)
        self.dx, self.dv = np.diff(self.x) / H, np.diff(self.v) / H
        self.fresh = True

    def evaluate(self, k_se, c_se):
        s, vr = self.slave, self.vr
        if not self.fresh:
            s.reset()
        self.fresh = False
        inputs, params, out = [vr["x_b"], vr["v_b"]], [vr["k_se"], vr["c_se"]], [vr["a1"]]
        s.setReal(params, [k_se, c_se])
        s.setupExperiment(startTime=0.0, stopTime=SEAT_STOP)
        s.setReal(inputs, [self.x[0], self.v[0]])
        s.enterInitializationMode()
        s.exitInitializationMode()
        n = len(self.x) - 1
        a1 = np.empty(n + 1)
        a1[0] = s.getReal(out)[0]
        for k in range(1, n + 1):
            s.setRealInputDerivatives(inputs, [1, 1], [self.dx[k - 1], self.dv[k - 1]])
            s.doStep((k - 1) * H, H)
            s.setReal(inputs, [self.x[k], self.v[k]])
            a1[k] = s.getReal(out)[0]
        s.terminate()
        return a1


# ---- libcosim ----

def libcosim_run(ssp):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    n = 10000

    def run():
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(H * 1e9)))
        index = {i.name.decode(): i.index for i in ex.slave_infos()}
        refs = {v.name.decode(): v.reference for v in ex.slave_variables(index["seat"])}
        obs = CosimObserver.create_time_series(buffer_size=n + 10)
        ex.add_observer(obs)
        obs.start_time_series(index["seat"], refs["a1"], CosimVariableType.REAL)
        assert ex.simulate_until(int(round(10.0 * 1e9)))
        _, _, a1 = obs.time_series_real_samples(index["seat"], refs["a1"], 1, n + 10)
        return rms_wk(np.array(a1))
    return run


# ---- NSGA-II ----

def pymoo_study(fmu, pop, gens):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import ElementwiseProblem
    from pymoo.optimize import minimize

    slave = SeatSlave(fmu)
    ssws_vr = slave.vr["ssws"]

    class Seat(ElementwiseProblem):
        def __init__(self):
            super().__init__(n_var=2, n_obj=2, xl=np.array([b[0] for b in BOUNDS]),
                             xu=np.array([b[1] for b in BOUNDS]))
            self.evaluations = 0

        def _evaluate(self, x, out, *a, **kw):
            self.evaluations += 1
            # a1 and ssws in one pass: read both at every step.
            s, vr = slave.slave, slave.vr
            if not slave.fresh:
                s.reset()
            slave.fresh = False
            inputs = [vr["x_b"], vr["v_b"]]
            s.setReal([vr["k_se"], vr["c_se"]], list(x))
            s.setupExperiment(startTime=0.0, stopTime=SEAT_STOP)
            s.setReal(inputs, [slave.x[0], slave.v[0]])
            s.enterInitializationMode()
            s.exitInitializationMode()
            n = len(slave.x) - 1
            y = np.empty((n + 1, 2))
            y[0] = s.getReal([vr["a1"], ssws_vr])
            for k in range(1, n + 1):
                s.setRealInputDerivatives(inputs, [1, 1], [slave.dx[k - 1], slave.dv[k - 1]])
                s.doStep((k - 1) * H, H)
                s.setReal(inputs, [slave.x[k], slave.v[k]])
                y[k] = s.getReal([vr["a1"], ssws_vr])
            s.terminate()
            out["F"] = [rms_wk(y[:, 0]), np.max(np.abs(y[:, 1]))]

    problem = Seat()
    t0 = time.perf_counter()
    minimize(problem, NSGA2(pop_size=pop), ("n_gen", gens), seed=1, verbose=False)
    return time.perf_counter() - t0, problem.evaluations


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--optimiser", type=Path, required=True)
    ap.add_argument("--fmus", type=Path, required=True)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    args = ap.parse_args()
    seat, ssp = args.fmus / "seat.fmu", args.fmus / "vehicle_seat.ssp"
    rep = 1 if args.quick else 3
    rows = []

    def row(what, ours_s, peer, peer_s):
        rows.append((what, ours_s, peer, peer_s))
        print(f"  {what}: ours {ours_s * 1e3:.3f} ms, {peer} {peer_s * 1e3:.1f} ms "
              f"({peer_s / ours_s:.0f}x)", file=sys.stderr, flush=True)

    seat_args = ["--excitation", "sine", "--objective", "rms(wk(a1))"]
    design = f"k_se={DESIGN[0]},c_se={DESIGN[1]}"
    n = 51 if args.quick else 201
    ours_seat = ours_per_evaluation(args, seat, seat_args, design, n, rep)
    row("seat evaluation (5 s at 1 ms, sine, FOH, rms(wk(a1)))", ours_seat,
        "FMPy simulate_fmu", best(fmpy_simulate(seat), rep))
    slave = SeatSlave(seat)
    row("seat evaluation (5 s at 1 ms, sine, FOH, rms(wk(a1)))", ours_seat,
        "FMPy FMU2Slave loop", best(lambda: rms_wk(slave.evaluate(*DESIGN)), rep))

    sys_args = ["--excitation", "none", "--param", "seat.k_se=4000..80000",
                "--param", "seat.c_se=40..3000", "--objective", "rms(wk(seat.a1))"]
    sys_design = f"seat.k_se={DESIGN[0]},seat.c_se={DESIGN[1]}"
    ours_sys = ours_per_evaluation(args, ssp, sys_args, sys_design, 21 if args.quick else 51, rep)
    row("vehicle_seat.ssp evaluation (10 s at 1 ms, rms(wk(seat.a1)))", ours_sys,
        "libcosim", best(libcosim_run(ssp), rep))

    pop, gens = (6, 3) if args.quick else (10, 5)
    nsga_args = ["--excitation", "sine", "--objective", "rms(wk(a1))", "--objective", "peak(ssws)",
                 "--population", str(pop), "--generations", str(gens)]
    ours_small = best(lambda: ours(args, seat, nsga_args, []), rep)
    peer_small, evals = pymoo_study(seat, pop, gens)
    row(f"NSGA-II of the seat, {pop} x {gens} ({evals} evaluations)", ours_small,
        "pymoo + FMPy", peer_small)
    full = ["--excitation", "sine", "--objective", "rms(wk(a1))", "--objective", "peak(ssws)",
            "--population", "100", "--generations", "100"]
    ours_full = best(lambda: ours(args, seat, full, []), 1)
    row("NSGA-II of the seat, 100 x 100 (pymoo projected from its time per evaluation)",
        ours_full, "pymoo + FMPy", peer_small / evals * 100 * 100)

    print(f"| what | ours | peer | peer's time | ratio |")
    print(f"|---|---|---|---|---|")
    for what, o, peer, p in rows:
        print(f"| {what} | {o * 1e3:.3f} ms | {peer} | {p * 1e3:.1f} ms | {p / o:.0f}x |")
    print(f"\n(load average {os.getloadavg()[0]:.1f} at the end; ours: one thread, in process)")


if __name__ == "__main__":
    main()
