#!/usr/bin/env python3
"""Renders vehicle.fmu's documentation/index.html from modelDescription/vehicle/modelDescription.xml
(variables, units, ranges, capabilities, log categories, start values) and the prose in
modelDescription/vehicle/documentation.in.html. `markdown`: the variable table of docs/systems.md.

Usage: scripts/describe_vehicle.py [html|markdown] [--xml FILE]   (standard library only)"""
import html
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import describe  # noqa: E402  (the seat's renderer: its tables are model-neutral)

ROOT = Path(__file__).resolve().parent.parent
XML = ROOT / "modelDescription" / "vehicle" / "modelDescription.xml"
TEMPLATE = ROOT / "modelDescription" / "vehicle" / "documentation.in.html"
CLASSES = "A 16, B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144"
BINS = 512


def page(root):
    cs = root.find("CoSimulation")
    var = {v["name"]: v for v in describe.variables(root)}
    defaults = ", ".join(f"<code>{n}</code> = {html.escape(var[n]['start'])} {html.escape(var[n]['unit'])}"
                         for n in ("m_s", "m_u", "k_s", "c_s", "k_t", "c_t") if n in var)
    fill = {
        "model_name": html.escape(root.get("modelName", "")),
        "model_identifier": html.escape(cs.get("modelIdentifier", "")),
        "description": html.escape(root.get("description", "").rstrip(". ")),
        "guid": html.escape(root.get("guid", "")),
        "version": html.escape(root.get("version", "")),
        "fmi_version": html.escape(root.get("fmiVersion", "")),
        "f_static": html.escape(var["F_static"]["start"]) if "F_static" in var else "?",
        "classes": CLASSES,
        "bins": str(BINS),
        "defaults": defaults,
        "parameter_ranges": describe.parameter_ranges(root),
        "variables": describe.variable_table(root),
        "units": describe.unit_table(root),
        "capabilities": describe.capabilities(root),
        "log_categories": describe.log_categories(root),
        "default_experiment": describe.default_experiment(root),
    }
    text = TEMPLATE.read_text(encoding="utf-8")
    text = re.sub(r"<!--.*?-->\n?", "", text, count=1, flags=re.S)
    unknown = sorted(set(re.findall(r"\{\{(\w+)\}\}", text)) - set(fill))
    if unknown:
        raise SystemExit(f"{TEMPLATE}: unknown placeholders {unknown}")
    return re.sub(r"\{\{(\w+)\}\}", lambda m: fill[m.group(1)], text)


def markdown(root):
    cols = describe.MD_COLUMNS
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in describe.variables(root):
        out.append("| " + " | ".join(f"`{r[c]}`" if c == "name" else r[c] for c in cols) + " |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--xml" in args:
        i = args.index("--xml")
        XML = Path(args[i + 1])
        del args[i:i + 2]
    what = args[0] if args else "html"
    root = ET.parse(XML).getroot()
    makers = {"html": page, "markdown": markdown}
    if what not in makers:
        raise SystemExit(f"describe_vehicle.py: unknown output \"{what}\": expected html or markdown")
    sys.stdout.write(makers[what](root))
