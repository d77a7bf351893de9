"""seat.fmu on every platform it ships for: binaries/linux64 needs nothing newer than glibc 2.17,
binaries/win64 needs only DLLs that come with Windows, and both give the same numbers. A small C
master (master.c) is compiled natively and, with mingw-w64, for Windows; it drives the linux64
binary here and the win64 one under Wine through the same FMI 2.0 calls on the same floor, and
the two results are compared value by value (and the Linux one with the independent reference
implementation of test_fmpy.py)."""
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
FMU = Path(os.environ.get("SEAT_FMU", ROOT / "target" / "fmu" / "seat.fmu"))
WINE_PREFIX = ROOT / "target" / "wine"  # kept between runs: making a prefix takes ~15 s
sys.path.insert(0, str(HERE.parent))
from test_fmpy import P, reference, sine_floor  # noqa: E402

GLIBC_MAX = (2, 17)
# What every Windows (8 or newer) has: the base system DLLs and the API sets.
WINDOWS_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "advapi32.dll", "userenv.dll",
                "ws2_32.dll", "bcrypt.dll", "bcryptprimitives.dll", "user32.dll", "shell32.dll",
                "ole32.dll", "secur32.dll"}
H, STOP = 1e-3, 5.0


def tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is not installed: run scripts/setup.sh --tests")
    return path


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    if not FMU.exists():
        pytest.fail(f"{FMU} does not exist: build it with scripts/build-fmu.sh")
    d = tmp_path_factory.mktemp("seat-fmu")
    with zipfile.ZipFile(FMU) as z:
        z.extractall(d)
    for platform, name in [("linux64", "seat.so"), ("win64", "seat.dll")]:
        if not (d / "binaries" / platform / name).is_file():
            pytest.fail(f"{FMU} lacks binaries/{platform}/{name}: build it with "
                        "scripts/build-fmu.sh (FMU_PLATFORMS unset)")
    return d


def test_linux64_needs_glibc_2_17_or_older(fmu_dir):
    so = fmu_dir / "binaries" / "linux64" / "seat.so"
    dump = subprocess.run([tool("objdump"), "-p", so], check=True, capture_output=True,
                          text=True).stdout
    # The version references (.gnu.version_r) are every symbol version the loader must find.
    refs = dump.split("Version References:", 1)[1]
    versions = {tuple(int(n) for n in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", refs)}
    assert versions, f"no GLIBC version reference found in {so}:\n{dump}"
    print(f"\nlinux64/seat.so needs glibc {'.'.join(map(str, max(versions)))} "
          f"(versions referenced: {', '.join('.'.join(map(str, v)) for v in sorted(versions))})")
    assert max(versions) <= GLIBC_MAX, f"seat.so needs GLIBC_{max(versions)}, newer than 2.17"
    needed = set(re.findall(r"NEEDED\s+(\S+)", dump))
    glibc_libs = {"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1",
                  "ld-linux-x86-64.so.2"}
    assert needed and needed <= glibc_libs, f"seat.so needs more than glibc: {needed - glibc_libs}"


def win64_imports(dll):
    dump = subprocess.run([tool("x86_64-w64-mingw32-objdump"), "-p", dll], check=True,
                          capture_output=True, text=True).stdout
    return {name.lower() for name in re.findall(r"DLL Name: (\S+)", dump)}, dump


def test_win64_imports_only_system_dlls(fmu_dir):
    imports, dump = win64_imports(fmu_dir / "binaries" / "win64" / "seat.dll")
    print(f"\nwin64/seat.dll imports {', '.join(sorted(imports))}")
    assert "kernel32.dll" in imports, f"no import table read:\n{dump[:2000]}"
    foreign = {d for d in imports if d not in WINDOWS_DLLS and not d.startswith("api-ms-win-")}
    assert not foreign, f"seat.dll needs DLLs that Windows does not ship: {sorted(foreign)}"


def exported_fmi2(*objdump):
    dump = subprocess.run(objdump, check=True, capture_output=True, text=True).stdout
    return set(re.findall(r"\b(fmi2[A-Za-z]+)\b", dump))


def test_both_binaries_export_the_same_fmi2_functions(fmu_dir):
    # The dynamic symbol table of the .so, the export table of the DLL.
    linux = exported_fmi2(tool("objdump"), "-T", fmu_dir / "binaries" / "linux64" / "seat.so")
    win = exported_fmi2(tool("x86_64-w64-mingw32-objdump"), "-p",
                        fmu_dir / "binaries" / "win64" / "seat.dll")
    assert len(linux) >= 30, sorted(linux)  # FMI 2.0 Co-Simulation has 36 functions
    assert linux == win, f"only linux64: {sorted(linux - win)}; only win64: {sorted(win - linux)}"


@pytest.fixture(scope="module")
def masters(tmp_path_factory):
    """The master compiled for Linux and for Windows, with the Wine-only ProcessPrng stand-in
    beside the Windows one."""
    d = tmp_path_factory.mktemp("master")
    flags = ["-O2", "-std=c99", "-Wall", "-Wextra", "-Werror", "-I", HERE.parent / "include"]
    subprocess.run([tool("gcc"), *flags, "-o", d / "master", HERE / "master.c", "-ldl"], check=True)
    cross = tool("x86_64-w64-mingw32-gcc")
    subprocess.run([cross, *flags, "-static", "-o", d / "master.exe", HERE / "master.c"],
                   check=True)
    subprocess.run([cross, "-O2", "-Wall", "-shared", "-o", d / "bcryptprimitives.dll",
                    HERE / "processprng.c", "-ladvapi32"], check=True)
    return d


def windows_path(p):
    return "Z:" + str(p).replace("/", "\\")  # Wine maps drive Z: to /


def windows_uri(p):
    return "file:///Z:" + str(p)


@pytest.fixture(scope="module")
def case(fmu_dir, tmp_path_factory):
    """The paper's sine floor for 5 s at 1 ms, and a seat with random k_se, c_se."""
    rng = np.random.default_rng(20261215)
    params = {"k_se": float(rng.uniform(5000.0, 300000.0)),
              "c_se": float(rng.uniform(50.0, 1000.0))}
    t = np.round(np.arange(0.0, STOP + H / 2, H), 12)
    xb, vb = sine_floor(t)
    floor = tmp_path_factory.mktemp("floor") / "floor.txt"
    rows = zip(t.tolist(), xb.tolist(), vb.tolist())  # Python floats: repr round-trips
    floor.write_text("".join(f"{a!r} {b!r} {c!r}\n" for a, b, c in rows))
    md = read_model_description(str(fmu_dir))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    options = []
    for name, value in params.items():
        options += ["-p", f"{vr[name]}={value!r}"]
    for name in ["x_b", "v_b"]:
        options += ["-i", str(vr[name])]
    for name in outputs:
        options += ["-o", str(vr[name])]
    return dict(params=params, t=t, xb=xb, vb=vb, floor=floor, guid=md.guid, options=options,
                outputs=outputs, vr=vr)


def parse(stdout, case, platform):
    """The master's table, checked to be the floor it was given and the parameters set."""
    read = dict(re.findall(r"^# parameter (\d+) = (\S+)$", stdout, re.M))
    for name, value in case["params"].items():
        assert float(read[str(case["vr"][name])]) == value, f"{platform}: {name} reads back {read}"
    table = np.loadtxt(stdout.splitlines(), comments="#")
    assert table.shape == (len(case["t"]), 3 + len(case["outputs"])), f"{platform}: {table.shape}"
    # Same input bits on both platforms, so that any difference is the FMU's.
    assert np.array_equal(table[:, 0], case["t"]), f"{platform}: times differ from the floor's"
    held = np.r_[0, np.arange(len(case["t"]) - 1)]  # after the step to t_k+1, u_k is in force
    assert np.array_equal(table[:, 1], case["xb"][held]), f"{platform}: x_b is not the floor's"
    assert np.array_equal(table[:, 2], case["vb"][held]), f"{platform}: v_b is not the floor's"
    return {name: table[:, 3 + i] for i, name in enumerate(case["outputs"])}


def run(cmd, env=None, cwd=None):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd, timeout=300)
    assert r.returncode == 0, f"{Path(cmd[0]).name} exited with {r.returncode}:\n{r.stderr}"
    return r.stdout


@pytest.fixture(scope="module")
def linux64(fmu_dir, masters, case):
    lib = fmu_dir / "binaries" / "linux64" / "seat.so"
    out = run([masters / "master", lib, case["guid"], case["floor"],
               "-r", (fmu_dir / "resources").as_uri(), *case["options"]])
    return parse(out, case, "linux64")


@pytest.fixture(scope="module")
def win64(fmu_dir, masters, case):
    wine = tool("wine")
    WINE_PREFIX.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    # No debug chatter; no Mono or Gecko install prompts when the prefix is made.
    env.update(WINEPREFIX=str(WINE_PREFIX), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    dll = fmu_dir / "binaries" / "win64" / "seat.dll"
    out = run([wine, masters / "master.exe", windows_path(dll), case["guid"],
               windows_path(case["floor"]), "-r", windows_uri(fmu_dir / "resources"),
               *case["options"]], env=env, cwd=masters)
    return parse(out.replace("\r\n", "\n"), case, "win64")


FMU3 = FMU.parent / "fmi3" / FMU.name


@pytest.fixture(scope="module")
def fmu3_dir(tmp_path_factory):
    if not FMU3.exists():
        pytest.fail(f"{FMU3} does not exist: build it with scripts/build-fmu.sh")
    d = tmp_path_factory.mktemp("seat-fmu3")
    with zipfile.ZipFile(FMU3) as z:
        z.extractall(d)
    return d


def wine_env():
    WINE_PREFIX.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    env.update(WINEPREFIX=str(WINE_PREFIX), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    return env


@pytest.fixture(scope="module", params=["me2", "cs3"])
def other(request, fmu_dir, fmu3_dir, masters, case):
    """FMI 2.0 Model Exchange (the master integrating with RK4) on the FMI 2.0 archive's
    binaries, and FMI 3.0 Co-Simulation on the FMI 3.0 archive's, on both platforms."""
    mode = request.param
    so, dll = ((fmu_dir / "binaries" / "linux64" / "seat.so", fmu_dir / "binaries" / "win64" / "seat.dll")
               if mode == "me2" else
               (fmu3_dir / "binaries" / "x86_64-linux" / "seat.so",
                fmu3_dir / "binaries" / "x86_64-windows" / "seat.dll"))
    lin = run([masters / "master", so, case["guid"], case["floor"], "-m", mode, *case["options"]])
    win = run([tool("wine"), masters / "master.exe", windows_path(dll), case["guid"],
               windows_path(case["floor"]), "-m", mode, *case["options"]], env=wine_env(), cwd=masters)
    return mode, parse(lin, case, f"linux64 {mode}"), parse(win.replace("\r\n", "\n"), case, f"win64 {mode}")


def test_model_exchange_and_fmi3_under_wine_agree_with_linux64(other, linux64, case):
    mode, lin, win = other
    for name in case["outputs"]:
        a, b = lin[name], win[name]
        assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), f"{mode}: {name}"
        peak = np.max(np.abs(a))
        assert np.max(np.abs(a - b)) <= 1e-12 * peak, f"{mode}: {name}: win64 differs from linux64"
        if mode == "cs3":  # FMI 3.0 Co-Simulation is FMI 2.0's, bit for bit
            assert np.array_equal(a.view(np.uint64), linux64[name].view(np.uint64)), name
        else:  # RK4 in 10 substeps of 0.1 ms against the exact solution for held inputs
            ref = reference(dict(P, **case["params"]), case["t"], case["xb"], case["vb"], H)
            if name in ref:
                err = np.max(np.abs(a - ref[name])) / np.max(np.abs(ref[name]))
                assert err <= 1e-6, f"me2: {name} off by {err:.2e} of its peak"


def test_linux64_agrees_with_an_independent_implementation(linux64, case):
    p = dict(P, **case["params"])
    ref = reference(p, case["t"], case["xb"], case["vb"], H)
    assert set(ref) <= set(linux64) and len(ref) >= 26, sorted(set(ref) - set(linux64))
    for name in ref:
        peak = np.max(np.abs(ref[name]))
        err = np.max(np.abs(linux64[name] - ref[name]))
        assert err <= 1e-6 * peak, f"{name}: max error {err:.3e} vs peak {peak:.3e}"


def test_win64_under_wine_agrees_with_linux64(linux64, win64, case):
    assert set(win64) == set(linux64) == set(case["outputs"])
    worst, worst_name, identical = 0.0, None, 0
    for name in case["outputs"]:
        a, b = linux64[name], win64[name]
        assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), name
        identical += np.array_equal(a.view(np.uint64), b.view(np.uint64))
        peak = np.max(np.abs(a))
        rel = np.max(np.abs(a - b)) / peak if peak > 0 else np.max(np.abs(b))
        if rel >= worst:
            worst, worst_name = rel, name
        assert rel <= 1e-12, \
            f"{name}: win64 differs from linux64 by {rel:.3e} of its peak {peak:.3e}"
    n = len(case["outputs"])
    print(f"\nwin64 (Wine) against linux64, k_se = {case['params']['k_se']:.1f}, "
          f"c_se = {case['params']['c_se']:.2f}, {len(case['t'])} points: {identical} of {n} "
          f"outputs bit-identical; largest difference {worst:.3e} of the peak ({worst_name})")
