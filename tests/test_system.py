"""The vehicle and the seat as a system: vehicle_seat.ssp run by libcosim (a real SSP master,
libcosimpy from PyPI), against an exact oracle written here: both models combined into one
linear system (the seat's equations from test_fmpy, the quarter car's from docs/vehicle.md)
and discretised with scipy's matrix exponential, the road the same sampled profile. FMPy
cross-checks vehicle.fmu alone."""
import os
import time
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.linalg import expm

from test_fmpy import MASSES, P as SEAT, G, random_parameters, state_space as seat_state_space

ROOT = Path(__file__).resolve().parent.parent
FMUS = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SSP = FMUS / "vehicle_seat.ssp"
VEHICLE = FMUS / "vehicle.fmu"
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}


@pytest.fixture(scope="module")
def built():
    for f in (SSP, VEHICLE):
        if not f.exists():
            pytest.fail(f"{f} does not exist: build it with scripts/build-fmu.sh")


def starts(fmu):
    return {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
            if v.causality == "parameter"}


def vehicle_matrices(p):
    """ż = A z + B0 u + B1 u̇, z = [x_s, x_u, v_s, v_u], u = [z_r, F_seat − F_static]: the
    two equations of motion written out."""
    ms, mu, ks, cs, kt, ct = (p[k] for k in ("m_s", "m_u", "k_s", "c_s", "k_t", "c_t"))
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-ks / ms, ks / ms, -cs / ms, cs / ms],
                  [ks / mu, -(ks + kt) / mu, cs / mu, -(cs + ct) / mu]], float)
    B0 = np.array([[0, 0], [0, 0], [0, 1 / ms], [kt / mu, 0]], float)
    B1 = np.array([[0, 0], [0, 0], [0, 0], [ct / mu, 0]], float)
    return A, B0, B1


def van_loan(A, B0, B1, h):
    """[Φ, Γ0, Γ1] of z(h) = Φ z + Γ0 u + Γ1 u̇ for u linear over the step."""
    n, m = A.shape[0], B0.shape[1]
    E = np.zeros((n + 2 * m, n + 2 * m))
    E[:n, :n], E[:n, n:n + m], E[:n, n + m:] = A, B0, B1
    E[n:n + m, n + m:] = np.eye(m)
    F = expm(E * h)
    return F[:n, :n], F[:n, n:n + m], F[:n, n + m:]


def coupled(pv, ps=SEAT):
    """The whole system as one: z = [seat (16: x_se, x1..x7, v_se..v7), vehicle (4)],
    u = [z_r, 1]. The seat's floor is the sprung mass; the vehicle feels
    F_seat − F_static = F_b − m_susp g − F_static, F_b = k_se (x_se − x_s) + c_se (v_se − v_s)."""
    As, Bs, _ = seat_state_space(ps)
    Av, B0v, B1v = vehicle_matrices(pv)
    A = np.zeros((20, 20))
    A[:16, :16] = As
    A[:16, 16] += Bs[:, 0]  # x_b = x_s
    A[:16, 18] += Bs[:, 1]  # v_b = v_s
    A[16:, 16:] = Av
    fb = np.zeros(20)
    fb[0], fb[16], fb[8], fb[18] = ps["k_se"], -ps["k_se"], ps["c_se"], -ps["c_se"]
    A[16:, :] += np.outer(B0v[:, 1], fb)
    offset = -G * sum(ps[m] for m in MASSES) - pv["F_static"]
    B0 = np.zeros((20, 2))
    B0[16:, 0] = B0v[:, 0]
    B0[16:, 1] = B0v[:, 1] * offset
    B1 = np.zeros((20, 2))
    B1[16:, 0] = B1v[:, 0]
    return A, B0, B1


def oracle(A, B0, B1, h, zr):
    """States at t_k = k h, k = 0..len(zr)-1, from rest, the road linear between samples."""
    Phi, G0, G1 = van_loan(A, B0, B1, h)
    z = np.zeros((len(zr), A.shape[0]))
    for k in range(len(zr) - 1):
        z[k + 1] = Phi @ z[k] + G0 @ [zr[k], 1.0] + G1 @ [(zr[k + 1] - zr[k]) / h, 0.0]
    return z


# What is compared: outputs of the states alone (no direct feedthrough, so no question of
# when a master samples them), with their index in the oracle's state.
WATCH = {("vehicle", "x_floor"): 16, ("vehicle", "v_floor"): 18, ("vehicle", "x_u"): 17,
         ("seat", "x_se"): 0, ("seat", "x1"): 1, ("seat", "v1"): 9, ("seat", "x7"): 7}


def run_libcosim(h, stop=10.0, initial=None, extra=()):
    """The SSP in libcosim's fixed-step master at step h (s); samples at t_k, k = 1..N."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(SSP), step_size=int(round(h * 1e9)))
    index = {i.name.decode(): i.index for i in ex.slave_infos()}
    refs = {c: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for c, i in index.items()}
    for (c, name), value in (initial or {}).items():
        ex.real_initial_value(index[c], refs[c][name], value)
    n = int(round(stop / h))
    obs = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(obs)
    names = list(WATCH) + [("vehicle", "z_r")] + list(extra)
    for c, name in names:
        obs.start_time_series(index[c], refs[c][name], CosimVariableType.REAL)
    t0 = time.perf_counter()
    assert ex.simulate_until(int(round(stop * 1e9)))
    elapsed = time.perf_counter() - t0
    out = {}
    for c, name in names:
        t, steps, x = obs.time_series_real_samples(index[c], refs[c][name], 1, n + 10)
        assert list(steps) == list(range(1, n + 1)), (c, name, steps[:3], steps[-3:])
        out[(c, name)] = np.array(x)
    out["time"] = np.array(t) * 1e-9
    return out, elapsed


def test_the_ssp_is_an_ssp_1_0_archive_of_both_fmus(built):
    with zipfile.ZipFile(SSP) as z:
        names = set(z.namelist())
        assert {"SystemStructure.ssd", "resources/vehicle.fmu", "resources/seat.fmu"} <= names
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    assert root.get("version") == "1.0"
    comps = {c.get("name"): c.get("source") for c in root.iterfind(".//ssd:Component", SSD_NS)}
    assert comps == {"vehicle": "resources/vehicle.fmu", "seat": "resources/seat.fmu"}
    conns = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in root.iterfind(".//ssd:Connection", SSD_NS)}
    assert conns == {("vehicle", "x_floor", "seat", "x_b"), ("vehicle", "v_floor", "seat", "v_b"),
                     ("seat", "F_total", "vehicle", "F_seat")}
    exp = root.find("ssd:DefaultExperiment", SSD_NS)
    assert float(exp.get("startTime")) == 0.0 and float(exp.get("stopTime")) == 10.0


def test_the_system_starts_and_stays_at_rest_on_a_flat_road(built):
    """The seat's static weight in F_total is the vehicle's F_static: nothing moves."""
    out, _ = run_libcosim(1e-3, stop=2.0, initial={("vehicle", "road_external"): 1.0})
    for key in WATCH:
        assert np.abs(out[key]).max() < 1e-12, (key, np.abs(out[key]).max())
    # With a seat load the vehicle was not told about, it starts displaced, at rest.
    out, _ = run_libcosim(1e-3, stop=2.0, initial={("vehicle", "road_external"): 1.0,
                                                   ("vehicle", "F_static"): -700.0})
    x = out[("vehicle", "x_floor")]
    assert np.ptp(x) < 1e-12 and x[0] < -0.01


def test_libcosim_converges_linearly_to_the_exact_oracle(built):
    pv = starts(VEHICLE)
    A, B0, B1 = coupled(pv)
    steps = [4e-3, 2e-3, 1e-3, 5e-4]
    errors, one_way = [], None
    for h in steps:
        out, elapsed = run_libcosim(h)
        zr = np.concatenate([[0.0], out[("vehicle", "z_r")]])
        z = oracle(A, B0, B1, h, zr)[1:]
        err = max(np.abs(out[key] - z[:, i]).max() / np.abs(z[:, i]).max() for key, i in WATCH.items())
        errors.append(err)
        print(f"h = {h * 1e3:g} ms: largest error {err:.3e} of the peak; libcosim run {elapsed:.3f} s")
        if h == 1e-3:
            # The test can fail: the floor without the seat's feedback (the seat's force held at
            # its static value) is far further from libcosim than the coupling error.
            Av, B0v, B1v = vehicle_matrices(pv)
            zv = oracle(Av, np.column_stack([B0v[:, 0], np.zeros(4)]), B1v, h, zr)[1:]
            one_way = np.abs(out[("vehicle", "x_floor")] - zv[:, 0]).max() / np.abs(zv[:, 0]).max()
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    print(f"fitted order {order:.3f}; without the seat's feedback the floor is off by {one_way:.3e}")
    assert all(a > b for a, b in zip(errors, errors[1:])), errors
    assert 0.9 < order < 1.1, (order, errors)
    assert errors[2] < 0.05, errors
    assert one_way > 10 * errors[2], (one_way, errors)


def test_libcosim_converges_to_the_oracle_with_every_parameter_random(built):
    """The same check with every seat and vehicle parameter at its own random value (seeded),
    so that a coefficient of one model used in the place of another, or a connection to the
    wrong variable, shows; Table 1's equal values would hide it."""
    seed = 20261216
    ps = random_parameters(seed)
    rng = np.random.default_rng(seed + 1)
    pv = dict(m_s=float(rng.uniform(150.0, 400.0)), m_u=float(rng.uniform(25.0, 60.0)),
              k_s=float(rng.uniform(1.2e4, 3e4)), c_s=float(rng.uniform(800.0, 2500.0)),
              k_t=float(rng.uniform(1.4e5, 2.6e5)), c_t=float(rng.uniform(20.0, 300.0)))
    # The vehicle told the seat's weight, as documented, so that both start at rest.
    pv["F_static"] = -G * sum(ps[m] for m in MASSES)
    print(f"\nseeds {seed}, {seed + 1}: seat {ps}\nvehicle {pv}")
    initial = {("seat", k): v for k, v in ps.items()} | {("vehicle", k): v for k, v in pv.items()}
    A, B0, B1 = coupled(pv, ps)
    errors = []
    for h in (2e-3, 1e-3, 5e-4):
        out, _ = run_libcosim(h, stop=4.0, initial=initial)
        zr = np.concatenate([[0.0], out[("vehicle", "z_r")]])
        z = oracle(A, B0, B1, h, zr)[1:]
        errors.append(max(np.abs(out[key] - z[:, i]).max() / np.abs(z[:, i]).max()
                          for key, i in WATCH.items()))
    order = np.polyfit(np.log([2e-3, 1e-3, 5e-4]), np.log(errors), 1)[0]
    print(f"errors {errors}, fitted order {order:.3f}")
    assert 0.9 < order < 1.1, (order, errors)
    assert errors[-1] < 0.05, errors


# ---- vehicle.fmu alone, by FMPy ---------------------------------------------------------------

PV = dict(m_s=287.3, m_u=41.7, k_s=17320.0, c_s=1213.0, k_t=181500.0, c_t=97.0, F_static=-812.4)


def test_validate_fmu_reports_no_problem(built):
    assert validate_fmu(str(VEHICLE)) == []
    md = read_model_description(str(VEHICLE), validate=True)
    assert md.coSimulation.modelIdentifier == "vehicle"
    assert md.defaultExperiment.stopTime == "10" or float(md.defaultExperiment.stopTime) == 10.0


def vehicle_outputs(p, z, zr, f):
    Av, B0v, _ = vehicle_matrices(p)
    dz = Av @ z + B0v @ [zr, f - p["F_static"]]
    return {"x_floor": z[0], "v_floor": z[2], "a_floor": dz[2], "x_u": z[1], "v_u": z[3],
            "z_r": zr, "d_tyre": z[1] - zr}


NAMES = ["x_floor", "v_floor", "a_floor", "x_u", "v_u", "z_r", "d_tyre"]


def fmpy_vehicle(inputs, names, start_values, stop, h):
    t = np.round(np.arange(0.0, stop + h / 2, h), 12)
    cols = [(n, f(t)) for n, f in inputs.items()]
    signal = np.array(list(zip(t, *[c for _, c in cols])), dtype=[("time", float)] + [(n, float) for n, _ in cols])
    res = simulate_fmu(str(VEHICLE), stop_time=stop, step_size=h, output_interval=h, input=signal,
                       output=names, start_values=start_values)
    return t, res


def check(res, ref, names):
    for n in names:
        peak = np.abs(ref[n]).max()
        assert peak > 0, n
        err = np.abs(res[n] - ref[n]).max()
        assert err <= 1e-9 * peak, f"{n}: {err:.3e} of peak {peak:.3e}"


def test_fmpy_measured_road_and_seat_force_against_the_oracle(built):
    """road_external = 1: FMPy holds z_r_in and F_seat over each step (zero-order hold)."""
    h, stop = 1e-3, 3.0
    road = lambda t: 0.012 * np.sin(2 * np.pi * 1.3 * t) + 0.004 * np.sin(2 * np.pi * 9.1 * t + 0.7)
    force = lambda t: PV["F_static"] + 150.0 * np.sin(2 * np.pi * 2.2 * t) + 60.0 * np.cos(2 * np.pi * 7.3 * t)
    t, res = fmpy_vehicle({"z_r_in": road, "F_seat": force}, NAMES, dict(PV, road_external=1.0), stop, h)
    Av, B0v, B1v = vehicle_matrices(PV)
    Phi, G0, _ = van_loan(Av, B0v, B1v, h)
    zr, f = road(t), force(t)
    # Settled at the first inputs: x_u = z_r + ΔF/k_t, x_s = x_u + ΔF/k_s.
    df = f[0] - PV["F_static"]
    z = np.array([zr[0] + df / PV["k_t"] + df / PV["k_s"], zr[0] + df / PV["k_t"], 0, 0])
    rows = [vehicle_outputs(PV, z, zr[0], f[0])]
    for k in range(len(t) - 1):
        z = Phi @ z + G0 @ [zr[k], f[k] - PV["F_static"]]
        rows.append(vehicle_outputs(PV, z, zr[k], f[k]))
    ref = {n: np.array([r[n] for r in rows]) for n in NAMES}
    check(res, ref, NAMES)


def test_fmpy_internal_road_against_the_oracle(built):
    """The internal road (class D, 17 m/s, seed 5): the oracle takes the FMU's own road
    heights at the communication points and draws straight lines between them."""
    h, stop = 1e-3, 4.0
    force = lambda t: PV["F_static"] + 200.0 * np.sin(2 * np.pi * 1.7 * t)
    sv = dict(PV, road_class=4.0, road_speed=17.0, road_seed=5.0)
    t, res = fmpy_vehicle({"F_seat": force}, NAMES, sv, stop, h)
    zr, f = res["z_r"], force(t)
    assert zr[0] == 0.0 and np.abs(zr).max() > 1e-3
    Av, B0v, B1v = vehicle_matrices(PV)
    Phi, G0, G1 = van_loan(Av, B0v, B1v, h)
    df = f[0] - PV["F_static"]
    z = np.array([df / PV["k_t"] + df / PV["k_s"], df / PV["k_t"], 0, 0])
    rows = [vehicle_outputs(PV, z, zr[0], f[0])]
    for k in range(len(t) - 1):
        z = Phi @ z + G0 @ [zr[k], f[k] - PV["F_static"]] + G1 @ [(zr[k + 1] - zr[k]) / h, 0]
        rows.append(vehicle_outputs(PV, z, zr[k + 1], f[k]))
    ref = {n: np.array([r[n] for r in rows]) for n in NAMES}
    check(res, ref, NAMES)
    # Another seed is another road; the same seed the same.
    _, other = fmpy_vehicle({"F_seat": force}, ["z_r"], dict(sv, road_seed=6.0), 1.0, h)
    _, same = fmpy_vehicle({"F_seat": force}, ["z_r"], sv, 1.0, h)
    assert not np.allclose(other["z_r"], zr[:len(other)])
    assert np.array_equal(same["z_r"], zr[:len(same)])


def test_hostile_values_are_refused_and_reset_recovers(built, tmp_path):
    """Through FMPy's raw FMI calls: bad values get fmi2Error with a message naming the
    variable, change nothing, and the instance goes on; a step that would overflow leaves
    the instance in the Error state, and fmi2Reset recovers it."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi1 import FMICallException

    md = read_model_description(str(VEHICLE))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    messages = []
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(VEHICLE), str(tmp_path)),
                      modelIdentifier="vehicle", instanceName="hostile")
    slave.instantiate(loggingOn=True, callbacks=None)
    from fmpy.fmi2 import fmi2CallbackLoggerTYPE  # noqa: F401  (the default logger prints)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    for name, value in [("m_s", float("nan")), ("m_s", 0.5), ("k_t", 1e9), ("road_class", 2.5),
                        ("road_class", 9.0), ("road_external", 0.5), ("road_seed", 1.25),
                        ("road_speed", float("inf")), ("c_s", -1.0), ("x_floor", 0.0),
                        ("F_tyre_static", 1.0)]:
        before = slave.getReal([vr[name]])
        with pytest.raises(FMICallException):
            slave.setReal([vr[name]], [value])
        assert slave.getReal([vr[name]]) == before or np.isnan(value), name
    slave.setReal([vr["road_class"]], [5.0])
    slave.exitInitializationMode()
    t, h = 0.0, 1e-3
    for _ in range(100):
        slave.doStep(t, h)
        t += h
    y = slave.getReal([vr[n] for n in NAMES])
    assert all(np.isfinite(y)) and y[NAMES.index("z_r")] != 0.0
    for bad in (0.0, -1e-3, 0.2, float("nan")):
        with pytest.raises(FMICallException):
            slave.doStep(t, bad)
    slave.setReal([vr["F_seat"]], [1.7e308])
    slave.setRealInputDerivatives([vr["F_seat"]], [1], [1e308])  # F_seat would reach inf
    with pytest.raises(FMICallException):
        slave.doStep(t, 0.1)
    slave.reset()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.doStep(0.0, h)
    assert all(np.isfinite(slave.getReal([vr[n] for n in NAMES])))
    slave.terminate()
    slave.freeInstance()


# ---- the vehicle's documents ------------------------------------------------------------------

def describe_vehicle(*args):
    import subprocess
    import sys
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "describe_vehicle.py"), *args],
                          check=True, capture_output=True, text=True).stdout


def test_docs_vehicle_table_is_the_model_description():
    assert describe_vehicle("markdown") in (ROOT / "docs" / "systems.md").read_text(encoding="utf-8"), \
        "docs/systems.md's vehicle table differs from modelDescription/vehicle/modelDescription.xml: " \
        "paste the output of scripts/describe_vehicle.py markdown"


def test_vehicle_fmu_carries_its_generated_manual(built):
    page = describe_vehicle("html")
    with zipfile.ZipFile(VEHICLE) as z:
        assert z.read("documentation/index.html").decode() == page
        assert z.read("modelDescription.xml") == (ROOT / "modelDescription" / "vehicle" / "modelDescription.xml").read_bytes()
    assert "{{" not in page and "http" not in page.replace('xmlns="http://www.w3.org/2000/svg"', "")
    md = read_model_description(str(VEHICLE))
    for v in md.modelVariables:
        assert f'id="var-{v.name}"' in page, v.name
    for words in ["Golden Car", "ASTM E1926", "World Bank Technical Paper 45", "ISO 8608",
                  "first-order hold", "F_static", "road_external"]:
        assert words in " ".join(page.split()), words


def test_fmu_states_continue_bit_for_bit(built, tmp_path):
    """A state taken mid-run (internal road, seat force ramping) and restored, directly and
    through serialisation, continues exactly as the run it was taken from."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(VEHICLE))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out = [vr[n] for n in NAMES]
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(VEHICLE), str(tmp_path)),
                      modelIdentifier="vehicle", instanceName="states")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["road_class"], vr["road_seed"], vr["k_s"]], [6.0, 77.0, 21000.0])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    t, h = 0.0, 2e-3

    def run(n):
        nonlocal t
        ys = []
        for k in range(n):
            slave.setReal([vr["F_seat"]], [PV["F_static"] + 50.0 * np.sin(3.0 * t)])
            slave.setRealInputDerivatives([vr["F_seat"]], [1], [150.0 * np.cos(3.0 * t)])
            slave.doStep(t, h)
            t += h
            ys.append(slave.getReal(out))
        return np.array(ys)

    run(300)
    state, t_saved = slave.getFMUstate(), t
    blob = slave.serializeFMUstate(state)
    first = run(200)
    slave.setFMUstate(state)
    t = t_saved
    again = run(200)
    restored = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(restored)
    t = t_saved
    third = run(200)
    assert np.array_equal(first, again) and np.array_equal(first, third)
    assert np.abs(first[:, NAMES.index("z_r")]).max() > 1e-3
    slave.freeFMUstate(state)
    slave.freeFMUstate(restored)
    slave.terminate()
    slave.freeInstance()


def test_a_reset_vehicle_reads_its_road_back_bit_for_bit(built, tmp_path):
    """The road is recorded on an instance's first run and read back after fmi2Reset: through
    the C API, every run after a reset (as long, longer than the first, with a state taken
    and restored mid-run) gives the bits of a fresh instance, which turns its phasors."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(VEHICLE))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out = [vr[n] for n in NAMES]
    unzipped = extract(str(VEHICLE), str(tmp_path))

    def instance(name):
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="vehicle",
                      instanceName=name)
        s.instantiate()
        return s

    def run(slave, n, h=1e-3, reset=False, restore_at=None):
        if reset:
            slave.reset()
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr["road_class"], vr["road_seed"]], [5.0, 31.0])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        ys, state = [], None
        for k in range(n):
            t = k * h
            slave.setReal([vr["F_seat"]], [PV["F_static"] + 40.0 * np.sin(5.0 * t)])
            slave.doStep(t, h)
            ys.append(slave.getReal(out))
            if k == restore_at:
                state = slave.getFMUstate()
        if state is not None:
            # Back to the state and on again: as the run went.
            slave.setFMUstate(state)
            again = []
            for k in range(restore_at + 1, n):
                t = k * h
                slave.setReal([vr["F_seat"]], [PV["F_static"] + 40.0 * np.sin(5.0 * t)])
                slave.doStep(t, h)
                again.append(slave.getReal(out))
            assert np.array_equal(np.array(again), np.array(ys[restore_at + 1:]))
            slave.freeFMUstate(state)
        return np.array(ys)

    taped = instance("taped")
    first = run(taped, 1500)
    for n, restore in [(1500, None), (2600, None), (1500, 1234)]:
        fresh = instance(f"fresh{n}")
        want = run(fresh, n)
        fresh.terminate()
        fresh.freeInstance()
        got = run(taped, n, reset=True, restore_at=restore)
        assert np.array_equal(got, want), n
    assert np.array_equal(first, want[:1500])
    assert np.abs(first[:, NAMES.index("z_r")]).max() > 1e-3
