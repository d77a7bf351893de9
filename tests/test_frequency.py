"""The optimiser's frequency analyses of seat.fmu against the model's matrices in numpy.

The seat's transmissibilities a1/x_b'' and a_se/x_b'' and the apparent mass F_b/x_b'' are
computed here from the state-space matrices assembled link by link (test_optimiser_reference's
oracle, written from docs/model.md), as H(jw) = (jwI - A)^-1 B [1, jw] per unit floor
displacement, over 0.5-20 Hz. The optimiser estimates them from simulations on a random floor
(Welch's H1, `--frequency-response`); where its coherence exceeds 0.99 the magnitude must agree
within 1 %, and the exact response the optimiser computes from the FMU's Model Exchange
directional derivatives, C(jwI - A)^-1 B + D, within 1e-9; a Wk-weighted pair `wk(a1)/exc.a`
likewise, against the matrices' response times the discrete Wk filter's (scipy's `sosfreqz` of
the sections designed here from ISO 2631-1 Annex A). The passive seat's resonance
(`resonance(a1, exc.a, ...)`) must lie within the estimate's resolution of the true peak, and
`tf` on a sine floor must be the steady-state ratio. Every body parameter is set to its own
random value (seeded), so a mix-up shows.

One 200 s noise run (module fixture `noise`) gives both the frequency-response CSV and the
metrics that the resonance test reads, so the 200 s are simulated once for the module.
"""
import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from scipy import signal

from test_optimiser_reference import BODY, MASSES, bilinear_sos, model, fmus, optimiser  # noqa: F401

SEED = 20261221
PAPER = dict(m_se=15.0, m1=5.55, m2=6.94, m3=33.33, m4=1.389, m5=0.4629, m6=6.02, m7=27.7,
             k1=53640.0, k2=53640.0, k3=8941.0, k4=8941.0, k5=8941.0, k6=8941.0, k7=53640.0,
             k8=25500.0, c1=3651.0, c2=3651.0, c3=298.0, c4=298.0, c5=298.0, c6=298.0,
             c7=3651.0, c8=378.0)
PAIRS = ["a1/exc.a", "a_se/exc.a", "F_b/exc.a"]
WEIGHTED = "wk(a1)/exc.a"
H_STEP = 1e-3  # the optimiser's default communication step, s
DF = 0.1  # the noise run's resolution, Hz
RESONANCE = (f"resonance(a1, exc.a, from=0.5, to=20, df={DF}) + peak_tf(a1, exc.a, from=0.5, to=20, df={DF})"
             f" + resonance(F_b, exc.a, from=0.5, to=20, df={DF})")


def parameters(rng):
    """The paper's body, each value moved by its own random factor in 0.7-1.3, and a random
    seat inside the optimiser's bounds."""
    p = {k: float(v * rng.uniform(0.7, 1.3)) for k, v in PAPER.items()}
    p["k_se"] = float(rng.uniform(1e4, 6e4))
    p["c_se"] = float(rng.uniform(200.0, 1000.0))
    assert len(set(p.values())) == len(p)
    return p


def exact(p, f):
    """a1/a_b, a_se/a_b, F_b/a_b at f (Hz) from the matrices: with X_b = 1, a_b = -w^2."""
    A, B = model(p)
    w = 2 * np.pi * np.asarray(f, dtype=float)
    lhs = 1j * w[:, None, None] * np.eye(16) - A
    rhs = B @ np.stack([np.ones_like(w), 1j * w])  # 16 x N
    z = np.linalg.solve(lhs, rhs.T[:, :, None])[:, :, 0]
    ab = -w * w
    return {
        "a1/exc.a": -w * w * z[:, 1] / ab,
        "a_se/exc.a": -w * w * z[:, 0] / ab,
        "F_b/exc.a": (p["k_se"] + p["c_se"] * 1j * w) * (z[:, 0] - 1) / ab,
    }


def run(exe, fmu, p, tmp, excitation, objective, stop, extra=()):
    # In process: a worker process would only sample the floor again.
    cmd = [exe, "--fmu", fmu, "--excitation", excitation, "--objective", objective,
           "--stop-time", repr(stop), "--out", str(tmp), "--threads", "1", "--in-process",
           "--evaluate", f"k_se={p['k_se']!r},c_se={p['c_se']!r}", *extra]
    for name in BODY:
        if name not in ("k_se", "c_se"):
            cmd += ["--set", f"{name}={p[name]!r}"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def metrics(tmp):
    (path,) = Path(tmp).glob("*-evaluation.json")
    d = json.loads(path.read_text())["designs"][0]
    return {m["name"]: m["value"] for m in d["metrics"]}


@pytest.fixture(scope="module")
def p():
    rng = np.random.default_rng(SEED)
    print(f"seed {SEED}")
    return parameters(rng)


@pytest.fixture(scope="module")
def noise(optimiser, fmus, p, tmp_path_factory):
    """One design on 200 s of band-limited noise, windowed from 10 s: the frequency-response
    CSV (every pair of PAIRS and WEIGHTED at 0.1 Hz: segments of 10 s, 37 of them) and the
    resonance metrics, from one simulation of it."""
    tmp = tmp_path_factory.mktemp("noise")
    run(optimiser, fmus["foh"], p, tmp, "noise:f0=0.2,f1=30,rms=2,seed=5", RESONANCE, 200.0,
        ["--window", "10..", "--frequency-response", ",".join(PAIRS + [WEIGHTED]),
         "--resolution", repr(DF)])
    rows = list(csv.DictReader(open(tmp / "noise-frequency-response.csv")))
    return rows, metrics(tmp)


def curve(rows, pair):
    """The design's (not the passive one's) rows of `pair`: f, |H1|, coherence, exact H."""
    mine = [r for r in rows if r["pair"] == pair and r["design"] != "passive"]
    assert mine, (pair, {(r["pair"], r["design"]) for r in rows})
    f = np.array([float(r["frequency [Hz]"]) for r in mine])
    mag = np.array([float(r["magnitude"]) for r in mine])
    coh = np.array([float(r["coherence"]) for r in mine])
    ex = np.array([float(r["exact magnitude"]) * np.exp(1j * np.radians(float(r["exact phase [deg]"])))
                   for r in mine])
    return f, mag, coh, ex


def agrees(pair, f, mag, coh, ex, truth):
    """Where coherent, |H1| within 1 % of |truth|; the exact response within 1e-9 of truth."""
    assert np.all(np.diff(f) > 0) and abs(f[1] - f[0] - DF) < 1e-9
    band = (f >= 0.5) & (f <= 20)
    good = band & (coh > 0.99)
    assert good.sum() > 0.8 * band.sum(), f"{pair}: coherence > 0.99 at {good.sum()} of {band.sum()}"
    err = np.abs(mag[good] / np.abs(truth[good]) - 1)
    assert err.max() < 0.01, f"{pair}: {err.max():.4f} at {f[good][err.argmax()]} Hz"
    rel = np.abs(ex[band] - truth[band]) / np.abs(truth[band])
    assert rel.max() < 1e-9, f"{pair}: exact path off by {rel.max():.2e} at {f[band][rel.argmax()]} Hz"
    return good.sum()


def test_the_estimate_agrees_with_the_matrices_where_coherent(noise, p):
    # 0.1 Hz (segments of 10 s, 37 of them over 10..200 s): at 0.25 Hz the H1 estimate's
    # resolution bias near the seat's resonance reaches 1-2 % where the coherence still
    # exceeds 0.99 (docs/frequency.md).
    rows, _ = noise
    checked = 0
    for pair in PAIRS:
        f, mag, coh, ex = curve(rows, pair)
        checked += agrees(pair, f, mag, coh, ex, exact(p, f)[pair])
    assert checked > 500


def test_a_weighted_pair_is_the_response_times_the_weighting(noise, p):
    rows, _ = noise
    f, mag, coh, ex = curve(rows, WEIGHTED)
    # The discrete Wk the optimiser applies (bilinear, pre-warped per section), from Annex A.
    _, wk = signal.sosfreqz(bilinear_sos("wk", H_STEP), worN=f, fs=1 / H_STEP)
    truth = exact(p, f)["a1/exc.a"] * wk
    agrees(WEIGHTED, f, mag, coh, ex, truth)
    # And it is not the unweighted pair: Wk departs from 1 by far more than the tolerance.
    _, plain, _, _ = curve(rows, "a1/exc.a")
    assert np.abs(mag / plain - 1).max() > 0.3


def test_the_passive_resonance_lies_within_the_resolution(noise, p):
    df = DF
    _, m = noise
    f = np.linspace(0.5, 20, 39001)
    h = exact(p, f)
    for name, pair in [("a1", "a1/exc.a"), ("F_b", "F_b/exc.a")]:
        peak = f[np.abs(h[pair]).argmax()]
        got = m[f"resonance({name}, exc.a, from=0.5, to=20, df={df})"]
        assert abs(got - peak) <= df, f"{name}: {got} Hz, the matrices' peak at {peak} Hz"
    # The peak's height: Welch's H1 for a flat input PSD expects H smoothed by the Hann
    # window's |W|^2 (its resolution bias, a few % under a resonance as sharp as this seat's),
    # with a scatter of sqrt((1 - coh)/(2 M coh)) about it (~2 % at the peak, 37 segments).
    n = round(1 / (df * H_STEP))
    w = np.sin(np.pi * np.arange(n) / n) ** 2
    nu = np.arange(-1.5, 1.5001, 0.002)
    # |sum_i w_i e^(-j 2 pi nu i h)|^2 at nu = k 0.002 Hz: the window's DFT zero-padded to
    # 1/(0.002 h) points (|W(-nu)| = |W(nu)| for a real window).
    pad = round(1 / (0.002 * H_STEP))
    kernel = np.abs(np.fft.fft(w, pad)[np.round(nu / 0.002).astype(int) % pad]) ** 2
    fk = f[np.abs(h["a1/exc.a"]).argmax()]
    grid = np.arange(fk - 0.3, fk + 0.3, 0.01)
    smooth = max(abs((kernel * exact(p, g + nu)["a1/exc.a"]).sum() / kernel.sum()) for g in grid)
    top = np.abs(h["a1/exc.a"]).max()
    got = m[f"peak_tf(a1, exc.a, from=0.5, to=20, df={df})"]
    assert abs(got / smooth - 1) < 0.04, (got, smooth, top)
    assert smooth < top


def pairs_in(path):
    rows = list(csv.DictReader(open(path)))
    return rows, [pr for i, pr in enumerate(r["pair"] for r in rows) if pr not in [x["pair"] for x in rows[:i]]]


def test_a_study_file_sets_the_frequency_response_as_the_flags_do(optimiser, fmus, p, tmp_path):
    floor, stop = "noise:f0=0.5,f1=20,rms=1,seed=3", 10.0
    study = tmp_path / "fr.toml"
    study.write_text('frequency_response = ["a1/exc.a", "wk(a1)/exc.a"]\nresolution = 0.5\n')
    run(optimiser, fmus["foh"], p, tmp_path / "file", floor, "rms(a1)", stop,
        ["--window", "2..", "--study", str(study)])
    run(optimiser, fmus["foh"], p, tmp_path / "flags", floor, "rms(a1)", stop,
        ["--window", "2..", "--frequency-response", "a1/exc.a,wk(a1)/exc.a", "--resolution", "0.5"])
    got = (tmp_path / "file" / "noise-frequency-response.csv").read_text()
    assert got == (tmp_path / "flags" / "noise-frequency-response.csv").read_text()
    rows, pairs = pairs_in(tmp_path / "file" / "noise-frequency-response.csv")
    assert pairs == ["a1/exc.a", "wk(a1)/exc.a"]
    f = sorted({float(r["frequency [Hz]"]) for r in rows})
    assert abs(f[1] - f[0] - 0.5) < 1e-9
    # The flag wins over the file.
    run(optimiser, fmus["foh"], p, tmp_path / "both", floor, "rms(a1)", stop,
        ["--window", "2..", "--study", str(study), "--frequency-response", "a_se/exc.a"])
    _, pairs = pairs_in(tmp_path / "both" / "noise-frequency-response.csv")
    assert pairs == ["a_se/exc.a"]
    # A bad pair in the file is refused, naming the key.
    study.write_text('frequency_response = "wq(a1)/exc.a"\n')
    cmd = [optimiser, "--fmu", fmus["foh"], "--excitation", floor, "--objective", "rms(a1)",
           "--stop-time", "2", "--out", str(tmp_path / "bad"), "--study", str(study),
           "--evaluate", "k_se=20000,c_se=500"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "study file: frequency_response" in done.stderr and "wq(a1)" in done.stderr, done.stderr


def test_a_weighted_metric_s_pair_keeps_its_weighting(optimiser, fmus, p, tmp_path):
    # No --frequency-response: the pairs are the transfer metrics', weightings kept; the
    # residual's pair has no response to estimate and is named as left out.
    data = tmp_path / "meas.csv"
    t = np.arange(0, 10.0005, 0.01)
    data.write_text("time,a1 [m/s2]\n" + "".join(f"{float(x)!r},{float(np.sin(3 * x))!r}\n" for x in t))
    objective = "tf(wk(a1), exc.a, f=4) + tf(a1 - data.a1, exc.a, f=4)"
    done = run(optimiser, fmus["foh"], p, tmp_path, "noise:f0=0.5,f1=20,rms=1,seed=3", objective,
               10.0, ["--window", "2..", "--data", str(data)])
    assert "no frequency response of a1 - data.a1/exc.a" in done.stderr, done.stderr
    rows, pairs = pairs_in(tmp_path / "noise-frequency-response.csv")
    assert pairs == ["wk(a1)/exc.a"]
    at4 = [r for r in rows if r["design"] != "passive" and abs(float(r["frequency [Hz]"]) - 4) < 1e-9]
    assert len(at4) == 1, [r["frequency [Hz]"] for r in rows][:10]
    r = at4[0]
    # The metric's estimate is the curve's at 4 Hz; the exact one is the matrices' times Wk's.
    got = metrics(tmp_path)["tf(wk(a1), exc.a, f=4)"]
    assert abs(float(r["magnitude"]) / got - 1) < 1e-9, (r["magnitude"], got)
    _, wk = signal.sosfreqz(bilinear_sos("wk", H_STEP), worN=[4.0], fs=1 / H_STEP)
    truth = exact(p, [4.0])["a1/exc.a"][0] * wk[0]
    ex = float(r["exact magnitude"]) * np.exp(1j * np.radians(float(r["exact phase [deg]"])))
    assert abs(ex / truth - 1) < 1e-9, (ex, truth)


def test_a_sine_gives_the_steady_state_ratio(optimiser, fmus, p, tmp_path):
    # Windowed from when the start-up transient has decayed to 1e-6 of itself (the slowest
    # mode's decay rate from the matrices' eigenvalues).
    A, _ = model(p)
    t0 = float(np.ceil(14 / -np.linalg.eigvals(A).real.max()))
    objective = "tf(a1, exc.a, f=3.3) + tf(a_se, exc.a, f=3.3) + tf(F_b, exc.a, f=3.3)"
    # At a quarter of the default step: the floor's first-order hold between samples is off
    # the sine by ~(wh)^2/12, which a_se's direct feedthrough from v_b amplifies (1.6e-4 at
    # 1 ms, 16 times less here).
    run(optimiser, fmus["foh"], p, tmp_path, "sine:f=3.3,acc=1.5", objective, t0 + 12,
        ["--window", f"{t0}..", "--step", "0.00025"])
    m = metrics(tmp_path)
    h = exact(p, [3.3])
    for name, pair in [("a1", "a1/exc.a"), ("a_se", "a_se/exc.a"), ("F_b", "F_b/exc.a")]:
        got = m[f"tf({name}, exc.a, f=3.3)"]
        want = abs(h[pair][0])
        assert abs(got / want - 1) < 2e-5, f"{name}: {got} vs {want}"


def test_bad_frequency_input_is_refused_with_the_limit(optimiser, fmus, p, tmp_path):
    for excitation, objective, words in [
        ("noise:f0=0.5,f1=20,rms=1", "tf(a1, exc.a, f=700)", "Nyquist frequency 500 Hz"),
        ("noise:f0=0.5,f1=20,rms=1", "peak_tf(a1, exc.a, from=4, to=4.3)", "narrower than twice the resolution"),
        ("sweep:f0=0.5,f1=20,rate=60,acc=1", "peak_tf(a1, exc.a, from=1, to=10)", "too fast for the window"),
        ("sine:f=800,acc=1", "rms(a1)", "Nyquist frequency 500 Hz"),
    ]:
        cmd = [optimiser, "--fmu", fmus["foh"], "--excitation", excitation, "--objective", objective,
               "--stop-time", "20", "--out", str(tmp_path), "--evaluate", "k_se=20000,c_se=500"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        assert done.returncode == 2, (objective, done.stderr)
        assert words in done.stderr, (objective, done.stderr)
