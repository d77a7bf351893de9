#!/usr/bin/env python3
"""Helpers of scripts/system-study.sh (standard library only).

  system_study.py floor HISTORIES_CSV FLOOR_CSV   the passive design's vehicle.x_floor,
      v_floor and a_floor from an optimiser histories file as a floor table (time, x_b, v_b,
      a_b) for --excitation csv:FLOOR_CSV
  system_study.py optimum RESULT_JSON PREFIX      the optimum as NAME=VALUE,... for
      --reference, each name with PREFIX (e.g. seat.) added or removed
  system_study.py summary DIR                     the table of both studies, on stdout and in
      DIR/summary.md"""
import csv
import json
import sys
from pathlib import Path


def floor(hist, out):
    with open(hist, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    col = {h.split(" [")[0]: i for i, h in enumerate(head)}
    want = [("x_b", "vehicle.x_floor passive"), ("v_b", "vehicle.v_floor passive"),
            ("a_b", "vehicle.a_floor passive")]
    missing = [c for _, c in want if c not in col]
    if missing:
        raise SystemExit(f"{hist}: no column {', '.join(missing)}")
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + [n for n, _ in want])
        for r in rows[1:]:
            w.writerow([r[0]] + [r[col[c]] for _, c in want])


def optimum(result, prefix):
    params = json.loads(Path(result).read_text())["optimum"]["params"]
    names = [p["name"][len(prefix):] if p["name"].startswith(prefix) else prefix + p["name"]
             for p in params]
    print(",".join(f"{n}={p['value']!r}" for n, p in zip(names, params)))


def metric(point, name):
    return next(m["value"] for m in point["metrics"] if m["name"].replace("seat.", "") == name)


def summary(d):
    d = Path(d)
    coupled = json.loads((d / "coupled" / "none.json").read_text())
    oneway = json.loads((d / "one-way" / "floor.json").read_text())
    rms, ssws = "rms(wk(a1))", "peak(ssws)"
    designs = [("passive seat", coupled["passive"], oneway["passive"]),
               ("optimised in the vehicle", coupled["optimum"], oneway["reference"]),
               ("optimised on the imposed floor", coupled["reference"], oneway["optimum"])]
    lines = ["| design | k_se (N/m) | c_se (N·s/m) | in the vehicle: rms(wk(a1)) (m/s²) | peak(ssws) (m) "
             "| on the imposed floor: rms(wk(a1)) (m/s²) | peak(ssws) (m) |",
             "|---|---|---|---|---|---|---|"]
    for label, c, o in designs:
        k, cs = (p["value"] for p in c["params"])
        lines.append(f"| {label} | {k:.1f} | {cs:.2f} | {metric(c, rms):.5f} | {metric(c, ssws):.5f} "
                     f"| {metric(o, rms):.5f} | {metric(o, ssws):.5f} |")
    cp, co, cr = (metric(p, rms) for p in (coupled["passive"], coupled["optimum"], coupled["reference"]))
    lines += ["",
              f"In the vehicle the seat optimised there lowers rms(wk(a1)) by {100 * (1 - co / cp):.2f} % "
              f"from the passive seat; the seat optimised on the imposed floor, put in the vehicle, "
              f"by {100 * (1 - cr / cp):.2f} % ({100 * (cr / co - 1):+.2f} % against the coupled optimum).",
              f"Times: coupled study {coupled['time']:.1f} s ({coupled['simulations']} system "
              f"simulations on {coupled['threads']} threads), one-way study {oneway['time']:.1f} s "
              f"({oneway['simulations']} simulations)."]
    text = "\n".join(lines)
    print(text)
    (d / "summary.md").write_text(text + "\n")


if __name__ == "__main__":
    cmd, *args = sys.argv[1:] or ["help"]
    if cmd == "floor" and len(args) == 2:
        floor(*args)
    elif cmd == "optimum" and len(args) == 2:
        optimum(*args)
    elif cmd == "summary" and len(args) == 1:
        summary(*args)
    else:
        raise SystemExit(__doc__)
