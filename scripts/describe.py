#!/usr/bin/env python3
"""Renders the FMU's description from modelDescription/modelDescription.xml, the one source of
names, value references, units, start values and ranges:

- `markdown`: a compact variable table (name, unit, start, range; docs/fmu.md shows the full one);
- `markdown-full`: the same with initial, min and max, for docs/fmu.md (also checked);
- `svg`: the diagram alone (docs/model.svg; a test checks it is current);
- `html`: the FMU's documentation/index.html, one self-contained page: the prose of
  modelDescription/documentation.in.html with its `{{placeholders}}` filled in from the XML
  and from the list of spring-damper links below (the diagram, the equations of motion and
  the matrices are all drawn from that one list).

Standard library only: scripts/build-fmu.sh runs it with the system python3.
"""
import html
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
XML = ROOT / "modelDescription" / "modelDescription.xml"
TEMPLATE = ROOT / "modelDescription" / "documentation.in.html"

# Standard gravity (m/s²), the constant the FMU's static load uses.
G = 9.80665

# Degrees of freedom in the FMU's state order, with the mass parameter of each.
DOFS = [("x_se", "m_se"), ("x1", "m1"), ("x2", "m2"), ("x3", "m3"), ("x4", "m4"),
        ("x5", "m5"), ("x6", "m6"), ("x7", "m7")]
FLOOR = "x_b"

# The spring-damper links of the paper's eqs. (1)-(8): (stiffness, damping, a, b), read
# "the link acts on the difference x_a - x_b", the orientation in which the paper writes it.
# The mass a feels -k(x_a - x_b) - c(ẋ_a - ẋ_b), the mass b the opposite.
LINKS = [
    ("k_se", "c_se", "x_se", FLOOR),  # seat suspension: seat mass - floor
    ("k1", "c1", "x1", "x2"),  # head and neck - back
    ("k2", "c2", "x3", "x2"),  # upper torso - back
    ("k3", "c3", "x3", "x4"),  # upper torso - thorax
    ("k4", "c4", "x4", "x5"),  # thorax - diaphragm
    ("k5", "c5", "x5", "x6"),  # diaphragm - abdomen
    ("k6", "c6", "x6", "x7"),  # abdomen - thighs and pelvis
    ("k7", "c7", "x2", "x7"),  # back - thighs and pelvis
    ("k8", "c8", "x7", "x_se"),  # thighs and pelvis - seat mass
]

# The paper numbers its equations from the seat up the viscera: (1) seat, (2) pelvis, ..., (8) head.
PAPER_ORDER = ["x_se", "x7", "x6", "x5", "x4", "x3", "x2", "x1"]

# Where the diagram draws each body (centre x, centre y, width, height; SVG units, y down).
LAYOUT = {
    FLOOR: (300, 742, 420, 16),
    "x_se": (300, 652, 320, 40),
    "x7": (300, 540, 360, 44),
    "x6": (200, 428, 140, 40),
    "x5": (200, 328, 140, 40),
    "x4": (200, 228, 140, 40),
    "x3": (200, 118, 140, 50),
    "x2": (420, 118, 120, 44),
    "x1": (420, 30, 120, 40),
}

COLUMNS = ["name", "vr", "causality", "variability", "unit", "start", "description"]
# The compact table also gives each parameter's valid range (fmi2SetReal refuses values outside).
MD_COLUMNS = ["name", "vr", "causality", "variability", "unit", "start", "min", "max", "description"]


def tree():
    return ET.parse(XML).getroot()


def variables(root=None):
    root = tree() if root is None else root
    out = []
    for sv in root.iter("ScalarVariable"):
        real = sv.find("Real")
        real = real if real is not None else ET.Element("Real")
        out.append({
            "name": sv.get("name"),
            "vr": sv.get("valueReference"),
            "causality": sv.get("causality", "local"),
            "variability": sv.get("variability", "continuous"),
            "initial": sv.get("initial", ""),
            "unit": real.get("unit", ""),
            "start": real.get("start", ""),
            "min": real.get("min", ""),
            "max": real.get("max", ""),
            "description": sv.get("description", ""),
        })
    return out


def rows():
    return variables()


FULL_COLUMNS = ["name", "vr", "causality", "variability", "initial", "unit", "start", "min", "max",
                "description"]


def markdown_full():
    """Every attribute the page shows, for docs/fmu.md (a test checks it holds exactly this)."""
    lines = ["| " + " | ".join(FULL_COLUMNS) + " |", "|" + "---|" * len(FULL_COLUMNS)]
    for r in rows():
        lines.append("| " + " | ".join(f"`{r[c]}`" if c == "name" else r[c] for c in FULL_COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def markdown():
    lines = ["| " + " | ".join(MD_COLUMNS) + " |", "|" + "---|" * len(MD_COLUMNS)]
    for r in rows():
        lines.append("| " + " | ".join(f"`{r[c]}`" if c == "name" else r[c] for c in MD_COLUMNS) + " |")
    return "\n".join(lines) + "\n"


# ---- MathML -------------------------------------------------------------------------------

def mi(s):
    return f"<mi>{html.escape(s)}</mi>"


def sym(name, dots=0):
    """`k_se`, `x7`, `m1` as a subscripted symbol; `dots` 1 or 2 for a time derivative (the
    precomposed ẋ, ẍ: their dots read better than a stretched accent)."""
    m = re.fullmatch(r"([a-zA-Z]+?)_?([0-9]+|[a-z]+)?", name)
    base, sub = (m.group(1), m.group(2)) if m else (name, None)
    if dots:
        b = f'<mi mathvariant="normal" class="it">{"ẋ" if dots == 1 else "ẍ"}</mi>'
    else:
        b = mi(base)
    if not sub:
        return b
    if sub.isdigit():
        s = f"<mn>{sub}</mn>"
    else:
        # Labels such as se, b are upright, as in the text.
        s = f'<mi mathvariant="normal">{sub}</mi>' if len(sub) == 1 else mi(sub)
    return f"<msub>{b}{s}</msub>"


def mo(s):
    return f"<mo>{s}</mo>"


def math(body, display=True):
    d = ' display="block"' if display else ""
    return f"<math{d}>{body}</math>"


def terms(dof):
    """The right-hand side of the equation of `dof`: (sign, coefficient, a, b, derivative)."""
    out = []
    for k, c, a, b in LINKS:
        if dof in (a, b):
            sign = "-" if dof == a else "+"
            out.append((sign, k, a, b, 0))
            out.append((sign, c, a, b, 1))
    return out


def mass_of(dof):
    return dict(DOFS)[dof]


def equation_mathml(dof, number):
    lhs = sym(mass_of(dof)) + mo("\u2062") + sym(dof, 2)
    rhs = []
    for i, (sign, coef, a, b, der) in enumerate(terms(dof)):
        if i or sign == "-":
            rhs.append(mo("−" if sign == "-" else "+"))
        rhs.append(sym(coef) + mo("(") + sym(a, der) + mo("−") + sym(b, der) + mo(")"))
    body = f"<mrow>{lhs}{mo('=')}{''.join(rhs)}</mrow>"
    return (f'<div class="eq" id="eq{number}" data-dof="{dof}">{math(body)}'
            f'<span class="eqno">({number})</span></div>')


def equations():
    return "\n".join(equation_mathml(d, n + 1) for n, d in enumerate(PAPER_ORDER))


def matrix_entries(kind):
    """Symbolic K (kind 0) or C (kind 1) in the state order: lists of coefficient names."""
    names = [d for d, _ in DOFS]
    idx = {d: i for i, d in enumerate(names)}
    n = len(names)
    m = [[[] for _ in range(n)] for _ in range(n)]
    for link in LINKS:
        coef, a, b = link[kind], link[2], link[3]
        for p, q in ((a, b), (b, a)):
            if p in idx:
                m[idx[p]][idx[p]].append(("+", coef))
                if q in idx:
                    m[idx[p]][idx[q]].append(("−", coef))
    return m


def mtable(cells, cls="mat"):
    """A matrix; its brackets are CSS borders, so they stretch without a math font."""
    rows_ = "".join("<mtr>" + "".join(f"<mtd>{c}</mtd>" for c in r) + "</mtr>" for r in cells)
    return f'<mtable class="{cls}">{rows_}</mtable>'


def entry(parts):
    if not parts:
        return '<mn class="zero">0</mn>'
    out = []
    for i, (sign, coef) in enumerate(parts):
        if sign == "−" or i:
            out.append(mo(sign))
        out.append(sym(coef))
    return "<mrow>" + "".join(out) + "</mrow>"


def row_vector(entries):
    """[a, b, …]ᵀ on one line."""
    return (mo("[") + mo(",").join(entries) + mo("]") + "<msup><mrow></mrow><mi mathvariant=\"normal\">T</mi></msup>")


def matrices():
    names = [d for d, _ in DOFS]
    x = row_vector([sym(d) for d in names])
    M = mi("diag") + mo("(") + mo(",").join(sym(m) for _, m in DOFS) + mo(")")
    K = mtable([[entry(e) for e in r] for r in matrix_entries(0)])
    C = mtable([[entry(e) for e in r] for r in matrix_entries(1)])
    f_cells = []
    for d in names:
        parts = []
        for k, c, a, b in LINKS:
            if FLOOR in (a, b) and d in (a, b):
                sign = "" if d == a else "−"
                parts.append(mo(sign) * bool(sign) + sym(k) + mo("\u2062") + sym(FLOOR) + mo("+" if not sign else "−")
                             + sym(c) + mo("\u2062") + sym(FLOOR, 1))
        f_cells.append("<mrow>" + mo("+").join(parts) + "</mrow>" if parts else '<mn class="zero">0</mn>')
    general = math("<mrow>" + mi("M") + sym("x", 2) + mo("+") + mi("C") + sym("x", 1) + mo("+")
                   + mi("K") + mi("x") + mo("=") + mi("f") + "</mrow>")
    return "\n".join([
        general,
        math(f"<mrow>{mi('x')}{mo('=')}{x}{mo(',')}</mrow>"),
        math(f"<mrow>{mi('f')}{mo('=')}{row_vector(f_cells)}{mo(',')}<mspace width='1em'/>{mi('M')}{mo('=')}{M}{mo(',')}</mrow>"),
        math(f"<mrow>{mi('K')}{mo('=')}{K}{mo(',')}</mrow>"),
        math(f"<mrow>{mi('C')}{mo('=')}{C}{mo('.')}</mrow>"),
    ])


# ---- SVG diagram ----------------------------------------------------------------------------

def svg_text(x, y, name, size=13, anchor="middle", cls="sym"):
    """`k_se` as k with a subscript se, as SVG text."""
    m = re.fullmatch(r"([a-zA-Z]+?)_?([0-9]+|[a-z]+)?", name)
    base, sub = (m.group(1), m.group(2)) if m else (name, None)
    upright = ' font-style="normal"' if sub and not sub.isdigit() else ""
    s = (f'<tspan baseline-shift="sub" font-size="{size * 0.72:.1f}"{upright}>{sub}</tspan>' if sub else "")
    return (f'<text class="{cls}" x="{x:.1f}" y="{y:.1f}" font-size="{size}" '
            f'text-anchor="{anchor}">{html.escape(base)}{s}</text>')


def rect_of(dof):
    cx, cy, w, h = LAYOUT[dof]
    return cx - w / 2, cy - h / 2, w, h


def attachment(a, b):
    """End points of the link between bodies a and b: on facing edges, along the axis of the
    narrower body (vertical links) or the shorter one (horizontal links)."""
    ax, ay, aw, ah = LAYOUT[a]
    bx, by, bw, bh = LAYOUT[b]
    if abs(ay - by) > abs(ax - bx) or abs(ay - by) > (ah + bh) / 2:
        x = ax if aw <= bw else bx
        (lo, lh), (hi, hh) = sorted([(ay, ah), (by, bh)])
        p, q = (x, lo + lh / 2), (x, hi - hh / 2)
        return (p, q) if ay < by else (q, p)
    y = ay if ah <= bh else by
    (le, lw), (ri, rw) = sorted([(ax, aw), (bx, bw)])
    p, q = (le + lw / 2, y), (ri - rw / 2, y)
    return (p, q) if ax < bx else (q, p)


def fmt_path(points):
    return "M " + " L ".join(f"{x:.2f} {y:.2f}" for x, y in points)


def link_svg(k, c, a, b):
    """A spring (track y = -s) and a damper (track y = +s) side by side, drawn along the local
    x axis from 0 to L, then placed from the end on body a to the end on body b."""
    import math as pymath
    p, q = attachment(a, b)
    dx, dy = q[0] - p[0], q[1] - p[1]
    length = pymath.hypot(dx, dy)
    angle = pymath.degrees(pymath.atan2(dy, dx))
    s = 11.0
    coil = min(44.0, length - 20.0)
    c0 = (length - coil) / 2
    n = 8
    spring = [(0, -s), (c0, -s)]
    for i in range(n):
        spring.append((c0 + coil * (i + 0.5) / n, -s + (7 if i % 2 == 0 else -7)))
    spring += [(c0 + coil, -s), (length, -s)]
    pot = 26.0
    d0 = (length - pot) / 2
    cylinder = [(d0 + pot, s - 7), (d0, s - 7), (d0, s + 7), (d0 + pot, s + 7)]
    piston = [(d0 + pot * 0.55, s - 5), (d0 + pot * 0.55, s + 5)]
    rods = [fmt_path([(0, s), (d0, s)]), fmt_path([(d0 + pot * 0.55, s), (length, s)])]
    bars = [fmt_path([(0, -s), (0, s)]), fmt_path([(length, -s), (length, s)])]
    parts = [f'<path class="spring" d="{fmt_path(spring)}"/>',
             f'<path class="damper" d="{fmt_path(cylinder)}"/>',
             f'<path class="damper" d="{fmt_path(piston)}"/>']
    parts += [f'<path class="rod" d="{d}"/>' for d in rods + bars]
    # Label beside the damper side, upright whatever the link's direction.
    mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
    nx, ny = -dy / length, dx / length
    if ny < -0.5 or (abs(ny) <= 0.5 and nx < 0):
        nx, ny = -nx, -ny
    lx, ly = mx + nx * (s + 14), my + ny * (s + 14)
    vertical = abs(dy) > abs(dx)
    if vertical:
        # Always to the right of the link.
        lx, ly = mx + s + 14, my
    anchor = "start" if vertical else "middle"
    ly_ = ly + 4 if vertical else ly + 12
    label = (svg_text(lx, ly_ - (7 if vertical else 0), k, 12, anchor, "lbl")
             + svg_text(lx, ly_ + (8 if vertical else 14), c, 12, anchor, "lbl"))
    return (f'<g class="link" data-k="{k}" data-c="{c}" data-a="{a}" data-b="{b}">'
            f'<g transform="translate({p[0]:.2f} {p[1]:.2f}) rotate({angle:.4f})">'
            + "".join(parts) + "</g>" + label + "</g>")


def mass_svg(dof, mass, name):
    x, y, w, h = rect_of(dof)
    cx, cy = LAYOUT[dof][:2]
    # The coordinate arrow on the outer side: left of the left column, right of the right one.
    right = cx > 330
    ax = x + w + 16 if right else x - 16
    arrow = (f'<path class="coord" d="M {ax:.1f} {cy + 12:.1f} L {ax:.1f} {cy - 14:.1f}"/>'
             f'<path class="head" d="M {ax - 4:.1f} {cy - 8:.1f} L {ax:.1f} {cy - 16:.1f} '
             f'L {ax + 4:.1f} {cy - 8:.1f} Z"/>')
    coord = svg_text(ax + (6 if right else -6), cy + 4, dof, 13, "start" if right else "end", "sym")
    return (f'<g class="mass" data-dof="{dof}" data-m="{mass}">'
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{h:.1f}" rx="5"/>'
            + svg_text(cx, cy - 2 if h >= 40 else cy + 1, mass, 14, "middle", "msym")
            + f'<text class="seg" x="{cx:.1f}" y="{cy + (14 if h >= 40 else 13):.1f}" '
              f'text-anchor="middle">{html.escape(name)}</text>'
            + arrow + coord + "</g>")


def floor_svg():
    x, y, w, h = rect_of(FLOOR)
    cx, cy = LAYOUT[FLOOR][:2]
    hatch = "".join(f'<path class="hatch" d="M {x + i:.1f} {y + h:.1f} L {x + i + 12:.1f} {y:.1f}"/>'
                    for i in range(0, int(w) - 11, 14))
    ax = x - 16
    arrow = (f'<path class="coord" d="M {ax:.1f} {cy + 12:.1f} L {ax:.1f} {cy - 14:.1f}"/>'
             f'<path class="head" d="M {ax - 4:.1f} {cy - 8:.1f} L {ax:.1f} {cy - 16:.1f} '
             f'L {ax + 4:.1f} {cy - 8:.1f} Z"/>')
    return (f'<g class="ground" data-dof="{FLOOR}">'
            f'<rect x="{x:.1f}" y="{y:.1f}" width="{w:.1f}" height="{h:.1f}"/>{hatch}{arrow}'
            + svg_text(ax - 6, cy + 4, FLOOR, 13, "end", "sym")
            + f'<text class="seg" x="{x + w + 8:.1f}" y="{cy + 4:.1f}">floor (seat base)</text></g>')


def segment_names(root):
    """Body names from the mass parameters' descriptions ("mass of the back" → "back")."""
    desc = {v["name"]: v["description"] for v in variables(root)}
    out = {}
    for dof, m in DOFS:
        d = desc.get(m, m)
        out[dof] = re.sub(r"^mass of (the )?", "", d)
    return out


# The diagram carries its own style, so it reads the same inside the page and on its own.
DIAGRAM_CSS = """
  #diagram rect { fill: #dfe8f6; stroke: #2a3b5c; stroke-width: 1.4; }
  #diagram .ground rect { fill: #c9ced8; stroke: #555; }
  #diagram .hatch { stroke: #555; stroke-width: 1; }
  #diagram .spring { fill: none; stroke: #1f5fa8; stroke-width: 1.6; stroke-linejoin: round; }
  #diagram .damper { fill: none; stroke: #a8461f; stroke-width: 1.8; }
  #diagram .rod { fill: none; stroke: #333; stroke-width: 1.4; }
  #diagram .coord, #diagram .g { stroke: #2e7d32; stroke-width: 1.4; fill: none; }
  #diagram .head { fill: #2e7d32; stroke: none; }
  #diagram text { font-family: system-ui, sans-serif; fill: #1d2330; }
  #diagram .msym { font-style: italic; font-weight: 600; }
  #diagram .sym { font-style: italic; fill: #2e7d32; }
  #diagram .lbl { font-style: italic; fill: #3a4356; }
  #diagram .seg { font-size: 11px; fill: #3a4356; }
  #diagram .note { font-size: 10px; fill: #5b6478; }
"""


def diagram(root):
    names = segment_names(root)
    names = {d: ("seat" if d == "x_se" else n) for d, n in names.items()}
    names["x7"] = names["x7"]
    parts = [floor_svg()]
    parts += [link_svg(*l) for l in LINKS]
    parts += [mass_svg(d, m, names[d]) for d, m in DOFS]
    g = (f'<path class="g" d="M 560 60 L 560 120"/><path class="head" d="M 555 112 L 560 122 L 565 112 Z"/>'
         '<text class="seg" x="568" y="95">g</text>'
         '<text class="note" x="540" y="140" text-anchor="middle">(left out of</text>'
         '<text class="note" x="540" y="153" text-anchor="middle">the dynamics)</text>')
    return ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 620 770" width="620" height="770" '
            'role="img" aria-labelledby="diagram-title" id="diagram">'
            '<title id="diagram-title">Masses, springs and dampers of the seated driver on the seat '
            f'suspension</title><style>{DIAGRAM_CSS}</style>' + "".join(parts) + g + "</svg>")


# ---- tables and facts from the XML ----------------------------------------------------------

def variable_table(root):
    cols = ["name", "vr", "causality", "variability", "initial", "unit", "start", "min", "max",
            "description"]
    head = "".join(f"<th>{c}</th>" for c in cols)
    body = []
    for r in variables(root):
        cells = "".join(
            f'<td class="{c}">' + (f"<code>{html.escape(r[c])}</code>" if c == "name" else html.escape(r[c]))
            + "</td>" for c in cols)
        body.append(f'<tr id="var-{html.escape(r["name"])}">{cells}</tr>')
    return f'<table class="vars"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'


def unit_table(root):
    out = []
    for u in root.iter("Unit"):
        base = u.find("BaseUnit")
        si = " ".join(f"{k}<sup>{v}</sup>" if v != "1" else k
                      for k, v in (base.attrib.items() if base is not None else []))
        out.append(f"<tr><td><code>{html.escape(u.get('name'))}</code></td><td>{si}</td></tr>")
    return ('<table class="small"><thead><tr><th>unit</th><th>SI base units</th></tr></thead>'
            f'<tbody>{"".join(out)}</tbody></table>')


def capabilities(root):
    cs = root.find("CoSimulation")
    rows_ = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(v)}</td></tr>"
                    for k, v in (cs.attrib.items() if cs is not None else []))
    return ('<table class="small"><thead><tr><th>attribute</th><th>value</th></tr></thead>'
            f"<tbody>{rows_}</tbody></table>")


def log_categories(root):
    rows_ = "".join(
        f"<tr><td><code>{html.escape(c.get('name'))}</code></td><td>{html.escape(c.get('description', ''))}</td></tr>"
        for c in root.iter("Category"))
    return ('<table class="small"><thead><tr><th>category</th><th>what it logs</th></tr></thead>'
            f"<tbody>{rows_}</tbody></table>")


def default_experiment(root):
    d = root.find("DefaultExperiment")
    if d is None:
        return "The model description gives no default experiment."
    parts = [f"<code>{k}</code> = {html.escape(v)}" for k, v in d.attrib.items()]
    return "Default experiment (from the model description): " + ", ".join(parts) + "."


def num(v):
    return float(v) if v not in ("", None) else None


def fmt(x, digits=4):
    return f"{x:.{digits}g}"


def static_load(root):
    """The static-load section: what the model description declares about it, with the
    numbers for the start values. Written so it is true with or without those variables."""
    var = {v["name"]: v for v in variables(root)}
    masses = [num(var[m]["start"]) if m in var else None for _, m in DOFS]
    k_se = num(var["k_se"]["start"]) if "k_se" in var else None
    vref = lambda n: f'<a href="#var-{n}"><code>{n}</code></a> (value reference {var[n]["vr"]}, {var[n]["unit"] or "no unit"})'
    out = []
    if None not in masses and k_se:
        m_susp = sum(masses)
        out.append(
            f"<p>With the start values the seat suspension carries "
            f"<i>m</i><sub>susp</sub> = {fmt(m_susp, 6)} kg, presses on the floor with "
            f"<i>m</i><sub>susp</sub><i>g</i> = {m_susp * G:.1f} N, and its spring is "
            f"compressed by <i>m</i><sub>susp</sub><i>g</i>/<i>k</i><sub>se</sub> = "
            f"{fmt(m_susp * G / k_se * 1000, 4)} mm at rest.</p>")
    declared = [n for n in ("m_susp", "sag", "F_total") if n in var]
    if declared:
        items = []
        if "m_susp" in var:
            items.append(f"<li>{vref('m_susp')}: the suspended mass <i>m</i><sub>susp</sub> = "
                         "<i>m</i><sub>se</sub> + <i>m</i><sub>1</sub> + … + <i>m</i><sub>7</sub>, "
                         "calculated from the mass parameters.</li>")
        if "sag" in var:
            items.append(f"<li>{vref('sag')}: the static deflection of the seat suspension under "
                         "gravity, <i>m</i><sub>susp</sub><i>g</i>/<i>k</i><sub>se</sub>; it follows "
                         "<code>k_se</code> when that is tuned.</li>")
        if "F_total" in var:
            items.append(f"<li>{vref('F_total')}: the total force of the seat on the floor, positive up, "
                         "static weight included: <i>F</i><sub>total</sub> = <i>F</i><sub>b</sub> − "
                         "<i>m</i><sub>susp</sub><i>g</i>. At rest it is −<i>m</i><sub>susp</sub><i>g</i> "
                         "(the seat and driver press down). This is the force to apply to a vehicle "
                         "body at the seat mounting.</li>")
        out.append("<p>The FMU declares:</p><ul>" + "".join(items) + "</ul>")
    missing = [n for n in ("m_susp", "sag", "F_total") if n not in var]
    if missing:
        out.append(
            "<p>This build of the model description does not declare "
            + ", ".join(f"<code>{n}</code>" for n in missing)
            + "; a master that needs them computes them from the parameters as above: "
              "<i>m</i><sub>susp</sub> = <i>m</i><sub>se</sub> + <i>m</i><sub>1</sub> + … + "
              "<i>m</i><sub>7</sub>, sag = <i>m</i><sub>susp</sub><i>g</i>/<i>k</i><sub>se</sub>, "
              "<i>F</i><sub>total</sub> = <i>F</i><sub>b</sub> − <i>m</i><sub>susp</sub><i>g</i>.</p>")
    return "\n".join(out)


def parameter_ranges(root):
    """The declared parameter ranges, as a table."""
    ps = [v for v in variables(root) if v["causality"] in ("parameter", "calculatedParameter")]
    ranged = [v for v in ps if v["min"] or v["max"]]
    if not ranged:
        return "<p>The model description declares no parameter ranges.</p>"
    # Neighbours with the same range share a row.
    groups = []
    for v in ranged:
        key = (v["min"], v["max"], v["unit"], v["causality"], v["variability"])
        if groups and groups[-1][0] == key:
            groups[-1][1].append(v["name"])
        else:
            groups.append((key, [v["name"]]))
    cells = "".join(
        "<tr><td>" + ", ".join(f"<code>{html.escape(n)}</code>" for n in names) + "</td>"
        f"<td>{html.escape(lo or '—')}</td><td>{html.escape(hi or '—')}</td><td>{html.escape(unit)}</td>"
        f"<td>{html.escape(causality)}, {html.escape(variability)}</td></tr>"
        for (lo, hi, unit, causality, variability), names in groups)
    return ("<p>The parameter ranges the model description declares (<code>min</code>, "
            "<code>max</code>; — where it declares none). <code>fmi2SetReal</code> refuses a value "
            "outside them with <code>fmi2Error</code>, naming the parameter and the range.</p>"
            '<table class="small ranges"><thead><tr><th>parameter</th><th>min</th><th>max</th>'
            f"<th>unit</th><th>kind</th></tr></thead><tbody>{cells}</tbody></table>")


def page():
    root = tree()
    cs = root.find("CoSimulation")
    fill = {
        "model_name": html.escape(root.get("modelName", "")),
        "model_identifier": html.escape(cs.get("modelIdentifier", "") if cs is not None else ""),
        # The page adds the full stop.
        "description": html.escape(root.get("description", "").rstrip(". ")),
        "guid": html.escape(root.get("guid", "")),
        "version": html.escape(root.get("version", "")),
        "fmi_version": html.escape(root.get("fmiVersion", "")),
        "diagram": diagram(root),
        "equations": equations(),
        "matrices": matrices(),
        "static_load": static_load(root),
        "parameter_ranges": parameter_ranges(root),
        "variables": variable_table(root),
        "units": unit_table(root),
        "capabilities": capabilities(root),
        "log_categories": log_categories(root),
        "default_experiment": default_experiment(root),
        "g": f"{G}",
    }
    text = TEMPLATE.read_text(encoding="utf-8")
    # The template's note to its editors stays out of the page.
    text = re.sub(r"<!--.*?-->\n?", "", text, count=1, flags=re.S)
    unknown = sorted(set(re.findall(r"\{\{(\w+)\}\}", text)) - set(fill))
    if unknown:
        raise SystemExit(f"{TEMPLATE}: unknown placeholders {unknown}; known: {sorted(fill)}")
    return re.sub(r"\{\{(\w+)\}\}", lambda m: fill[m.group(1)], text)


if __name__ == "__main__":
    args = sys.argv[1:]
    if "--xml" in args:
        # Another model description (the tests render edited copies).
        i = args.index("--xml")
        if i + 1 >= len(args):
            raise SystemExit("describe.py: --xml needs a file")
        XML = Path(args[i + 1])
        del args[i:i + 2]
    what = args[0] if args else "markdown"
    makers = {"markdown": markdown, "markdown-full": markdown_full, "html": page, "svg": lambda: diagram(tree()) + "\n"}
    if what not in makers:
        raise SystemExit(f"describe.py: unknown output \"{what}\": expected one of {', '.join(makers)}")
    sys.stdout.write(makers[what]())
