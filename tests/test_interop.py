"""The new interfaces in FMPy, an independent master: FMI 2.0 Model Exchange (the same
seat.fmu and vehicle.fmu as Co-Simulation) with CVODE at rtol 1e-10, and the FMI 3.0 archives
(target/fmu/fmi3/) in Co-Simulation and Model Exchange, each against the independent exact
solution of tests/test_fmpy.py (numpy/scipy, written from the paper):

- fmpy validate reports nothing for any archive;
- Co-Simulation to 1e-10 of each output's peak, as for FMI 2.0;
- Model Exchange within what CVODE's tolerance gives: at rtol 1e-10 (absolute tolerance rtol
  times each state's nominal) the global error stays below ME_TOL = 1e-7 of each output's
  peak (measured: 5e-8, the same for FMI 2.0 and 3.0);
- the directional derivatives through the Model Exchange interface (FMI 2.0 and 3.0) equal
  the paper's A, B, C, D.

FMPy 0.3's Model Exchange loop sets inputs only at communication points, so CVODE would see
them jump there; a master that integrates the vehicle and the seat together gives the solver
inputs that move with time. `continuous_inputs` makes FMPy's CVODE right-hand side apply the
input at the solver's time too (FMPy's own interpolation of the input table).
"""
import os
from pathlib import Path

import numpy as np
import pytest
import fmpy.sundials
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.validation import validate_fmu

from test_fmpy import P, DOFS, accelerations, state_space, outputs, sine_floor, reference, random_parameters

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SEAT2, VEHICLE2 = FMU_DIR / "seat.fmu", FMU_DIR / "vehicle.fmu"
SEAT3, VEHICLE3 = FMU_DIR / "fmi3" / "seat.fmu", FMU_DIR / "fmi3" / "vehicle.fmu"
RTOL = 1e-10
ME_TOL = 1e-7
ME_ACC_TOL = 5e-7
CS_TOL = 1e-10
NAMES = [f"{q}{'_se' if d == 'se' else d}" for q in "xva" for d in DOFS] + ["ssws", "F_b", "F_total"]


@pytest.fixture
def continuous_inputs(monkeypatch):
    rhs = fmpy.sundials.CVodeSolver.f

    def f(self, t, y, ydot, user_data):
        self.input.apply(t)
        return rhs(self, t, y, ydot, user_data)

    monkeypatch.setattr(fmpy.sundials.CVodeSolver, "f", f)


@pytest.mark.parametrize("fmu", [SEAT2, VEHICLE2, SEAT3, VEHICLE3], ids=lambda p: f"{p.parent.name}/{p.name}")
def test_fmpy_validate_reports_nothing(fmu):
    assert fmu.is_file(), f"{fmu} is missing: scripts/build-fmu.sh builds it"
    assert validate_fmu(str(fmu)) == []


def test_every_archive_offers_both_interfaces():
    for fmu, version in [(SEAT2, "2.0"), (VEHICLE2, "2.0"), (SEAT3, "3.0"), (VEHICLE3, "3.0")]:
        md = read_model_description(str(fmu))
        assert md.fmiVersion == version
        assert md.modelExchange is not None and md.coSimulation is not None, fmu
        assert md.numberOfEventIndicators == 0
        # The seat's 16 body states and the floor's x_floor, v_floor (read in acceleration mode).
        assert md.numberOfContinuousStates == (18 if "seat" in fmu.name else 4)
        if version == "3.0":
            cs = md.coSimulation
            assert not cs.providesIntermediateUpdate and not cs.mightReturnEarlyFromDoStep
            assert not cs.hasEventMode
            assert not md.modelExchange.needsCompletedIntegratorStep


def floor_table(stop, h=1e-3):
    t = np.arange(0.0, stop + h / 2, h)
    xb, vb = sine_floor(t)
    signals = np.array(list(zip(t, xb, vb)), dtype=[("time", float), ("x_b", float), ("v_b", float)])
    return t, xb, vb, signals


def check(result, ref, tol, label):
    for name in NAMES:
        peak = np.max(np.abs(ref[name]))
        err = np.max(np.abs(result[name] - ref[name])) / peak
        assert err <= tol, f"{label}: {name} off by {err:.2e} of its peak {peak:.4g} (allowed {tol:.0e})"


@pytest.mark.parametrize("seed", [None, 31])
def test_fmi3_co_simulation_is_exact(seed):
    """FMI 3.0 Co-Simulation in FMPy (inputs held over each step) against the exact ZOH solution."""
    p = P if seed is None else random_parameters(seed)
    t, xb, vb, signals = floor_table(2.0)
    r = simulate_fmu(str(SEAT3), fmi_type="CoSimulation", stop_time=2.0, output_interval=1e-3,
                     start_values=p, input=signals, output=NAMES)
    check(r, reference(p, t, xb, vb, 1e-3, hold="zoh"), CS_TOL, f"FMI 3.0 CS, seed {seed}")


@pytest.mark.parametrize("fmu", [SEAT2, SEAT3], ids=["fmi2", "fmi3"])
def test_model_exchange_with_cvode_is_within_its_tolerance(fmu, continuous_inputs):
    """ME with CVODE at rtol 1e-10 over 0.5 s of the sine floor (interpolated linearly between
    1 ms points) against the exact solution for that piecewise-linear floor."""
    p = random_parameters(7)
    t, xb, vb, signals = floor_table(0.5)
    r = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL,
                     stop_time=0.5, output_interval=1e-3, start_values=p, input=signals, output=NAMES)
    check(r, reference(p, t, xb, vb, 1e-3, hold="foh"), ME_TOL, f"{fmu}: ME")


def quarter_car_reference(p, t, zr, h):
    """The quarter car written from its equations (sprung mass m_s on k_s, c_s over the unsprung
    m_u on the tyre k_t; c_t = 0), seat force at its static value, the road linear between the
    points of t: exact by the augmented exponential. States [x_s, x_u, v_s, v_u]."""
    from scipy.linalg import expm
    ms, mu, ks, cs, kt = p["m_s"], p["m_u"], p["k_s"], p["c_s"], p["k_t"]
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-ks / ms, ks / ms, -cs / ms, cs / ms],
                  [ks / mu, -(ks + kt) / mu, cs / mu, -cs / mu]])
    B = np.array([0, 0, 0, kt / mu])
    E = np.zeros((6, 6))
    E[:4, :4], E[:4, 4], E[4, 5] = A * h, B * h, h
    F = expm(E)
    Phi, G0, G1 = F[:4, :4], F[:4, 4], F[:4, 5]
    z = np.array([zr[0], zr[0], 0.0, 0.0])
    rows = [z]
    for k in range(len(t) - 1):
        z = Phi @ z + G0 * zr[k] + G1 * (zr[k + 1] - zr[k]) / h
        rows.append(z)
    z = np.array(rows)
    a_s = (-ks * (z[:, 0] - z[:, 1]) - cs * (z[:, 2] - z[:, 3])) / ms
    return {"x_floor": z[:, 0], "x_u": z[:, 1], "v_floor": z[:, 2], "v_u": z[:, 3], "a_floor": a_s,
            "d_tyre": z[:, 1] - zr}


def test_vehicle_model_exchange_is_within_its_tolerance(continuous_inputs):
    """vehicle.fmu (FMI 2.0 and 3.0) in Model Exchange on an external road (two sines, linear
    between 1 ms points), the seat force at its static value, against the exact solution."""
    t = np.arange(0.0, 0.5 + 5e-4, 1e-3)
    z = 0.01 * np.sin(2 * np.pi * 3.1 * t) + 0.004 * np.sin(2 * np.pi * 11.3 * t)
    md = read_model_description(str(VEHICLE2))
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert p["c_t"] == 0.0
    f_seat = np.full_like(t, p["F_static"])
    signals = np.array(list(zip(t, f_seat, z)), dtype=[("time", float), ("F_seat", float), ("z_r_in", float)])
    ref = quarter_car_reference(p, t, z, 1e-3)
    for fmu in [VEHICLE2, VEHICLE3]:
        me = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL,
                          stop_time=0.5, output_interval=1e-3, start_values={"road_external": 1.0},
                          input=signals, output=list(ref))
        for name in ref:
            peak = np.max(np.abs(ref[name]))
            err = np.max(np.abs(me[name] - ref[name])) / peak
            assert err <= ME_TOL, f"{fmu}: {name} off by {err:.2e} of its peak"


def jacobians(fmu_path, version, p, states=None, inputs=("x_b", "v_b"), derivatives=None):
    """∂(derivatives, outputs)/∂(states, inputs) through FMPy's ME interface, column by column."""
    md = read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    states = states or [f"{q}{'_se' if d == 'se' else d}" for q in "xv" for d in DOFS]
    ders = derivatives or [f"{q}{'_se' if d == 'se' else d}" for q in "va" for d in DOFS]
    unzipped = extract(str(fmu_path))
    if version == 2:
        from fmpy.fmi2 import FMU2Model as Model
        fmu = Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="seat", instanceName="jac")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        from fmpy.fmi3 import FMU3Model as Model
        fmu = Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="seat", instanceName="jac")
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
    fmu.setReal([vr[n] for n in p], list(p.values())) if version == 2 else \
        fmu.setFloat64([vr[n] for n in p], list(p.values()))
    fmu.exitInitializationMode()
    if version == 2:
        fmu.newDiscreteStates()
    else:
        fmu.updateDiscreteStates()
    fmu.enterContinuousTimeMode()
    knowns = [vr[n] for n in states] + [vr[n] for n in inputs]
    unknowns = [vr[n] for n in ders + NAMES]
    cols = []
    for k in knowns:
        if version == 2:
            cols.append(fmu.getDirectionalDerivative(unknowns, [k], [1.0]))
        else:
            cols.append(fmu.getDirectionalDerivative(unknowns, [k], [1.0]))
    fmu.terminate()
    fmu.freeInstance()
    return np.column_stack(cols)


@pytest.mark.parametrize("version,fmu", [(2, SEAT2), (3, SEAT3)], ids=["fmi2", "fmi3"])
def test_directional_derivatives_are_the_papers_a_b_c_d(version, fmu):
    p = random_parameters(11)
    A, B, rhs = state_space(p)
    J = jacobians(fmu, version, p)
    AB = np.hstack([A, B])
    assert np.allclose(J[:16], AB, rtol=1e-13, atol=1e-13 * np.abs(AB).max()), "A, B"
    # C, D of every output: its value at each unit known, less the constant (F_total's weight).
    zero = outputs(p, np.zeros(16), np.zeros(2), rhs)
    CD = np.column_stack([
        [outputs(p, e[:16], e[16:], rhs)[n] - zero[n] for n in NAMES] for e in np.eye(18)])
    assert np.allclose(J[16:], CD, rtol=1e-13, atol=1e-13 * np.abs(CD).max()), "C, D"


# ---- The floor-acceleration input (input_mode = 2) -------------------------------------------

FLOOR_STATES = [f"{q}{'_se' if d == 'se' else d}" for q in "xv" for d in DOFS] + ["x_floor", "v_floor"]


def relative_rhs(p):
    """The model relative to the floor, z = x - 1 x_b, driven by a_b alone:
    M z'' + C z' + K z = -M 1 a_b. The paper's equations with the floor at rest give
    -M^-1 (K z + C z'), so z'' = that - a_b and the absolute accelerations are that. As a
    function of the absolute states w = [x; v; x_b; v_b] and the input a_b, w' = rhs(w, a_b)."""
    def rhs(w, a_b):
        x, v, xb, vb = w[:8], w[8:16], w[16], w[17]
        a = accelerations(p, x - xb, v - vb, 0.0, 0.0)
        return np.concatenate([v, a, [vb, a_b]])
    return rhs


def acceleration_reference(p, t, a_b, h, x_b0, v_b0, hold):
    """Every output, for a floor driven by a_b from x_b0, v_b0 (masses at rest at x_b0),
    a_b held (FMPy's Co-Simulation) or linear between the points of t (exact by the augmented
    exponential of the relative model above)."""
    from scipy.linalg import expm
    rhs = relative_rhs(p)
    A = np.column_stack([rhs(e, 0.0) for e in np.eye(18)])
    B = rhs(np.zeros(18), 1.0)
    E = np.zeros((20, 20))
    E[:18, :18], E[:18, 18], E[18, 19] = A * h, B * h, h
    F = expm(E)
    Phi, G0, G1 = F[:18, :18], F[:18, 18], F[:18, 19]
    w = np.zeros(18)
    w[:8], w[16], w[17] = x_b0, x_b0, v_b0
    ws = [w]
    for k in range(len(t) - 1):
        rate = (a_b[k + 1] - a_b[k]) / h if hold == "foh" else 0.0
        w = Phi @ w + G0 * a_b[k] + G1 * rate
        ws.append(w)
    ws = np.array(ws)
    y = {}
    acc = np.array([rhs(w, 0.0)[8:16] for w in ws])
    for i, d in enumerate(DOFS):
        s = "_se" if d == "se" else d
        y["x" + s], y["v" + s], y["a" + s] = ws[:, i], ws[:, 8 + i], acc[:, i]
    y["ssws"] = ws[:, 0] - ws[:, 16]
    y["F_b"] = p["k_se"] * y["ssws"] + p["c_se"] * (ws[:, 8] - ws[:, 17])
    y["F_total"] = y["F_b"] - 9.80665 * sum(p[m] for m in ["m_se"] + [f"m{i}" for i in range(1, 8)])
    y["x_floor"], y["v_floor"] = ws[:, 16], ws[:, 17]
    return y


def sine_acceleration(t):
    A, D, V = 0.025, 0.8, 6.38
    w = np.pi * V / D
    return -A * w * w * np.sin(w * t), A * w


@pytest.mark.parametrize("fmu", [SEAT2, SEAT3], ids=["fmi2", "fmi3"])
def test_acceleration_mode_in_co_simulation_is_exact(fmu):
    """FMPy feeds a_b = -A w^2 sin(wt) (held over each step) to input_mode = 2; every output,
    and the floor the FMU integrates, equal the relative model's exact solution to 1e-10 of
    the peak."""
    p = random_parameters(23)
    t = np.arange(0.0, 1.0 + 5e-4, 1e-3)
    a_b, v_b0 = sine_acceleration(t)
    signals = np.array(list(zip(t, a_b)), dtype=[("time", float), ("a_b", float)])
    ref = acceleration_reference(p, t, a_b, 1e-3, 0.0, v_b0, "zoh")
    r = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1.0, output_interval=1e-3,
                     start_values={**p, "input_mode": 2.0, "v_b": v_b0}, input=signals,
                     output=NAMES + ["x_floor", "v_floor"])
    for name in NAMES + ["x_floor", "v_floor"]:
        peak = np.max(np.abs(ref[name]))
        err = np.max(np.abs(r[name] - ref[name])) / peak
        assert err <= CS_TOL, f"{fmu}: {name} off by {err:.2e} of its peak {peak:.4g}"


@pytest.mark.parametrize("fmu", [SEAT2, SEAT3], ids=["fmi2", "fmi3"])
def test_acceleration_mode_in_model_exchange_is_within_its_tolerance(fmu, continuous_inputs):
    """input_mode = 2 in Model Exchange (18 states, the floor's two among them) with CVODE at
    rtol 1e-10, a_b linear between 1 ms points, against the exact solution for that a_b:
    within ME_ACC_TOL of each peak (measured: 2.8e-7 for the displacements, which carry the
    floor's x_b that CVODE integrates twice from a_b; 1e-7 and below for the rest)."""
    p = random_parameters(37)
    t = np.arange(0.0, 0.5 + 5e-4, 1e-3)
    a_b, v_b0 = sine_acceleration(t)
    signals = np.array(list(zip(t, a_b)), dtype=[("time", float), ("a_b", float)])
    ref = acceleration_reference(p, t, a_b, 1e-3, 0.0, v_b0, "foh")
    r = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=RTOL,
                     stop_time=0.5, output_interval=1e-3,
                     start_values={**p, "input_mode": 2.0, "v_b": v_b0}, input=signals,
                     output=NAMES + ["x_floor", "v_floor"])
    for name in NAMES + ["x_floor", "v_floor"]:
        peak = np.max(np.abs(ref[name]))
        err = np.max(np.abs(r[name] - ref[name])) / peak
        assert err <= ME_ACC_TOL, f"{fmu}: {name} off by {err:.2e} of its peak {peak:.4g}"


@pytest.mark.parametrize("version,fmu", [(2, SEAT2), (3, SEAT3)], ids=["fmi2", "fmi3"])
def test_directional_derivatives_in_acceleration_mode(version, fmu):
    """In input_mode = 2 the Model Exchange Jacobian over the 18 states and the input a_b is
    the relative model's A, B (built above from the floor-relative equations), and C, D of every
    output."""
    p = random_parameters(13)
    rhs = relative_rhs(p)
    J = jacobians(fmu, version, {**p, "input_mode": 2.0}, states=FLOOR_STATES, inputs=["a_b"],
                  derivatives=[f"{q}{'_se' if d == 'se' else d}" for q in "va" for d in DOFS]
                  + ["v_floor", "a_floor"])
    AB = np.column_stack([rhs(e[:18], e[18]) for e in np.eye(19)])
    assert np.allclose(J[:18], AB, rtol=1e-13, atol=1e-13 * np.abs(AB).max()), "A, B"

    def out(e):
        w, a_b = e[:18], e[18]
        acc = rhs(w, a_b)[8:16]
        y = {}
        for i, d in enumerate(DOFS):
            s = "_se" if d == "se" else d
            y["x" + s], y["v" + s], y["a" + s] = w[i], w[8 + i], acc[i]
        y["ssws"] = w[0] - w[16]
        y["F_b"] = y["F_total"] = p["k_se"] * (w[0] - w[16]) + p["c_se"] * (w[8] - w[17])
        return [y[n] for n in NAMES]
    CD = np.column_stack([out(e) for e in np.eye(19)])
    assert np.allclose(J[18:], CD, rtol=1e-13, atol=1e-13 * np.abs(CD).max()), "C, D"
