"""seat.fmu checked by FMPy, an independent FMI master, against an independent
implementation of the paper's equations (numpy/scipy, written from the paper, not from the
Rust code)."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.linalg import expm

ROOT = Path(__file__).resolve().parent.parent
FMU = Path(os.environ.get("SEAT_FMU", ROOT / "target" / "fmu" / "seat.fmu"))

# The paper's Table 1.
P = dict(m_se=15.0, m1=5.55, m2=6.94, m3=33.33, m4=1.389, m5=0.4629, m6=6.02, m7=27.7,
         k_se=19600.0, k1=53640.0, k2=53640.0, k3=8941.0, k4=8941.0, k5=8941.0, k6=8941.0,
         k7=53640.0, k8=25500.0, c_se=2156.0, c1=3651.0, c2=3651.0, c3=298.0, c4=298.0,
         c5=298.0, c6=298.0, c7=3651.0, c8=378.0)

DOFS = ["se", "1", "2", "3", "4", "5", "6", "7"]
MASSES = ["m_se", "m1", "m2", "m3", "m4", "m5", "m6", "m7"]
G = 9.80665  # standard gravity, m/s2


def accelerations(p, x, v, xb, vb):
    """Eqs. (1)-(8) of the paper, as printed (with c(x - x) read as c(v - v))."""
    xse, x1, x2, x3, x4, x5, x6, x7 = x
    vse, v1, v2, v3, v4, v5, v6, v7 = v
    a = np.empty(8)
    a[0] = (-p["k_se"] * (xse - xb) - p["c_se"] * (vse - vb) + p["k8"] * (x7 - xse) + p["c8"] * (v7 - vse)) / p["m_se"]
    a[7] = (p["k6"] * (x6 - x7) + p["c6"] * (v6 - v7) + p["k7"] * (x2 - x7) + p["c7"] * (v2 - v7)
            - p["k8"] * (x7 - xse) - p["c8"] * (v7 - vse)) / p["m7"]
    a[6] = (p["k5"] * (x5 - x6) + p["c5"] * (v5 - v6) - p["k6"] * (x6 - x7) - p["c6"] * (v6 - v7)) / p["m6"]
    a[5] = (p["k4"] * (x4 - x5) + p["c4"] * (v4 - v5) - p["k5"] * (x5 - x6) - p["c5"] * (v5 - v6)) / p["m5"]
    a[4] = (p["k3"] * (x3 - x4) + p["c3"] * (v3 - v4) - p["k4"] * (x4 - x5) - p["c4"] * (v4 - v5)) / p["m4"]
    a[3] = (-p["k2"] * (x3 - x2) - p["c2"] * (v3 - v2) - p["k3"] * (x3 - x4) - p["c3"] * (v3 - v4)) / p["m3"]
    a[2] = (p["k1"] * (x1 - x2) + p["c1"] * (v1 - v2) + p["k2"] * (x3 - x2) + p["c2"] * (v3 - v2)
            - p["k7"] * (x2 - x7) - p["c7"] * (v2 - v7)) / p["m2"]
    a[1] = (-p["k1"] * (x1 - x2) - p["c1"] * (v1 - v2)) / p["m1"]
    return a


def state_space(p):
    """A, B of z' = A z + B u by evaluating the (linear) equations on unit vectors."""
    def rhs(z, u):
        return np.concatenate([z[8:], accelerations(p, z[:8], z[8:], u[0], u[1])])
    A = np.column_stack([rhs(e, np.zeros(2)) for e in np.eye(16)])
    B = np.column_stack([rhs(np.zeros(16), e) for e in np.eye(2)])
    return A, B, rhs


def outputs(p, z, u, rhs):
    """Every FMU output, by name, from state z and input u."""
    dz = rhs(z, u)
    y = {}
    for i, d in enumerate(DOFS):
        s = "_se" if d == "se" else d
        y["x" + s], y["v" + s], y["a" + s] = z[i], z[8 + i], dz[8 + i]
    y["ssws"] = z[0] - u[0]
    y["F_b"] = p["k_se"] * (z[0] - u[0]) + p["c_se"] * (z[8] - u[1])
    y["F_total"] = y["F_b"] - G * sum(p[m] for m in MASSES)
    return y


def sine_floor(t):
    A, D, V = 0.025, 0.8, 6.38
    w = np.pi * V / D
    return A * np.sin(w * t), A * w * np.cos(w * t)


def reference(p, t, xb, vb, h, hold="zoh"):
    """FMPy's Co-Simulation protocol: at t_k set u_k, step h with u held, record after the
    step (outputs use the still-held u_k). Exact ZOH steps by scipy's expm. With
    hold="foh" the input moves linearly to u_k+1 over the step (input derivatives), exact by
    the augmented exponential exp([[A, B, 0], [0, 0, I], [0, 0, 0]] h)."""
    A, B, rhs = state_space(p)
    n = A.shape[0]
    E = np.zeros((n + 4, n + 4))
    E[:n, :n], E[:n, n:n + 2], E[n:n + 2, n + 2:] = A * h, B * h, np.eye(2) * h
    F = expm(E)
    Phi, Gam0, Gam1 = F[:n, :n], F[:n, n:n + 2], F[:n, n + 2:]
    z = np.zeros(16)
    z[:8] = xb[0]
    rows = [outputs(p, z, np.array([xb[0], vb[0]]), rhs)]
    for k in range(len(t) - 1):
        u = np.array([xb[k], vb[k]])
        w = (np.array([xb[k + 1], vb[k + 1]]) - u) / h if hold == "foh" else np.zeros(2)
        z = Phi @ z + Gam0 @ u + Gam1 @ w
        rows.append(outputs(p, z, u + h * w, rhs))
    return {name: np.array([r[name] for r in rows]) for name in rows[0]}


def random_parameters(seed):
    """Every parameter of the model at its own random value inside its declared range
    (masses 0.5-40 kg, stiffnesses 5e3-9e4 N/m, dampings 50-4000 N.s/m; the seat's k_se, c_se
    in the optimiser's bounds), so that a coefficient used in the place of another shows."""
    rng = np.random.default_rng(seed)
    p = {}
    for name in P:
        if name.startswith("m"):
            p[name] = float(rng.uniform(0.5, 40.0))
        elif name.startswith("k"):
            p[name] = float(rng.uniform(5e3, 9e4))
        else:
            p[name] = float(rng.uniform(50.0, 4000.0))
    p["k_se"] = float(rng.uniform(5000.0, 300000.0))
    p["c_se"] = float(rng.uniform(50.0, 1000.0))
    assert len(set(p.values())) == len(p)
    return p


RANDOM_SEED = 20261215
STATES = [f"{q}{s}" for q in "xv" for s in ["_se"] + [str(i) for i in range(1, 8)]]


@pytest.fixture(scope="module")
def fmu():
    if not FMU.exists():
        pytest.fail(f"{FMU} does not exist: build it with scripts/build-fmu.sh")
    return str(FMU)


def test_validate_fmu_reports_no_problem(fmu):
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu, validate=True)
    cs = md.coSimulation
    assert cs.modelIdentifier == "seat"
    assert cs.canHandleVariableCommunicationStepSize and cs.canInterpolateInputs
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canBeInstantiatedOnlyOncePerProcess and not cs.needsExecutionTool


def simulate_sine(fmu, p=None, stop=5.0, h=1e-3):
    t = np.round(np.arange(0.0, stop + h / 2, h), 12)
    xb, vb = sine_floor(t)
    signal = np.array(list(zip(t, xb, vb)), dtype=[("time", float), ("x_b", float), ("v_b", float)])
    names = [v.name for v in read_model_description(fmu).modelVariables if v.causality == "output"]
    res = simulate_fmu(fmu, stop_time=stop, step_size=h, output_interval=h, input=signal,
                       output=names, start_values=p or {})
    return t, xb, vb, res, names


@pytest.mark.parametrize("seat", ["passive", "paper_sine_optimum", "random"])
def test_every_output_agrees_with_an_independent_implementation(fmu, seat):
    """Every output at every point within 1e-10 of its peak (both sides are exact; they agree
    to about 1e-13). Table 1 has equal values (k1 = k2 = k7, k3 = k6, ...), under which a
    coefficient used in the place of another cannot show: the "random" seat sets every
    parameter to its own value."""
    if seat == "random":
        over = random_parameters(RANDOM_SEED)
        print(f"\nparameters from seed {RANDOM_SEED}: {over}")
    else:
        over = {} if seat == "passive" else {"k_se": 5014.1, "c_se": 55.5}
    p = dict(P, **over)
    t, xb, vb, res, names = simulate_sine(fmu, over)
    assert len(res) == len(t)
    np.testing.assert_allclose(res["time"], t, atol=1e-9)
    ref = reference(p, t, xb, vb, 1e-3)
    assert len(names) == 27
    worst = 0.0
    for name in names:
        peak = np.max(np.abs(ref[name]))
        err = np.max(np.abs(res[name] - ref[name]))
        worst = max(worst, err / peak)
        assert err <= 1e-10 * peak, f"{name}: max error {err:.3e} vs peak {peak:.3e}"
    print(f"\nlargest error over the outputs, relative to each one's peak: {worst:.1e}")


def test_first_order_hold_and_output_derivatives_through_the_c_api(fmu):
    """FMPy's low-level slave, every parameter at its own random value: at each communication
    point the floor's values and their slopes to the next point (fmi2SetRealInputDerivatives,
    order 1), then every output, and its first and second derivatives
    (fmi2GetRealOutputDerivatives), against the reference: the exact first-order-hold step,
    y' = C(Az + Bu) + D u' and y'' = C(A(Az + Bu) + B u') for y = Cz + Du, with u' the slopes
    set. Each within 1e-10 of its peak. FMPy raises on any status worse than a warning."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    p = random_parameters(RANDOM_SEED + 1)
    print(f"\nparameters from seed {RANDOM_SEED + 1}: {p}")
    h, n = 1e-3, 400
    t = np.arange(n + 1) * h
    xb, vb = sine_floor(t)
    xb, vb = xb + 0.004, vb  # away from 0 at the start: the model starts at rest on x_b(0)
    ref = reference(p, t, xb, vb, h, hold="foh")
    A, B, rhs = state_space(p)

    def linear(name):
        """(c, d) with y = c z + d u: the output of unit states and unit inputs."""
        c = np.array([outputs(p, e, np.zeros(2), rhs)[name] for e in np.eye(16)])
        d = np.array([outputs(p, np.zeros(16), e, rhs)[name] for e in np.eye(2)])
        c0 = outputs(p, np.zeros(16), np.zeros(2), rhs)[name]  # F_total's constant weight
        return c - c0, d - c0

    cd = {name: linear(name) for name in names}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="seat",
                      instanceName="foh")
    slave.instantiate()
    got = {name: np.empty((3, n + 1)) for name in names}
    want = {name: np.empty((3, n + 1)) for name in names}
    try:
        slave.setReal([vr[k] for k in P], [p[k] for k in P])
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr["x_b"], vr["v_b"]], [xb[0], vb[0]])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        outs = [vr[name] for name in names]
        z = np.zeros(16)
        z[:8] = xb[0]
        for k in range(n + 1):
            if k > 0:
                slave.setReal([vr["x_b"], vr["v_b"]], [xb[k], vb[k]])
            u = np.array([xb[k], vb[k]])
            w = (np.array([xb[k + 1], vb[k + 1]]) - u) / h if k < n else np.zeros(2)
            if k < n:
                slave.setRealInputDerivatives([vr["x_b"], vr["v_b"]], [1, 1], list(w))
            values = slave.getReal(outs)
            d1 = slave.getRealOutputDerivatives(outs, [1] * len(outs))
            d2 = slave.getRealOutputDerivatives(outs, [2] * len(outs))
            # The derivatives from the FMU's own state (x and v are outputs, checked against
            # the reference as order 0), so that they test the formula, not the trajectory
            # twice: A and A² would magnify the trajectories' last-digit differences.
            z = np.array([values[names.index(s)] for s in STATES])
            dz = A @ z + B @ u
            ddz = A @ dz + B @ w
            for i, name in enumerate(names):
                c, d = cd[name]
                got[name][:, k] = values[i], d1[i], d2[i]
                want[name][:, k] = ref[name][k], c @ dz + d @ w, c @ ddz
            if k < n:
                slave.doStep(t[k], h)
        slave.terminate()
    finally:
        slave.freeInstance()
    worst = 0.0
    for name in names:
        for order in range(3):
            peak = np.max(np.abs(want[name][order]))
            err = np.max(np.abs(got[name][order] - want[name][order]))
            worst = max(worst, err / peak)
            assert err <= 1e-10 * peak, f"{name}, order {order}: max error {err:.3e} vs peak {peak:.3e}"
    print(f"largest error over outputs and orders 0-2, relative to the peak: {worst:.1e}")


def test_passive_peak_head_acceleration_is_the_papers(fmu):
    _, _, _, res, _ = simulate_sine(fmu)
    peak = np.max(np.abs(res["a1"]))
    paper = 8.7921
    print(f"\npassive seat, sine floor, 0-5 s: peak |a1| = {peak:.4f} m/s2, paper (Table 6) {paper} m/s2, "
          f"difference {100 * (peak - paper) / paper:+.2f} %")
    assert abs(peak - paper) / paper < 0.02


def test_docs_fmpy_snippet_runs(fmu, capsys):
    page = (ROOT / "docs" / "fmu.md").read_text()
    section = page.split("## Using seat.fmu from FMPy", 1)[1]
    code = section.split("```python", 1)[1].split("```", 1)[0]
    exec(compile(code, "docs/fmu.md", "exec"), {"FMU": fmu})
    out = capsys.readouterr().out
    # FMPy may warn first about the input this mode does not read (a_b).
    line = next(l for l in out.splitlines() if l.startswith("peak head acceleration"))
    peak = float(line.split()[3])
    assert abs(peak - 8.7921) / 8.7921 < 0.02, out


def test_static_load_against_hand_computation(fmu):
    """m_susp, sag and F_total through FMPy's low-level slave, for distinct random parameter
    values inside their declared ranges, against m_susp = sum of the masses,
    sag = m_susp g / k_se, F_total = F_b - m_susp g (at rest: -m_susp g)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    rng = np.random.default_rng(20261215)
    p = dict(P)
    for m in MASSES:
        p[m] = float(rng.uniform(0.5, 40.0))
    p["k_se"] = float(rng.uniform(5000.0, 300000.0))
    p["c_se"] = float(rng.uniform(50.0, 3000.0))
    assert len(set(p[m] for m in MASSES)) == len(MASSES)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="seat",
                      instanceName="static")
    slave.instantiate()
    try:
        names = MASSES + ["k_se", "c_se"]
        slave.setReal([vr[n] for n in names], [p[n] for n in names])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        m_susp, sag, f_total, f_b = slave.getReal([vr["m_susp"], vr["sag"], vr["F_total"], vr["F_b"]])
        want_m = sum(p[m] for m in MASSES)
        assert abs(m_susp - want_m) <= 1e-12 * want_m
        assert abs(sag - want_m * G / p["k_se"]) <= 1e-12 * sag
        assert f_b == 0.0 and abs(f_total + want_m * G) <= 1e-12 * want_m * G
        slave.exitInitializationMode()
        # Moving: F_total follows F_b, offset by the weight, at every step.
        A, D, V = 0.025, 0.8, 6.38
        for k in range(200):
            t = k * 1e-3
            xb, vb = sine_floor(t)
            slave.setReal([vr["x_b"], vr["v_b"]], [xb, vb])
            slave.doStep(t, 1e-3)
            f_total, f_b = slave.getReal([vr["F_total"], vr["F_b"]])
            assert abs(f_total - (f_b - want_m * G)) <= 1e-12 * (abs(f_b) + want_m * G)
        # sag follows the tunable k_se.
        slave.setReal([vr["k_se"]], [12345.0])
        (sag,) = slave.getReal([vr["sag"]])
        assert abs(sag - want_m * G / 12345.0) <= 1e-12 * sag
        slave.terminate()
    finally:
        slave.freeInstance()


class Logged:
    """An fmi2CallbackFunctions whose logger records (status, category, message)."""

    def __init__(self):
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        from fmpy import calloc, free
        self.records = []

        def logger(env, name, status, category, message):
            self.records.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def categories(self):
        cats = {c for _, c, _ in self.records}
        self.records.clear()
        return cats


def slave_of(fmu, name, callbacks=None, p=None):
    """An instantiated FMPy slave with parameters p set, and the value references."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="seat",
                      instanceName=name)
    slave.instantiate(callbacks=callbacks)
    if p:
        slave.setReal([vr[k] for k in P], [p[k] for k in P])
    return slave, vr, md


def test_directional_derivatives_before_and_after_initialisation(fmu):
    """dy/du through fmi2GetDirectionalDerivative, every parameter at its own random value,
    against the reference's y = C z + D u: until initialisation is finished the masses sit at
    rest on x_b (z = [x_b ... x_b, 0 ... 0]), so dy/dx_b is C [1 ... 1, 0 ... 0] + D e_1;
    after it, only the direct feedthrough D (docs/fmu.md)."""
    p = random_parameters(RANDOM_SEED + 2)
    A, B, rhs = state_space(p)
    slave, vr, md = slave_of(fmu, "dd", p=p)
    names = [v.name for v in md.modelVariables if v.causality == "output"]
    base = outputs(p, np.zeros(16), np.zeros(2), rhs)
    rest = np.concatenate([np.ones(8), np.zeros(8)])
    want = {"before": [], "after": []}
    # Each output's scale: the sum of its coefficients' magnitudes (k/m for an acceleration),
    # against which a sum that cancels to 0 is rounded.
    scale = {n: 1.0 + sum(abs(outputs(p, e, np.zeros(2), rhs)[n] - base[n]) for e in np.eye(16))
             + sum(abs(outputs(p, np.zeros(16), e, rhs)[n] - base[n]) for e in np.eye(2))
             for n in names}
    for j, e in enumerate(np.eye(2)):
        d = outputs(p, np.zeros(16), e, rhs)
        moved = outputs(p, rest * e[0], e, rhs)
        want["after"].append([d[n] - base[n] for n in names])
        want["before"].append([moved[n] - base[n] for n in names])
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        for phase in ["before", "after"]:
            if phase == "after":
                slave.exitInitializationMode()
            for j, u in enumerate(["x_b", "v_b"]):
                got = slave.getDirectionalDerivative([vr[n] for n in names], [vr[u]], [1.0])
                for n, g, w in zip(names, got, want[phase][j]):
                    assert abs(g - w) <= 1e-13 * scale[n], (phase, u, n, g, w)
        # Something moves: the test cannot pass on zeros.
        assert want["before"][0][names.index("x1")] == 1.0 and want["after"][0][names.index("x1")] == 0.0
        slave.terminate()
    finally:
        slave.freeInstance()


def test_logging_follows_the_categories_named(fmu):
    """fmi2SetDebugLogging with one category logs that category only; with logging off
    nothing is logged but errors, which always are."""
    from fmpy.fmi1 import FMICallException
    log = Logged()
    slave, vr, _ = slave_of(fmu, "log", callbacks=log.callbacks)
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        log.records.clear()
        slave.setDebugLogging(True, ["logStatusWarning"])
        slave.setReal([vr["k_se"]], [20000.0])
        slave.getReal([vr["k_se"]])
        assert "logCalls" not in log.categories()
        slave.setDebugLogging(True, ["logCalls"])
        slave.setReal([vr["k_se"]], [21000.0])
        slave.getReal([vr["k_se"]])
        assert log.categories() == {"logCalls"}
        slave.setDebugLogging(False, [])
        log.records.clear()  # the switch itself may be logged as a call
        slave.setReal([vr["k_se"]], [22000.0])
        assert log.categories() == set()
        with pytest.raises(FMICallException):
            slave.setReal([vr["k_se"]], [-1.0])  # below its minimum
        records = list(log.records)
        # (The text comes as a "%s" argument, which a ctypes callback cannot read; the FMI
        # layer's own tests check it.)
        assert [(st, c) for st, c, _ in records] == [(3, "logStatusError")], records
    finally:
        slave.freeInstance()


def test_a_serialized_state_carries_the_stop_time(fmu):
    """A state serialized in an instance whose experiment stops at 10 ms, restored in one
    set up to stop at 1 s: the restored instance continues exactly as the first (every output
    bit for bit) and refuses a step past 10 ms, as the first does."""
    from fmpy.fmi1 import FMICallException
    p = random_parameters(RANDOM_SEED + 3)
    h = 1e-3
    first, vr, md = slave_of(fmu, "first", p=p)
    second, _, _ = slave_of(fmu, "second", p=p)
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    try:
        for s, stop in ((first, 0.01), (second, 1.0)):
            s.setupExperiment(startTime=0.0, stopTime=stop)
            s.enterInitializationMode()
            s.exitInitializationMode()
        t = 0.0
        for k in range(5):
            xb, vb = sine_floor(t)
            first.setReal([vr["x_b"], vr["v_b"]], [xb, vb])
            first.doStep(t, h)
            t = (k + 1) * h
        state = first.getFMUstate()
        blob = first.serializeFMUstate(state)
        first.freeFMUstate(state)
        restored = second.deSerializeFMUstate(blob)
        second.setFMUstate(restored)
        second.freeFMUstate(restored)
        for k in range(5, 10):
            t = k * h
            xb, vb = sine_floor(t)
            for s in (first, second):
                s.setReal([vr["x_b"], vr["v_b"]], [xb, vb])
                s.doStep(t, h)
            a, b = first.getReal(outs), second.getReal(outs)
            assert a == b and any(v != 0.0 for v in a)
        for s in (first, second):
            with pytest.raises(FMICallException):
                s.doStep(10 * h, h)
    finally:
        first.freeInstance()
        second.freeInstance()
