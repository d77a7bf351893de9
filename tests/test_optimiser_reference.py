"""The optimiser's evaluation of one design (`optimiser --evaluate`), for every kind of floor
and both input holds, against a computation that shares no code with it: the model
assembled here link by link from docs/model.md, discretised exactly with scipy's expm, the
floors generated here from their documented formulas (the ISO 8608 road from its documented
harmonics and the ChaCha8 stream of its seed), the metrics and the ISO 2631-1 Annex A
weightings designed here from the standard's formulas.

Every parameter of the seat and the body is set (`--set`) to its own random value (seeded,
the seed printed), so a mix-up of two coefficients shows. Every output's peak and rms is
compared, with vdv, mtvv, crest, SEAT, weighted rms and metrics on their own windows.
"""
import json
import math
import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import polynomial as P
from scipy import signal
from scipy.linalg import expm

ROOT = Path(__file__).resolve().parent.parent
FMU = Path(os.environ.get("SEAT_FMU", ROOT / "target" / "fmu" / "seat.fmu"))
G = 9.80665  # standard gravity, m/s2
SEED = 20261215

# Coordinates in the FMU's order, x = [x_se, x1, ..., x7].
DOF = {"se": 0, "1": 1, "2": 2, "3": 3, "4": 4, "5": 5, "6": 6, "7": 7}
# docs/model.md, "The links": coefficient suffix, the two coordinates (a, b) it acts on as x_a - x_b.
LINKS = [("8", "7", "se"), ("7", "2", "7"), ("6", "6", "7"), ("5", "5", "6"), ("4", "4", "5"),
         ("3", "3", "4"), ("2", "3", "2"), ("1", "1", "2")]
MASSES = ["m_se"] + [f"m{i}" for i in range(1, 8)]
BODY = MASSES + [f"k{i}" for i in range(1, 9)] + [f"c{i}" for i in range(1, 9)]
NAMES = ["x_se"] + [f"x{i}" for i in range(1, 8)] + ["v_se"] + [f"v{i}" for i in range(1, 8)] \
    + ["a_se"] + [f"a{i}" for i in range(1, 8)] + ["ssws", "F_b", "F_total"]


def random_parameters(rng):
    """Every parameter its own value: masses 0.5-40 kg, stiffnesses 5e3-9e4 N/m, dampings
    50-4000 N.s/m, all inside the FMU's ranges."""
    p = {}
    for m in MASSES:
        p[m] = float(rng.uniform(0.5, 40.0))
    for i in range(1, 9):
        p[f"k{i}"] = float(rng.uniform(5e3, 9e4))
        p[f"c{i}"] = float(rng.uniform(50.0, 4000.0))
    p["k_se"] = float(rng.uniform(5e3, 3e5))
    p["c_se"] = float(rng.uniform(50.0, 1000.0))
    assert len(set(p.values())) == len(p)
    return p


def model(p):
    """A, B of z' = A z + B u, z = [x; v], u = [x_b; v_b], assembled link by link
    (docs/model.md, matrix form)."""
    K, C = np.zeros((8, 8)), np.zeros((8, 8))
    for suffix, a, b in LINKS:
        i, j = DOF[a], DOF[b]
        for Mx, coef in ((K, p["k" + suffix]), (C, p["c" + suffix])):
            Mx[i, i] += coef
            Mx[j, j] += coef
            Mx[i, j] -= coef
            Mx[j, i] -= coef
    K[0, 0] += p["k_se"]
    C[0, 0] += p["c_se"]
    Minv = np.diag([1.0 / p[m] for m in MASSES])
    F = np.zeros((8, 2))
    F[0] = [p["k_se"], p["c_se"]]
    A = np.block([[np.zeros((8, 8)), np.eye(8)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((8, 2)), Minv @ F])
    return A, B


def simulate(p, u, h, hold):
    """Every output at every communication point, the inputs u[k] = (x_b, v_b) at t_k.
    Exact over each step (Van Loan): held (ZOH) or moving linearly to the next sample (FOH).
    Outputs at t_k use u[k]; the model starts at rest at the equilibrium for x_b(0)."""
    A, B = model(p)
    n = 16
    E = np.zeros((n + 4, n + 4))
    E[:n, :n], E[:n, n:n + 2], E[n:n + 2, n + 2:] = A * h, B * h, np.eye(2) * h
    Ex = expm(E)
    Phi, G0, G1 = Ex[:n, :n], Ex[:n, n:n + 2], Ex[:n, n + 2:]
    z = np.zeros(n)
    z[:8] = u[0, 0]
    Z = np.empty((len(u), n))
    Z[0] = z
    for k in range(len(u) - 1):
        w = (u[k + 1] - u[k]) / h if hold == "foh" else np.zeros(2)
        z = Phi @ z + G0 @ u[k] + G1 @ w
        Z[k + 1] = z
    acc = (Z @ A.T + u @ B.T)[:, 8:]
    y = {}
    for i, s in enumerate(["_se"] + [str(j) for j in range(1, 8)]):
        y["x" + s], y["v" + s], y["a" + s] = Z[:, i], Z[:, 8 + i], acc[:, i]
    y["ssws"] = Z[:, 0] - u[:, 0]
    y["F_b"] = p["k_se"] * (Z[:, 0] - u[:, 0]) + p["c_se"] * (Z[:, 8] - u[:, 1])
    y["F_total"] = y["F_b"] - G * sum(p[m] for m in MASSES)
    return y


# ---- floors, from docs/optimiser.md and docs/guide.md ----

def sine(t, A=0.025, D=0.8, V=6.38):
    w = np.pi * V / D
    return A * np.sin(w * t), A * w * np.cos(w * t), -A * w * w * np.sin(w * t)


def hump(t, A=0.025, D=0.8, V=6.38):
    x, v, a = sine(t, A, D, V)
    on = t <= D / V
    return x * on, v * on, a * on


def step(t, height=0.02, rise=0.005):
    s = np.pi * t / rise
    up = t < rise
    x = np.where(up, height * (1 - np.cos(s)) / 2, height)
    v = np.where(up, height * np.pi / (2 * rise) * np.sin(s), 0.0)
    a = np.where(up, height * np.pi ** 2 / (2 * rise ** 2) * np.cos(s), 0.0)
    return x, v, a


MASK32 = 0xFFFFFFFF


def chacha8_words(key_words, blocks):
    """ChaCha with 8 rounds (Bernstein): `blocks` 16-word blocks from counter 0, stream 0."""
    def rotl(x, r):
        return ((x << r) | (x >> (32 - r))) & MASK32

    def qr(s, a, b, c, d):
        s[a] = (s[a] + s[b]) & MASK32; s[d] = rotl(s[d] ^ s[a], 16)
        s[c] = (s[c] + s[d]) & MASK32; s[b] = rotl(s[b] ^ s[c], 12)
        s[a] = (s[a] + s[b]) & MASK32; s[d] = rotl(s[d] ^ s[a], 8)
        s[c] = (s[c] + s[d]) & MASK32; s[b] = rotl(s[b] ^ s[c], 7)

    out = []
    for counter in range(blocks):
        init = [0x61707865, 0x3320646E, 0x79622D32, 0x6B206574] + list(key_words) \
            + [counter & MASK32, counter >> 32, 0, 0]
        s = list(init)
        for _ in range(4):
            qr(s, 0, 4, 8, 12); qr(s, 1, 5, 9, 13); qr(s, 2, 6, 10, 14); qr(s, 3, 7, 11, 15)
            qr(s, 0, 5, 10, 15); qr(s, 1, 6, 11, 12); qr(s, 2, 7, 8, 13); qr(s, 3, 4, 9, 14)
        out.extend((x + y) & MASK32 for x, y in zip(s, init))
    return out


def seed_key(seed):
    """The 32-byte key of rand's `seed_from_u64`: eight PCG32 outputs, little-endian."""
    state, words = seed, []
    for _ in range(8):
        state = (state * 0x5851F42D4C957F2D + 0xA17654E46FBE17F3) % (1 << 64)
        xorshifted = (((state >> 18) ^ state) >> 27) & MASK32
        rot = state >> 59
        words.append(((xorshifted >> rot) | (xorshifted << ((32 - rot) & 31))) & MASK32)
    return words


def road_harmonics(gd0, seed):
    """The documented sum of harmonics: one per 0.001 cycles/m bin over 0.011-2.83 cycles/m,
    frequency drawn in its bin, then phase, each uniform from 53 bits of a 64-bit draw."""
    n_lo, n_hi, dn, n0 = 0.011, 2.83, 0.001, 0.1
    bins = math.ceil((n_hi - n_lo) / dn)
    words = chacha8_words(seed_key(seed), (4 * bins + 15) // 16)
    draws = [words[2 * i] | (words[2 * i + 1] << 32) for i in range(2 * bins)]
    unit = [(d >> 11) * (1.0 / (1 << 53)) for d in draws]
    n, amp, phase = np.empty(bins), np.empty(bins), np.empty(bins)
    for i in range(bins):
        lo = n_lo + i * dn
        hi = min(lo + dn, n_hi)
        n[i] = lo + (hi - lo) * unit[2 * i]
        phase[i] = 2.0 * math.pi * unit[2 * i + 1]
        amp[i] = math.sqrt(2.0 * gd0 * n0 * n0 * (1.0 / lo - 1.0 / hi))
    return n, amp, phase


def road(t, gd0, speed, seed):
    n, amp, phase = road_harmonics(gd0, seed)
    w = 2.0 * np.pi * n * speed
    arg = np.outer(t, w) + phase
    c, s = np.cos(arg), np.sin(arg)
    z0 = np.sum(amp * np.cos(phase))
    return c @ amp - z0, -(s @ (amp * w)), -(c @ (amp * w * w))


def central(t, y):
    """Central differences inside, one-sided at the ends (docs: a CSV's missing columns)."""
    i = np.arange(len(t))
    p, q = np.maximum(i - 1, 0), np.minimum(i + 1, len(t) - 1)
    return (y[q] - y[p]) / (t[q] - t[p])


# ---- ISO 2631-1 Annex A, Table A.2, and the metrics ----

ANNEX_A = {  # f1, f2, f3, f4, Q4, (f5, Q5, f6, Q6)
    "wk": (0.4, 100.0, 12.5, 12.5, 0.63, (2.37, 0.91, 3.35, 0.91)),
    "wd": (0.4, 100.0, 2.0, 2.0, 0.63, None),
    "wf": (0.08, 0.63, math.inf, 0.25, 0.86, (0.0625, 0.80, 0.1, 0.80)),
}


def analog_sections(name):
    """(numerator, denominator in powers of s, highest first; zero and pole pre-warping
    frequencies in rad/s) of each factor: high pass, low pass, acceleration-velocity
    transition, upward step."""
    f1, f2, f3, f4, q4, up = ANNEX_A[name]
    w1, w2, w3, w4 = (2 * np.pi * f for f in (f1, f2, f3, f4))
    q = 1 / math.sqrt(2)
    secs = [([1.0, 0.0, 0.0], [1.0, w1 / q, w1 ** 2], w1, w1),
            ([0.0, 0.0, w2 ** 2], [1.0, w2 / q, w2 ** 2], w2, w2),
            ([0.0, w4 ** 2 / w3, w4 ** 2], [1.0, w4 / q4, w4 ** 2], w3 if f3 < math.inf else w4, w4)]
    if up:
        f5, q5, f6, q6 = up
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        secs.append(([1.0, w5 / q5, w5 ** 2], [1.0, w6 / q6, w6 ** 2], w5, w6))
    return secs


def analog(name, f):
    s = 2j * np.pi * np.asarray(f)
    return np.prod([np.polyval(b, s) / np.polyval(a, s) for b, a, _, _ in analog_sections(name)], axis=0)


def bilinear_sos(name, h):
    """Each section by s = c (1 - q)/(1 + q), q = 1/z, c = w / tan(w h / 2), times (1 + q)^2:
    the numerator warped at its zeros' frequency, the denominator at its poles'."""
    def warp(poly, w):
        c = w / math.tan(w * h / 2)
        out = np.zeros(3)
        for k, coef in enumerate(poly[::-1]):  # the coefficient of s^k
            term = coef * c ** k * P.polymul(P.polypow([1.0, -1.0], k), P.polypow([1.0, 1.0], 2 - k))
            out[:len(term)] += term
        return out  # in powers of q, lowest first

    rows = []
    for b, a, wz, wp in analog_sections(name):
        num, den = warp(b, wz), warp(a, wp)
        rows.append(np.concatenate([num / den[0], den / den[0]]))
    return np.array(rows)


def weigh(name, y, h):
    return signal.sosfilt(bilinear_sos(name, h), y)


def metric(kind, y, t, h, frm, to):
    w = (t >= frm - 1e-9 * h) & (t <= to + 1e-9 * h)
    yw = y[w]
    if kind == "peak":
        return np.max(np.abs(yw))
    if kind == "rms":
        return math.sqrt(np.trapezoid(yw ** 2, dx=h) / ((len(yw) - 1) * h))
    if kind == "vdv":
        return np.trapezoid(yw ** 4, dx=h) ** 0.25
    if kind == "mtvv":
        n = round(1.0 / h)
        return math.sqrt(np.max(np.convolve(yw ** 2, np.ones(n))[:len(yw)] / n))
    if kind == "crest":
        return metric("peak", y, t, h, frm, to) / metric("rms", y, t, h, frm, to)
    raise ValueError(kind)


# ---- the optimiser ----

@pytest.fixture(scope="session")
def optimiser():
    """The optimiser binary: $OPTIMISER, or the debug build, brought up to date here."""
    exe = os.environ.get("OPTIMISER")
    if exe:
        return exe
    subprocess.run(["cargo", "build", "-q", "-p", "optimiser", "--bin", "optimiser"], cwd=ROOT, check=True)
    return str(Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "debug" / "optimiser")


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """seat.fmu as built (it can interpolate its inputs: the optimiser gives it the inputs'
    slopes, a first-order hold) and a copy that says it cannot (inputs held over each step)."""
    if not FMU.exists():
        pytest.fail(f"{FMU} does not exist: build it with scripts/build-fmu.sh")
    zoh = tmp_path_factory.mktemp("zoh") / "seat.fmu"
    with zipfile.ZipFile(FMU) as src, zipfile.ZipFile(zoh, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert text.count('canInterpolateInputs="true"') == 1
                data = text.replace('canInterpolateInputs="true"', 'canInterpolateInputs="false"').encode()
            dst.writestr(item, data)
    return {"foh": str(FMU), "zoh": str(zoh)}


def evaluate(exe, fmu, excitation, p, objective, stop, h, tmp, extra=()):
    """One design through `optimiser --evaluate`: every body parameter held at p (--set), the
    design (k_se, c_se) evaluated. Returns the study's JSON."""
    cmd = [exe, "--fmu", fmu, "--excitation", excitation, "--objective", objective,
           "--stop-time", repr(stop), "--step", repr(h), "--out", str(tmp), "--threads", "1",
           "--evaluate", f"k_se={p['k_se']!r},c_se={p['c_se']!r}", *extra]
    for name in BODY:
        cmd += ["--set", f"{name}={p[name]!r}"]
    run = subprocess.run(cmd, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    (path,) = Path(tmp).glob("*-evaluation.json")
    return json.loads(path.read_text())


def metric_calls(floor_moves):
    """(label, kind, signal, weighting, from, to) of every metric the objective uses."""
    calls = []
    for o in NAMES:
        calls += [(f"peak({o})", "peak", o, None, None, None), (f"rms({o})", "rms", o, None, None, None)]
    calls += [
        ("vdv(a1)", "vdv", "a1", None, None, None), ("vdv(a_se)", "vdv", "a_se", None, None, None),
        ("mtvv(a1)", "mtvv", "a1", None, None, None), ("crest(a_se)", "crest", "a_se", None, None, None),
        ("rms(a1, from=0.5, to=1.5)", "rms", "a1", None, 0.5, 1.5),
        ("peak(a_se, from=0.25)", "peak", "a_se", None, 0.25, None),
        ("peak(sag)", "sag", None, None, None, None),
        ("rms(wk(a1))", "rms", "a1", "wk", None, None), ("peak(wk(a_se))", "peak", "a_se", "wk", None, None),
        ("vdv(wk(a7))", "vdv", "a7", "wk", None, None), ("rms(wd(a3))", "rms", "a3", "wd", None, None),
        ("rms(wf(a2))", "rms", "a2", "wf", None, None),
        ("rms(wk(a4), from=1)", "rms", "a4", "wk", 1.0, None),
    ]
    if floor_moves:
        calls += [("peak(exc.x)", "peak", "exc.x", None, None, None),
                  ("rms(exc.v)", "rms", "exc.v", None, None, None),
                  ("rms(exc.a)", "rms", "exc.a", None, None, None),
                  ("seat(a_se)", "seat", "a_se", None, None, None)]
    return calls


def objective_of(calls):
    """A weighted sum of every call, weights 1, 1.1, 1.2, ... so the terms differ."""
    return " + ".join(f"{1 + i / 10:g}*{c[0]}" for i, c in enumerate(calls))


def reference_metrics(calls, y, floor, p, t, h, stop):
    """Each call's value from the reference histories y and the floor (x, v, a)."""
    sig = dict(y)
    sig["exc.x"], sig["exc.v"], sig["exc.a"] = floor
    out = {}
    for label, kind, s, wt, frm, to in calls:
        frm, to = frm or 0.0, stop if to is None else to
        if kind == "sag":
            out[label] = sum(p[m] for m in MASSES) * G / p["k_se"]
        elif kind == "seat":
            out[label] = 100 * metric("rms", weigh("wk", sig[s], h), t, h, frm, to) \
                / metric("rms", weigh("wk", sig["exc.a"], h), t, h, frm, to)
        else:
            ys = weigh(wt, sig[s], h) if wt else sig[s]
            out[label] = metric(kind, ys, t, h, frm, to)
    return out


def check(result, calls, ref, y):
    """Every metric of the one design, relative to its own value (a signal's peak for a
    metric near 0); the terms and the objective."""
    (design,) = result["designs"]
    assert "error" not in design, design
    got = {m["name"]: m["value"] for m in design["metrics"]}
    assert set(got) == set(ref), set(got) ^ set(ref)
    worst = {True: (0.0, ""), False: (0.0, "")}
    for label, kind, s, wt, *_ in calls:
        tol = 1e-9 if wt or kind == "seat" else 1e-10
        scale = abs(ref[label])
        if s in y and not wt:
            scale = max(scale, 1e-3 * np.max(np.abs(y[s])))
        err = abs(got[label] - ref[label]) / scale
        weighted = bool(wt) or kind == "seat"
        worst[weighted] = max(worst[weighted], (err, label))
        assert err <= tol, f"{label}: optimiser {got[label]!r}, reference {ref[label]!r}, relative {err:.2e}"
    weights = [1 + i / 10 for i in range(len(calls))]
    terms = [t["value"] for t in design["terms"]]
    want = [w * ref[c[0]] for w, c in zip(weights, calls)]
    np.testing.assert_allclose(terms, want, rtol=1e-9)
    assert abs(design["objective"] - sum(want)) <= 1e-9 * sum(abs(v) for v in want)
    return worst


CSV_STOP = 1.5


def write_csv(path, columns, rng):
    """A floor as a table at uneven times (0.6-1.9 ms apart), starting away from 0."""
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.6e-3, 1.9e-3, 2000))])
    t = t[: np.searchsorted(t, CSV_STOP) + 2]
    x = 0.004 + 0.01 * np.sin(9.0 * t) + 0.003 * np.sin(41.0 * t + 0.3) + 0.001 * rng.standard_normal(len(t))
    v = 0.09 * np.cos(9.0 * t) + 0.123 * np.cos(41.0 * t + 0.3)
    a = rng.standard_normal(len(t))
    cols = {"time": t, "x_b": x, "v_b": v, "a_b": a}
    with open(path, "w") as f:
        f.write(",".join(columns) + "\n")
        for i in range(len(t)):
            f.write(",".join(repr(float(cols[c][i])) for c in columns) + "\n")
    return t, x, v, a


CASES = [
    ("sine", "foh"), ("sine", "zoh"), ("hump", "foh"), ("step:rise=0.004", "foh"), ("step:rise=0.004", "zoh"),
    ("road:class=D,speed=15,seed=7", "foh"), ("road:class=D,speed=15,seed=7", "zoh"),
    ("csv:full", "foh"), ("csv:x_b only", "zoh"), ("none", "foh"),
]


@pytest.mark.parametrize("excitation,hold", CASES)
def test_one_evaluation_matches_an_exact_reference(optimiser, fmus, tmp_path, excitation, hold):
    rng = np.random.default_rng([SEED, CASES.index((excitation, hold))])
    p = random_parameters(rng)
    print(f"\n{excitation}, {hold}: parameters from seed [{SEED}, {CASES.index((excitation, hold))}]: {p}")
    h, stop = 1e-3, 2.0
    extra = []
    spec = excitation
    if excitation.startswith("csv"):
        stop = CSV_STOP
        columns = ["time", "x_b", "v_b", "a_b"] if excitation == "csv:full" else ["time", "x_b"]
        path = tmp_path / "floor.csv"
        tr, xr, vr, ar = write_csv(path, columns, rng)
        if excitation != "csv:full":
            vr = central(tr, xr)
            ar = central(tr, vr)
        spec = f"csv:{path}"
    t = np.arange(round(stop / h) + 1) * h
    if excitation == "sine":
        floor = sine(t)
    elif excitation == "hump":
        floor = hump(t)
    elif excitation.startswith("step"):
        floor = step(t, rise=0.004)
    elif excitation.startswith("road"):
        floor = road(t, 1024e-6, 15.0, 7)
    elif excitation.startswith("csv"):
        floor = tuple(np.interp(t, tr, c) for c in (xr, vr, ar))
    else:
        # No floor: the inputs held at constants, the floor's signals all 0.
        extra = ["--input", "x_b=0.003", "--input", "v_b=-0.02"]
        floor = (np.zeros_like(t),) * 3
    u = np.column_stack(floor[:2]) if excitation != "none" else np.tile([0.003, -0.02], (len(t), 1))
    calls = metric_calls(excitation != "none")
    out = tmp_path / "out"
    result = evaluate(optimiser, fmus[hold], spec, p, objective_of(calls), stop, h, out, extra)
    assert result["inputs"] == (["x_b=0.003", "v_b=-0.02"] if excitation == "none" else ["x_b=x", "v_b=v"])
    y = simulate(p, u, h, hold)
    ref = reference_metrics(calls, y, floor, p, t, h, stop)
    worst = check(result, calls, ref, y)
    print(f"largest relative differences: unweighted {worst[False][0]:.2e} ({worst[False][1]}), "
          f"weighted {worst[True][0]:.2e} ({worst[True][1]})")


def test_the_hold_matters_so_the_check_can_fail(fmus):
    """The two holds differ by far more than the tolerance on the sine floor, so a hold
    mixed up (say the inputs' slopes dropped) cannot pass the check above."""
    p = random_parameters(np.random.default_rng(SEED))
    h = 1e-3
    t = np.arange(2001) * h
    u = np.column_stack(sine(t)[:2])
    foh, zoh = simulate(p, u, h, "foh"), simulate(p, u, h, "zoh")
    for name in ["a1", "a_se", "x7"]:
        d = np.max(np.abs(foh[name] - zoh[name])) / np.max(np.abs(foh[name]))
        assert d > 1e-4, (name, d)


def test_the_weightings_are_iso_2631_1s():
    """The analog weightings designed here against values of ISO 2631-1 Table 3 (Wk, Wd) and
    their discretisation against the analog weighting: within 0.3 dB up to 80 Hz at 1 ms."""
    for name, f, want in [("wk", 1.0, 0.482), ("wk", 8.0, 1.036), ("wk", 16.0, 0.768),
                          ("wd", 1.0, 1.011), ("wd", 4.0, 0.512)]:
        assert abs(abs(analog(name, f)) - want) < 0.005 * want, (name, f, abs(analog(name, f)))
    h = 1e-3
    for name in ANNEX_A:
        f = np.geomspace(ANNEX_A[name][0], min(80.0, ANNEX_A[name][1]), 60)
        _, resp = signal.sosfreqz(bilinear_sos(name, h), worN=f, fs=1 / h)
        err_db = 20 * np.log10(np.abs(resp) / np.abs(analog(name, f)))
        assert np.max(np.abs(err_db)) < 0.3, (name, np.max(np.abs(err_db)))
        # The pre-warped corners are exact: the high pass at f1, the low pass at f2.
        for i, fc in ((0, ANNEX_A[name][0]), (1, ANNEX_A[name][1])):
            b, a, _, _ = analog_sections(name)[i]
            want = np.polyval(b, 2j * np.pi * fc) / np.polyval(a, 2j * np.pi * fc)
            got = signal.sosfreqz(bilinear_sos(name, h)[i:i + 1], worN=[fc], fs=1 / h)[1][0]
            assert abs(abs(got) - abs(want)) < 1e-9, (name, i, got, want)


def test_road_statistics_are_iso_8608s(optimiser, fmus, tmp_path):
    """The optimiser's road, driven for 60 s, against ISO 8608's PSD Gd(n) = Gd(n0) (n/n0)^-2
    over 0.011-2.83 cycles/m: the rms velocity and acceleration of the floor, over seeds,
    against their closed forms sqrt(Gd(n0) n0^2 (2 pi V)^2 (N_HI - N_LO)) and
    sqrt(Gd(n0) n0^2 (2 pi V)^4 (N_HI^3 - N_LO^3) / 3); and the realisation's harmonics carry
    exactly the band's variance. Over L = 1.2 km of road the sample variance of a Gaussian
    profile with this band scatters by about 1/sqrt(2.83 L) = 1.7 % (0.9 % in rms), so each
    seed's rms must be within 3 % and the variance averaged over the seeds within 2.5 %."""
    gd0, speed, n0, lo, hi = 256e-6, 20.0, 0.1, 0.011, 2.83
    sv = math.sqrt(gd0 * n0 ** 2 * (2 * np.pi * speed) ** 2 * (hi - lo))
    sa = math.sqrt(gd0 * n0 ** 2 * (2 * np.pi * speed) ** 4 * (hi ** 3 - lo ** 3) / 3)
    p = random_parameters(np.random.default_rng(SEED))
    rv, ra = [], []
    for seed in (1, 2, 3):
        out = tmp_path / f"seed{seed}"
        r = evaluate(optimiser, fmus["foh"], f"road:class=C,speed={speed},seed={seed}", p,
                     "rms(exc.v) + rms(exc.a)", 60.0, 0.005, out)
        m = {x["name"]: x["value"] for x in r["designs"][0]["metrics"]}
        rv.append(m["rms(exc.v)"] / sv)
        ra.append(m["rms(exc.a)"] / sa)
        _, amp, _ = road_harmonics(gd0, seed)
        assert abs(np.sum(amp ** 2 / 2) - gd0 * n0 ** 2 * (1 / lo - 1 / hi)) < 1e-12 * gd0
    print(f"\nrms velocity / ISO 8608: {rv}; rms acceleration / ISO 8608: {ra}")
    for ratio in rv + ra:
        assert abs(ratio - 1) < 0.03, (rv, ra)
    for ratios in (rv, ra):
        assert abs(np.mean(np.square(ratios)) - 1) < 0.025, (rv, ra)


# ---- the paper's studies, as the optimiser runs them by default ----

TABLE_1 = dict(m_se=15.0, m1=5.55, m2=6.94, m3=33.33, m4=1.389, m5=0.4629, m6=6.02, m7=27.7,
               k1=53640.0, k2=53640.0, k3=8941.0, k4=8941.0, k5=8941.0, k6=8941.0, k7=53640.0,
               k8=25500.0, c1=3651.0, c2=3651.0, c3=298.0, c4=298.0, c5=298.0, c6=298.0,
               c7=3651.0, c8=378.0)


def paper_objective(k_se, c_se, floor, h=1e-3):
    """The paper's objective 1.5 peak|a1| + peak|ssws| + 1.1 peak|a_se| over 0-5 s, and every
    output's peak, for Table 1's body on the seat (k_se, c_se), first-order hold."""
    p = dict(TABLE_1, k_se=k_se, c_se=c_se)
    y = simulate(p, np.column_stack(floor[:2]), h, "foh")
    peaks = {name: np.max(np.abs(v)) for name, v in y.items()}
    return 1.5 * peaks["a1"] + peaks["ssws"] + 1.1 * peaks["a_se"], peaks


def table(md, heading):
    """The rows of the Markdown table under `heading`, as lists of cells."""
    lines = md.split(heading, 1)[1].splitlines()
    rows = [l for l in lines[next(i for i, l in enumerate(lines) if l.startswith("|")):]]
    rows = rows[:next((i for i, l in enumerate(rows) if not l.startswith("|")), len(rows))]
    return [[c.strip().strip("`") for c in r.strip("|").split("|")] for r in rows[2:]]


def printed(cell, value):
    """A number printed in the report equals `value` to the digits printed."""
    text = cell.replace(" %", "")
    digits = len(text.split(".")[1]) if "." in text else 0
    return abs(float(text) - value) <= 0.5 * 10 ** -digits * (1 + 1e-9)


def test_the_paper_studies_and_their_report_against_the_reference(optimiser, tmp_path):
    """The default run (the paper's two studies, its GA settings, seed 1): the objective and
    metrics of the passive seat, the optimum found and the paper's optimum, and every output's
    peak, as the JSON gives them, within 1e-10 of the reference; the report's tables (this
    run's and docs/report/report.md) to the digits they print. Then facts no run of the
    optimiser's own code can supply: on the reference, the optimum scores no worse than a
    grid over the bounds and than its neighbours, and better than the paper's optimum."""
    out = tmp_path / "results"
    run = subprocess.run([optimiser, "--fmu", str(FMU), "--out", str(out), "--threads", "2",
                          "--report-grid", "3"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    t = np.arange(5001) * 1e-3
    floors = {"sine": sine(t), "step": step(t, rise=0.005)}
    reports = {"this run": (out / "report" / "report.md").read_text(),
               "docs": (ROOT / "docs" / "report" / "report.md").read_text()}
    for i, name in enumerate(["sine", "step"]):
        r = json.loads((out / f"{name}.json").read_text())
        floor = floors[name]
        ref = {}
        for which in ["passive", "optimum", "reference"]:
            point = r[which]
            k, c = (q["value"] for q in point["params"])
            obj, peaks = paper_objective(k, c, floor)
            ref[which] = (k, c, obj, peaks)
            m = {x["name"]: x["value"] for x in point["metrics"]}
            for o in ["a1", "ssws", "a_se"]:
                assert abs(m[f"peak({o})"] - peaks[o]) <= 1e-10 * peaks[o], (name, which, o)
            assert abs(point["objective"] - obj) <= 1e-10 * obj, (name, which, point["objective"], obj)
        assert (ref["passive"][0], ref["passive"][1]) == (19600.0, 2156.0)
        for p in r["peaks"]:
            for which in ["passive", "optimum"]:
                want = ref[which][3][p["output"]]
                assert abs(p[which] - want) <= 1e-10 * want, (name, p, which, want)
        for where, md in reports.items():
            part = md.split("## Study `")[i + 1]
            assert part.startswith(f"{name}`")
            rows = table(part, "### Peak responses")
            assert len(rows) == 16
            for row in rows:
                assert printed(row[2], ref["passive"][3][row[0]]), (where, name, row)
                assert printed(row[3], ref["optimum"][3][row[0]]), (where, name, row)
            (objective_row,) = [row for row in table(part, "### Seat settings") if row[0].startswith("objective")]
            for cell, which in zip(objective_row[1:4], ["passive", "optimum", "reference"]):
                assert printed(cell, ref[which][2]), (where, name, objective_row)
        # Facts: the optimum against the reference's own scan of the bounds and its neighbours.
        k, c, best, _ = ref["optimum"]
        grid = [(kk, cc) for kk in np.linspace(5000, 300000, 5) for cc in np.linspace(50, 1000, 5)]
        near = [(min(max(k + dk, 5000), 300000), min(max(c + dc, 50), 1000))
                for dk, dc in [(1475, 0), (-1475, 0), (0, 4.75), (0, -4.75)]]
        for kk, cc in grid + near:
            if (kk, cc) != (k, c):
                assert paper_objective(kk, cc, floor)[0] >= best, (name, kk, cc, best)
        assert best < ref["reference"][2], (name, best, ref["reference"][2])
        print(f"\n{name}: optimum ({k}, {c}) scores {best:.6f} on the reference; the paper's "
              f"{ref['reference'][2]:.6f}, the passive seat {ref['passive'][2]:.6f}")
