"""report.html in a real browser (headless Debian chromium, driven over the DevTools protocol
by tests/chromium.py): a constrained two-objective study's report opens with no JavaScript
error; its front shows every row of NAME-pareto.csv; hovering a design shows that row's
parameters; the drawn histories' extremes are the JSON's peaks; a picked design's drawn
travel peaks at its peak(ssws) as the GA scored it. The screenshot is kept in
target/report-html/ (a test artifact). Takes a few seconds besides the study itself."""

import asyncio
import csv
import json
import math
import os
import subprocess
from pathlib import Path

import pytest

from chromium import CHROMIUM, Page
from test_optimiser_reference import FMU, optimiser  # noqa: F401 (a fixture)

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "report-html"


def close(a, b, rel):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.fixture(scope="module")
def study(optimiser, tmp_path_factory):  # noqa: F811
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no {CHROMIUM}: scripts/setup.sh --tests installs Debian's chromium")
    out = tmp_path_factory.mktemp("html")
    run = subprocess.run(
        [optimiser, "--fmu", str(FMU), "--excitation", "hump",
         "--objective", "rms(wk(a1))", "--objective", "peak(ssws)",
         "--constraint", "peak(ssws) <= 0.03", "--stop-time", "1.5",
         "--population", "12", "--generations", "4", "--report-grid", "4", "--seed", "3",
         "--no-progress", "--out", str(out), "--report", str(out / "report")],
        capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    last = run.stderr.strip().splitlines()[-1]
    assert last.endswith("report.html"), last
    name = next(p.name[: -len("-pareto.csv")] for p in out.glob("*-pareto.csv"))
    with open(out / f"{name}-pareto.csv") as f:
        rows = list(csv.DictReader(f))
    return out, name, rows, json.loads((out / f"{name}.json").read_text())


def test_report_html_in_chromium(study):
    out, name, rows, result = study
    html = out / "report" / "report.html"
    text = html.read_text()
    assert "<script src" not in text and "<link" not in text, "self-contained"
    assert "report.html" in (out / "report" / "report.md").read_text()

    async def check():
        async with Page(1280, 900) as p:
            await p.goto(html.as_uri())
            assert await p.eval("window.report && window.report.ready") is True
            st = "window.report.studies[0]"
            # The front: one point per row of the CSV.
            assert await p.eval(f"{st}.front.data[1][0].length") == len(rows)
            params = [q["name"] for q in result["study"]["params"]]
            o1, o2 = result["study"]["objective"], "peak(ssws)"
            assert o1 in rows[0] and o2 in rows[0], rows[0].keys()
            # Hover each design at its place, from the CSV's objectives.
            pts = [(float(r[o1]), float(r[o2])) for r in rows]
            await p.eval(f"{st}.front.root.scrollIntoView()")
            at = await p.eval(f"""(() => {{ const u = {st}.front, b = u.over.getBoundingClientRect();
                return {json.dumps(pts)}.map(([x, y]) => [b.left + u.valToPos(x, 'x'), b.top + u.valToPos(y, 'y')]); }})()""")
            hovered = 0
            for k, (x, y) in enumerate(at):
                others = [math.dist((x, y), q) for i, q in enumerate(at) if i != k]
                if others and min(others) < 2:
                    continue  # two designs on one pixel: either may answer
                await p.mouse("mouseMoved", x, y)
                tip = await p.eval(f"document.getElementById('tip-0').textContent")
                got = dict(line.split(" = ", 1) for line in tip.splitlines() if " = " in line)
                for n in params:
                    shown = float(got[n].split()[0])
                    assert close(shown, float(rows[k][n]), 1e-6), (k, n, shown, rows[k][n])
                hovered += 1
            assert hovered >= min(3, len(rows))
            # The histories: every traced output's drawn extremes are the JSON's peaks, inside the axes.
            for peak in result["peaks"]:
                assert await p.eval(f"{st}.showOutput({json.dumps(peak['output'])})")
                drawn = await p.eval(f"""(() => {{ const u = {st}.histories;
                    return {{ labels: u.series.map(s => s.label), y: [u.scales.y.min, u.scales.y.max],
                      ext: u.data.slice(1).map(d => [Math.min(...d), Math.max(...d)]) }}; }})()""")
                want = {"passive": peak["passive"], "compromise": peak["optimum"]}
                for label, (lo, hi) in zip(drawn["labels"][1:], drawn["ext"]):
                    key = "passive" if label.startswith("passive") else "compromise"
                    assert close(max(abs(lo), abs(hi)), want[key], 1e-12), (peak, label, lo, hi)
                    assert drawn["y"][0] <= lo and hi <= drawn["y"][1], (peak["output"], drawn)
            # Pick a design held with its histories: its drawn travel peaks at its peak(ssws).
            held = await p.eval(f"{st}.data.front.traced.designs")
            k = held[len(held) // 2]
            await p.eval(f"{st}.front.root.scrollIntoView()")
            x, y = at[k]
            await p.click(x, y)
            assert await p.eval(f"{st}.pickedDesign") == k
            assert await p.eval(f"{st}.showPickedOutput('ssws')")
            assert await p.eval(f"{st}.picked.series.length") >= 2
            ext = await p.eval(f"""(() => {{ const u = {st}.picked; const d = u.data[u.data.length - 1];
                return Math.max(...d.map(Math.abs)); }})()""")
            assert close(ext, float(rows[k][o2]), 1e-9), (ext, rows[k][o2])
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            await p.screenshot(ARTIFACTS / "report.png")
            await p.eval(f"document.querySelector('.charts').scrollIntoView()")
            assert p.errors == [], p.errors

    asyncio.run(check())
    assert (ARTIFACTS / "report.png").stat().st_size > 10_000
