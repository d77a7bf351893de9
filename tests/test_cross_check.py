"""The FMI Cross-Check package (scripts/cross_check.py) checked as the Modelica Association's
cross-check checks it: FMPy's fmpy.cross_check.validate_vendor_repo validates every test FMU
and its files; `python -m fmpy.cross_check --simulate`, FMPy as the importing tool, simulates
the linux64 packages and compares them with the references; its Co-Simulation results,
written in the results layout, validate with every model passed, Model Exchange too (its
experiments are 1000 steps long, so that FMPy, which sets inputs only at its output points,
sets them at every sample of _in.csv). The references are the exact solution
(tests/test_fmpy.py, tests/test_system.py), so the FMU's result is also held to 1e-9 of each
signal's peak, far inside the cross-check's band, and a wrong reference is caught."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_repo, validate_test_fmu
from fmpy.util import read_ref_opt_file

ROOT = Path(__file__).resolve().parent.parent
FMUS = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    if not (FMUS / "seat.fmu").exists():
        pytest.fail(f"{FMUS / 'seat.fmu'} does not exist: build it with scripts/build-fmu.sh")
    out = tmp_path_factory.mktemp("xc")
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "cross_check.py"), "--fmus", str(FMUS),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    models = sorted(p.parent for p in (out / "fmus").glob("*/*/*/seat-fmu/*/*/*.fmu"))
    return out, models


def parts(d):
    """(fmi version, cs|me, platform, model) of a model folder."""
    p = d.parts
    return p[-6], p[-5], p[-4], p[-1]


def simulate(d, exact=False):
    """What fmpy.cross_check's --simulate does for one model (its __main__.simulate: FMPy then
    picks its own output interval, 8 ms here, which is its Co-Simulation step); with `exact`
    every communication step of _ref.opt, as the reference is computed."""
    model = d.name
    opts = read_ref_opt_file(str(d / f"{model}_ref.opt"))
    ref = read_csv(str(d / f"{model}_ref.csv"))
    res = fmpy.simulate_fmu(str(d / f"{model}.fmu"), validate=False, step_size=opts["StepSize"],
                            stop_time=opts["StopTime"], input=read_csv(str(d / f"{model}_in.csv")),
                            output=list(ref.dtype.names[1:]),
                            fmi_type="CoSimulation" if parts(d)[1] == "cs" else "ModelExchange",
                            **({"output_interval": opts["StepSize"]} if exact else {}))
    return opts, ref, res


def test_the_package_has_every_archive_in_the_cross_check_layout(package):
    out, models = package
    got = {parts(d) for d in models}
    # Today's archives: FMI 2.0 Co-Simulation of both models on every platform built.
    for model in ("seat", "vehicle"):
        assert ("2.0", "cs", "linux64", model) in got
    for d in models:
        model = d.name
        assert {f.name for f in d.iterdir()} == {f"{model}.fmu", f"{model}_in.csv", f"{model}_ref.csv",
                                                 f"{model}_ref.opt", "ReadMe.txt"}, d
        readme = (d / "ReadMe.txt").read_text()
        assert "scripts/cross_check.py" in readme and "exact solution" in readme


def test_fmpy_validates_every_test_fmu(package):
    _, models = package
    for d in models:
        assert validate_test_fmu(str(d)) == [], d


def test_fmpy_cross_check_simulates_the_linux64_packages_and_every_model_passes(package, tmp_path):
    """`python -m fmpy.cross_check --simulate` (FMI 1.0 and 2.0 only, as FMPy 0.3.32 has it):
    its report rates every linux64 model: simulated, 100 % of the samples inside the band."""
    out, models = package
    report = tmp_path / "report.html"
    r = subprocess.run([sys.executable, "-m", "fmpy.cross_check", "--fmus_dir", str(out / "fmus"),
                        "--include", "linux64", "--report", str(report), "--simulate"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = re.findall(r"<tr><td>([^<]*)</td>(.*?)</tr>", report.read_text(), re.S)
    expected = {str(d) for d in models if parts(d)[2] == "linux64" and parts(d)[0] == "2.0"}
    assert {row for row, _ in rows} == expected
    for row, cells in rows:
        # The model description and the options valid, the documentation there.
        assert cells.count('label-success">valid<') == 2, f"{row}: {cells}"
        assert 'label-success">available<' in cells, f"{row}: {cells}"
        assert re.search(r'label-success">[0-9.]+ s<', cells), f"{row}: not simulated: {cells}"
        assert 'label-success">100 %<' in cells, f"{row}: not passed: {cells}"


def test_the_results_validate_with_every_model_passed_and_the_fmu_is_the_exact_solution(package, tmp_path):
    """Every linux64 model (FMI 3.0 too, which fmpy.cross_check's loop skips) simulated by FMPy
    as the cross-check does, its result written in the results layout with `passed`, and the
    whole repository validated by validate_repo: no problem."""
    out, models = package
    repo = tmp_path / "repo"
    shutil.copytree(out / "fmus", repo / "fmus")
    passed = 0
    for d in [m for m in models if parts(m)[2] == "linux64"]:
        ver, kind, platform, model = parts(d)
        opts, ref, res = simulate(d)
        problem = validate_result(res, ref, opts["StartTime"], opts["StopTime"])
        assert problem is None, f"{d}: {problem}"
        if kind == "me":
            # FMPy holds the inputs between its communication points (every 1 ms sample here),
            # the reference has them linear: the difference is one sample's change, 1-4 % of
            # each peak (4 % for ssws, the smallest; FMPy's CVODE tolerance, 1e-5 by default,
            # adds nothing visible). With 5 s, FMPy would sample every 8 ms: 5-13 % off, and
            # a_se outside the band.
            for n in ref.dtype.names[1:]:
                peak = np.abs(ref[n]).max()
                err = np.abs(res[n] - np.interp(res["time"], ref["time"], ref[n])).max()
                assert err <= 0.06 * peak, f"{d}: {n}: {err:.3e} of peak {peak:.3e}"
        # Co-Simulation is the exact solution at every 1 ms step, far inside the band.
        if kind == "cs":
            _, _, exact = simulate(d, exact=True)
            for n in ref.dtype.names[1:]:
                peak = np.abs(ref[n]).max()
                # The result's times are communication points, where the reference has samples.
                err = np.abs(exact[n] - np.interp(exact["time"], ref["time"], ref[n])).max()
                assert err <= 1e-9 * peak, f"{d}: {n}: {err:.3e} of peak {peak:.3e}"
        rd = (repo / "results" / ver / kind / platform / "FMPy" / fmpy.__version__ / "seat-fmu"
              / d.parts[-2] / model)
        rd.mkdir(parents=True)
        (rd / "passed").write_text("")
        (rd / "ReadMe.txt").write_text(f"FMPy {fmpy.__version__}: fmpy.simulate_fmu as fmpy.cross_check does\n")
        header = ",".join(f'"{n}"' for n in res.dtype.names)
        np.savetxt(rd / f"{model}_out.csv", res, delimiter=",", header=header, comments="", fmt="%.12g")
        passed += 1
    fmu_count, result_count, problems = validate_repo(str(repo))
    assert problems == []
    cs = [m for m in models if parts(m)[1] == "cs" and parts(m)[2] == "linux64"]
    linux = [m for m in models if parts(m)[2] == "linux64"]
    assert (fmu_count, result_count) == (len(models), passed) and passed == len(linux) > len(cs)

    # The check can fail, though its band is wide (10 % of the range, and the extremes over
    # 21 of 1000 samples, a tenth of a second: a 30 % error of these oscillations passes it,
    # which is why the FMU is also held to the exact solution above): twice the reference.
    d = next(m for m in models if parts(m)[:3] == ("2.0", "cs", "linux64"))
    opts, ref, res = simulate(d)
    for n in ref.dtype.names[1:]:
        ref[n] *= 2.0
    assert validate_result(res, ref, opts["StartTime"], opts["StopTime"]) is not None
