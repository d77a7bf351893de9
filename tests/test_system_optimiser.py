"""The optimiser's own master on vehicle_seat.ssp against libcosim's fixed-step master on the same
file and step: the optimiser writes the time histories of the passive design and the optimum
(--save-histories), libcosim runs both designs (their parameter values as initial values),
and every output of both components must agree to 1e-9 of its peak at every communication
point (libcosim samples after each step, the optimiser also at t = 0, which is dropped)."""
import csv
import json
import os
import random
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FMUS = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SSP = FMUS / "vehicle_seat.ssp"


def optimiser():
    for p in (os.environ.get("OPTIMISER"), ROOT / "target" / "debug" / "optimiser",
              ROOT / "target" / "release" / "optimiser"):
        if p and Path(p).exists():
            return str(p)
    pytest.fail("no optimiser binary: build it with cargo build -p optimiser (or set OPTIMISER)")


@pytest.fixture(scope="module")
def built():
    if not SSP.exists():
        pytest.fail(f"{SSP} does not exist: build it with scripts/build-fmu.sh")


def histories(path):
    """{(component, variable): (passive, optimum)} from the optimiser's histories CSV."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array(rows[1:], dtype=float)
    out = {}
    for j, h in enumerate(head[1:], start=1):
        m = re.fullmatch(r"(\w+)\.(\w+) (passive|optimum) \[.*\]", h)
        assert m, h
        out.setdefault((m[1], m[2]), {})[m[3]] = data[:, j]
    return data[:, 0], out


def libcosim(h, stop, initial, names):
    """The SSP in libcosim at step h with `initial` values; every name sampled at t_k, k = 1..N."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(SSP), step_size=int(round(h * 1e9)))
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs = {c: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for c, i in index.items()}
    for (c, name), value in initial.items():
        ex.real_initial_value(index[c], refs[c][name], value)
    n = int(round(stop / h))
    obs = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(obs)
    for c, name in names:
        obs.start_time_series(index[c], refs[c][name], CosimVariableType.REAL)
    assert ex.simulate_until(int(round(stop * 1e9)))
    out = {}
    for c, name in names:
        t, steps, x = obs.time_series_real_samples(index[c], refs[c][name], 1, n + 10)
        assert list(steps) == list(range(1, n + 1)), (c, name, steps[:3], steps[-3:])
        out[(c, name)] = np.array(x)
    return np.array(t) * 1e-9, out


def run_optimiser(tmp, h, stop, sets):
    args = [optimiser(), "--fmu", str(SSP), "--excitation", "none", "--step", str(h),
            "--param", "seat.k_se=4000..60000", "--param", "seat.c_se=40..3000",
            "--objective", "rms(wk(seat.a1))", "--constraint", "peak(seat.ssws) <= 0.03",
            "--population", "6", "--generations", "2", "--threads", "2",
            "--save-histories", "--no-report", "--no-progress", "--out", str(tmp)]
    if stop is not None:
        args += ["--stop-time", str(stop)]
    for k, v in sets.items():
        args += ["--set", f"{k}={v!r}"]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    result = json.loads((tmp / "none.json").read_text())
    t, hist = histories(tmp / "none-histories.csv")
    return result, t, hist


def compare(tmp, h, stop, sets):
    result, t, hist = run_optimiser(tmp, h, stop, sets)
    stop = result["study"]["stop_time"]
    n = int(round(stop / h))
    assert len(t) == n + 1 and t[0] == 0.0
    initial = {tuple(k.split(".")): v for k, v in sets.items()}
    names = sorted(hist)
    assert {c for c, _ in names} == {"seat", "vehicle"} and len(names) >= 30, names
    worst = 0.0
    for design in ("passive", "optimum"):
        params = {tuple(p["name"].split(".")): p["value"] for p in result[design]["params"]}
        tl, lc = libcosim(h, stop, {**initial, **params}, names)
        assert np.allclose(tl, t[1:], rtol=0, atol=1e-12)
        for key in names:
            ours, theirs = hist[key][design][1:], lc[key]
            peak = np.abs(theirs).max()
            if peak == 0.0:
                assert np.abs(ours).max() == 0.0, key
                continue
            err = np.abs(ours - theirs).max() / peak
            worst = max(worst, err)
            assert err <= 1e-9, f"{design} {key}: {err:.3e} of the peak {peak:.3e}"
    print(f"h = {h * 1e3:g} ms, {stop:g} s, {len(names)} outputs, 2 designs: largest difference "
          f"from libcosim {worst:.3e} of the peak")
    return worst


def test_the_optimisers_master_equals_libcosim_on_the_default_system(built, tmp_path):
    """Defaults: 1 ms, the SSD's 10 s, class C at 20 m/s, everything starting at rest."""
    compare(tmp_path, 1e-3, None, {})


def test_the_optimisers_master_equals_libcosim_off_rest_and_at_another_step(built, tmp_path):
    """Random vehicle and seat parameters, a road of another class, speed and seed, and a
    static load the vehicle is not told about, so the system starts off its rest point and the
    initial exchange of values is part of what is compared."""
    rng = random.Random(11)
    sets = {"vehicle.m_s": rng.uniform(180, 400), "vehicle.k_s": rng.uniform(1.2e4, 3e4),
            "vehicle.c_s": rng.uniform(800, 2500), "vehicle.k_t": rng.uniform(1.4e5, 2.6e5),
            "vehicle.c_t": rng.uniform(50, 300), "vehicle.F_static": -rng.uniform(600, 1200),
            "vehicle.road_class": 4.0, "vehicle.road_speed": rng.uniform(12, 28),
            "vehicle.road_seed": 7.0, "seat.m1": rng.uniform(3, 7), "seat.m_se": rng.uniform(10, 25)}
    compare(tmp_path, 5e-4, 4.0, sets)
