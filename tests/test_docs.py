"""The project's own documentation: the FMU's documentation/index.html is generated from the
model description, its diagram links exactly the masses the equations couple, the page is
well-formed and self-contained, and docs/ and the README point at nothing outside the
repository.

The equations the diagram is checked against are read from docs/model.md, typed from the
paper by hand, not from scripts/describe.py's list of links."""
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
XML = ROOT / "modelDescription" / "modelDescription.xml"
DESCRIBE = ROOT / "scripts" / "describe.py"
FMU = Path(os.environ.get("SEAT_FMU", ROOT / "target" / "fmu" / "seat.fmu"))
SVG_NS = "{http://www.w3.org/2000/svg}"


def describe(what, xml=None):
    args = [sys.executable, str(DESCRIBE), what] + (["--xml", str(xml)] if xml else [])
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


@pytest.fixture(scope="module")
def page():
    return describe("html")


# ---- the page as a tree -----------------------------------------------------------------------

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr", "mspace"}


class Tree(HTMLParser):
    """A small DOM: nested (tag, attrs, children) with text; raises on a badly nested tag."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.root = {"tag": "#root", "attrs": {}, "children": []}
        self.stack = [self.root]

    def handle_starttag(self, tag, attrs):
        node = {"tag": tag, "attrs": dict(attrs), "children": []}
        self.stack[-1]["children"].append(node)
        if tag not in VOID:
            self.stack.append(node)

    def handle_startendtag(self, tag, attrs):
        self.stack[-1]["children"].append({"tag": tag, "attrs": dict(attrs), "children": []})

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        top = self.stack[-1]["tag"]
        assert top == tag, f"</{tag}> closes <{top}> (line {self.getpos()[0]})"
        self.stack.pop()

    def handle_data(self, data):
        self.stack[-1]["children"].append(data)


def parse(text):
    t = Tree()
    t.feed(text)
    t.close()
    assert len(t.stack) == 1, f"unclosed: {[n['tag'] for n in t.stack[1:]]}"
    return t.root


def walk(node):
    if isinstance(node, dict):
        yield node
        for c in node["children"]:
            yield from walk(c)


def text_of(node):
    if isinstance(node, str):
        return node
    return "".join(text_of(c) for c in node["children"])


def by_class(root, cls):
    return [n for n in walk(root) if cls in n["attrs"].get("class", "").split()]


# ---- equations from docs/model.md -----------------------------------------------------------

TERM = re.compile(r"([+-]?)([kc](?:se|\d))\(([xẋ])(se|b|\d)-([xẋ])(se|b|\d)\)")
LHS = re.compile(r"m(se|\d)ẍ(se|\d)=")


def dof(tag):
    return {"b": "x_b", "se": "x_se"}.get(tag, "x" + tag)


def coef(tag):
    return tag[0] + ("_se" if tag.endswith("se") else tag[1:])


def equation_terms(line):
    """`m_se ẍ_se = -k_se(x_se - x_b) ...` (or the page's MathML text) as
    (dof, [(sign, coefficient, derivative, a, b)]); every character must belong to a term."""
    s = (line.replace("\u2062", "").replace("−", "-").replace("_", "").replace(" ", "")
         .replace("\u00a0", ""))
    m = LHS.match(s)
    assert m, f"not an equation of motion: {line!r}"
    assert m.group(1) == m.group(2), f"mass and coordinate differ: {line!r}"
    rest, terms = s[m.end():], []
    while rest:
        t = TERM.match(rest)
        assert t, f"cannot read {rest!r} in {line!r}"
        sign = t.group(1) or "+"
        assert t.group(3) == t.group(5), f"a term mixes x and ẋ: {t.group(0)}"
        assert (t.group(2)[0] == "k") == (t.group(3) == "x"), f"stiffness on velocity or damping on displacement: {t.group(0)}"
        terms.append((sign, coef(t.group(2)), t.group(3) == "ẋ", dof(t.group(4)), dof(t.group(6))))
        rest = rest[t.end():]
    return dof(m.group(2)), terms


def model_md():
    return (ROOT / "docs" / "model.md").read_text(encoding="utf-8")


def block_after(text, heading):
    section = text.split(heading, 1)[1]
    return section.split("```text\n", 1)[1].split("```", 1)[0]


def md_equations():
    lines = [l for l in block_after(model_md(), "## Equations of motion").splitlines() if l.strip()]
    return dict(equation_terms(l) for l in lines)


def couplings(equations):
    """{(k, c, {a, b})} from the equations, checking Newton's third law on the way: each
    coefficient acts on one difference, with opposite signs on its two masses, and stiffness
    and damping of a link act on the same pair."""
    seen = {}
    for eq_dof, terms in equations.items():
        for sign, co, der, a, b in terms:
            assert eq_dof in (a, b), f"{co} in the equation of {eq_dof} acts on {a} - {b}"
            expected = "-" if eq_dof == a else "+"
            assert sign == expected, f"{co}({a} - {b}) has sign {sign} in the equation of {eq_dof}"
            seen.setdefault(co, set()).add((a, b, eq_dof))
    pairs = {}
    for co, uses in seen.items():
        diffs = {(a, b) for a, b, _ in uses}
        assert len(diffs) == 1, f"{co} acts on several differences: {diffs}"
        (a, b), = diffs
        masses = {e for _, _, e in uses}
        assert masses == {a, b} - {"x_b"}, f"{co} acts on {masses}, expected {set((a, b)) - {'x_b'}}"
        pairs[co] = frozenset((a, b))
    out = set()
    for co, pair in pairs.items():
        if co.startswith("k"):
            c = "c" + co[1:]
            assert pairs.get(c) == pair, f"{co} and {c} join different masses"
            out.add((co, c, pair))
    return out


def test_model_md_equations_are_the_papers_couplings():
    eqs = md_equations()
    assert sorted(eqs) == sorted(["x_se", "x1", "x2", "x3", "x4", "x5", "x6", "x7"])
    # Retyped from the paper's Fig. 1 and Table 1, independently of both the equations and the
    # generator: the nine spring-damper links of the model.
    expected = {
        ("k_se", "c_se", frozenset({"x_se", "x_b"})), ("k8", "c8", frozenset({"x7", "x_se"})),
        ("k6", "c6", frozenset({"x6", "x7"})), ("k7", "c7", frozenset({"x2", "x7"})),
        ("k5", "c5", frozenset({"x5", "x6"})), ("k4", "c4", frozenset({"x4", "x5"})),
        ("k3", "c3", frozenset({"x3", "x4"})), ("k2", "c2", frozenset({"x3", "x2"})),
        ("k1", "c1", frozenset({"x1", "x2"})),
    }
    assert couplings(eqs) == expected


def test_model_md_stiffness_matrix_is_its_equations():
    """The K printed in docs/model.md is the one its equations give."""
    order = ["x_se", "x1", "x2", "x3", "x4", "x5", "x6", "x7"]
    block = block_after(model_md(), "`K` in full").splitlines()[1:]
    printed = {}
    for line in block:
        name, cells = line.split("[", 1)
        entries = cells.rsplit("]", 1)[0].split()
        assert len(entries) == 8, line
        printed[name.strip()] = [frozenset(re.findall(r"[+-]?k(?:_se|\d)", e.replace("+", " +"))) if e != "0" else frozenset()
                                 for e in entries]
    derived = {d: [set() for _ in order] for d in order}
    for eq_dof, terms in md_equations().items():
        for sign, co, der, a, b in terms:
            if der:
                continue
            # The term ±k(x_a - x_b) moved to the left-hand side: K[eq, a] -= ±k, K[eq, b] += ±k.
            for var, s in ((a, "-" if sign == "+" else "+"), (b, sign)):
                if var in order:
                    derived[eq_dof][order.index(var)].add(("" if s == "+" else "-") + co)
    for d in order:
        got = [{t.lstrip("+") for t in cell} for cell in printed[d]]
        assert got == derived[d], f"row {d}: printed {got}, equations give {derived[d]}"


# ---- the generated page ---------------------------------------------------------------------

def xml_variables(path=XML):
    out = []
    for sv in ET.parse(path).getroot().iter("ScalarVariable"):
        real = sv.find("Real")
        out.append(dict(name=sv.get("name"), vr=sv.get("valueReference"), causality=sv.get("causality"),
                        variability=sv.get("variability"), unit=real.get("unit", ""),
                        start=real.get("start", ""), min=real.get("min", ""), max=real.get("max", ""),
                        description=sv.get("description", "")))
    return out


def table_rows(root):
    rows = {}
    for tr in walk(root):
        if tr["tag"] == "tr" and tr["attrs"].get("id", "").startswith("var-"):
            cells = {td["attrs"]["class"]: text_of(td).strip() for td in tr["children"]
                     if isinstance(td, dict) and td["tag"] == "td"}
            rows[tr["attrs"]["id"][4:]] = cells
    return rows


def check_variables(text, variables):
    rows = table_rows(parse(text))
    assert list(rows) == [v["name"] for v in variables], "the table is not the model description's variables in order"
    for v in variables:
        for key, value in v.items():
            assert rows[v["name"]][key] == value, f"{v['name']}.{key}: page {rows[v['name']][key]!r}, XML {value!r}"


def test_every_variable_appears_with_the_xmls_unit_start_and_range(page):
    check_variables(page, xml_variables())


def edited_xml(tmp_path, static_load):
    """A copy of the model description with other start values and ranges, with or without
    the static-load variables: the page must follow it."""
    tree = ET.parse(XML)
    root = tree.getroot()
    mv = root.find("ModelVariables")
    for sv in mv.iter("ScalarVariable"):
        real = sv.find("Real")
        if sv.get("name") == "k_se":
            real.set("start", "23456.5")
            real.set("min", "1234")
            real.set("max", "876543")
        if sv.get("name") == "m3":
            real.set("start", "41.25")
            real.set("min", "0.75")
            real.attrib.pop("max", None)  # an open upper end is shown as a dash
    present = {sv.get("name"): sv for sv in mv.iter("ScalarVariable")}
    static = ["F_total", "m_susp", "sag"]
    if not static_load:
        for name in static:
            if name in present:
                mv.remove(present[name])
    elif not all(name in present for name in static):
        for name, vr, causality, variability, initial, unit, desc in [
            ("F_total", "54", "output", "continuous", None, "N", "total force of the seat on the floor"),
            ("m_susp", "55", "calculatedParameter", "fixed", "calculated", "kg", "suspended mass"),
            ("sag", "56", "calculatedParameter", "fixed", "calculated", "m", "static deflection"),
        ]:
            sv = ET.SubElement(mv, "ScalarVariable", name=name, valueReference=vr, causality=causality,
                               variability=variability, description=desc)
            if initial:
                sv.set("initial", initial)
            ET.SubElement(sv, "Real", unit=unit)
    path = tmp_path / "modelDescription.xml"
    tree.write(path, encoding="UTF-8", xml_declaration=True)
    return path


@pytest.mark.parametrize("static_load", [False, True])
def test_page_follows_an_edited_model_description(tmp_path, static_load):
    path = edited_xml(tmp_path, static_load)
    text = describe("html", path)
    check_variables(text, xml_variables(path))
    # The suspended mass and sag quoted for the start values follow them.
    masses = {v["name"]: float(v["start"]) for v in xml_variables(path) if v["name"].startswith("m") and v["start"]}
    m_susp = sum(masses[m] for m in ["m_se", "m1", "m2", "m3", "m4", "m5", "m6", "m7"])
    assert f"{m_susp:.6g} kg" in text
    assert f"{m_susp * 9.80665 / 23456.5 * 1000:.4g} mm" in text
    section = text.split('id="static"', 1)[1].split("<h2", 1)[0]
    for name, vr in [("F_total", "54"), ("m_susp", "55"), ("sag", "56")]:
        if static_load:
            assert f"<code>{name}</code></a> (value reference {vr}" in section, name
        else:
            assert "does not declare" in section and f"<code>{name}</code>" in section
    if static_load:
        assert "does not declare" not in section
    # The declared ranges are listed.
    ranges = text.split('class="small ranges"', 1)[1].split("</table>", 1)[0]
    assert "<td><code>k_se</code></td><td>1234</td><td>876543</td>" in ranges
    assert "<td><code>m3</code></td><td>0.75</td><td>—</td>" in ranges


def test_page_is_well_formed_and_self_contained(page):
    root = parse(page)
    # The inline SVG and every MathML block parse as XML on their own.
    for tag in ("svg", "math"):
        blocks = re.findall(rf"<{tag}\b.*?</{tag}>", page, flags=re.S)
        assert blocks, f"no <{tag}>"
        for b in blocks:
            ET.fromstring(b.replace("&nbsp;", "\u00a0"))
    # HTML closes a <p> silently before a block: none may be written inside one.
    for p in walk(root):
        if p["tag"] == "p":
            inner = [n["tag"] for n in walk(p) if n is not p]
            blocks = {"p", "div", "table", "ul", "ol", "h1", "h2", "h3", "h4", "pre", "nav"} & set(inner)
            assert not blocks, f"<p> holds {blocks}: {text_of(p)[:80]!r}"
    ids = [n["attrs"]["id"] for n in walk(root) if "id" in n["attrs"]]
    assert len(ids) == len(set(ids)), "duplicate ids"
    ids = set(ids)
    for n in walk(root):
        assert n["tag"] not in ("link", "script", "img", "iframe", "object"), f"external resource <{n['tag']}>"
        for attr in ("src", "href"):
            target = n["attrs"].get(attr)
            if target is not None:
                assert target.startswith("#") and target[1:] in ids, f"{attr}={target!r} is not a link inside the page"
    assert "url(" not in page and "@import" not in page
    for pattern in FORBIDDEN:
        assert not re.search(pattern, page), f"the page mentions {pattern}, outside the repository"
    assert len(by_class(root, "eq")) == 8


def test_page_equations_are_the_papers(page):
    root = parse(page)
    eqs = {}
    for n in by_class(root, "eq"):
        maths = [c for c in n["children"] if isinstance(c, dict) and c["tag"] == "math"]
        d, terms = equation_terms(text_of(maths[0]))
        assert n["attrs"]["data-dof"] == d
        eqs[d] = terms
    assert eqs == md_equations()
    # And in the paper's order: (1) the seat, (2) the pelvis, ... (8) the head.
    numbers = [n["attrs"]["id"] for n in by_class(root, "eq")]
    order = [n["attrs"]["data-dof"] for n in by_class(root, "eq")]
    assert numbers == [f"eq{i}" for i in range(1, 9)]
    assert order == ["x_se", "x7", "x6", "x5", "x4", "x3", "x2", "x1"]


def svg_of(page):
    return ET.fromstring(re.search(r"<svg\b.*?</svg>", page, flags=re.S).group(0))


def rects(svg):
    out = {}
    for g in svg.iter(SVG_NS + "g"):
        if g.get("class") in ("mass", "ground"):
            r = g.find(SVG_NS + "rect")
            out[g.get("data-dof")] = tuple(float(r.get(k)) for k in ("x", "y", "width", "height"))
    return out


def on_edge(p, rect, tol=0.6):
    x, y, w, h = rect
    inside = x - tol <= p[0] <= x + w + tol and y - tol <= p[1] <= y + h + tol
    strictly = x + tol < p[0] < x + w - tol and y + tol < p[1] < y + h - tol
    return inside and not strictly


def test_diagram_links_are_the_equations_couplings(page):
    svg = svg_of(page)
    body = rects(svg)
    assert set(body) == {"x_b", "x_se", "x1", "x2", "x3", "x4", "x5", "x6", "x7"}
    masses = {g.get("data-dof"): g.get("data-m") for g in svg.iter(SVG_NS + "g") if g.get("class") == "mass"}
    assert masses == {"x_se": "m_se", **{f"x{i}": f"m{i}" for i in range(1, 8)}}
    drawn = set()
    for g in svg.iter(SVG_NS + "g"):
        if g.get("class") != "link":
            continue
        a, b = g.get("data-a"), g.get("data-b")
        drawn.add((g.get("data-k"), g.get("data-c"), frozenset((a, b))))
        # What is drawn touches the bodies named: the link runs from an edge of a to an edge of b.
        inner = g.find(SVG_NS + "g")
        tx, ty, angle = map(float, re.fullmatch(r"translate\(([-\d.]+) ([-\d.]+)\) rotate\(([-\d.]+)\)",
                                                 inner.get("transform")).groups())
        classes = [p.get("class") for p in inner.iter(SVG_NS + "path")]
        assert "spring" in classes and "damper" in classes, f"{g.get('data-k')}: no spring or no damper"
        xs = [float(v) for p in inner.iter(SVG_NS + "path") for v in re.findall(r"-?\d+\.?\d*", p.get("d"))[0::2]]
        length = max(xs)
        assert min(xs) == pytest.approx(0.0, abs=1e-9)
        q = (tx + length * math.cos(math.radians(angle)), ty + length * math.sin(math.radians(angle)))
        assert on_edge((tx, ty), body[a]), f"{g.get('data-k')} does not start on {a}"
        assert on_edge(q, body[b]), f"{g.get('data-k')} does not end on {b}"
        # A link only touches its own two bodies' edges, never crosses another body.
        for other, r in body.items():
            if other in (a, b):
                continue
            for t in [i / 20 for i in range(1, 20)]:
                p = (tx + (q[0] - tx) * t, ty + (q[1] - ty) * t)
                x, y, w, h = r
                assert not (x < p[0] < x + w and y < p[1] < y + h), f"{g.get('data-k')} crosses {other}"
    assert drawn == couplings(md_equations())


def test_fmu_md_variable_table_is_the_model_description():
    table = describe("markdown-full")
    assert table in (ROOT / "docs" / "fmu.md").read_text(encoding="utf-8"), \
        "docs/fmu.md's variable table differs from modelDescription.xml: paste the output of " \
        "scripts/describe.py markdown-full"


def test_docs_diagram_is_current():
    assert (ROOT / "docs" / "model.svg").read_text(encoding="utf-8") == describe("svg"), \
        "docs/model.svg is stale: scripts/describe.py svg > docs/model.svg"


def test_fmu_carries_the_generated_page():
    if not FMU.exists():
        pytest.fail(f"{FMU} does not exist: build it with scripts/build-fmu.sh")
    with zipfile.ZipFile(FMU) as z:
        inside = z.read("documentation/index.html").decode("utf-8")
        xml = z.read("modelDescription.xml")
    assert xml == XML.read_bytes(), f"{FMU} is stale: rebuild it with scripts/build-fmu.sh"
    assert inside == describe("html"), f"{FMU}'s documentation/index.html is stale: rebuild it"


def test_each_fmu_carries_the_licence():
    """The workspace's licence, MIT OR Apache-2.0, both texts in each FMU's
    documentation/license.txt (FMI 2.0 has no licence folder: a file beside index.html)."""
    assert 'license = "MIT OR Apache-2.0"' in (ROOT / "Cargo.toml").read_text(encoding="utf-8")
    mit = (ROOT / "LICENSE-MIT").read_text(encoding="utf-8")
    apache = (ROOT / "LICENSE-APACHE").read_text(encoding="utf-8")
    assert mit.startswith("MIT License") and "Apache License\n" in apache[:200]
    for fmu in (FMU, FMU.parent / "vehicle.fmu"):
        if not fmu.exists():
            pytest.fail(f"{fmu} does not exist: build it with scripts/build-fmu.sh")
        with zipfile.ZipFile(fmu) as z:
            text = z.read("documentation/license.txt").decode("utf-8")
        assert "MIT OR Apache-2.0" in text.splitlines()[0], fmu
        assert mit in text and apache in text, f"{fmu}: stale licence, rebuild it"


# ---- nothing points outside the repository --------------------------------------------------

def documents():
    return ([ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))
            + [ROOT / "modelDescription" / "documentation.in.html"])


FORBIDDEN = [r"SPEC\.md", r"SPEC §", r"\.\./shared", r"(?<![\w.])/work/", r"(?<![\w.])/home/", r"(?<![\w.])/tmp/", r"[A-Z]:\\"]


@pytest.mark.parametrize("doc", documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_document_points_only_inside_the_repository(doc):
    text = doc.read_text(encoding="utf-8")
    for pattern in FORBIDDEN:
        m = re.search(pattern, text)
        assert not m, f"{doc.relative_to(ROOT)} mentions {m.group(0)!r}, outside the repository"
    if doc.suffix == ".html":
        return
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue
        path = (doc.parent / target.split("#", 1)[0]).resolve()
        assert path.is_relative_to(ROOT), f"{doc.relative_to(ROOT)} links {target}, outside the repository"
        assert path.exists(), f"{doc.relative_to(ROOT)} links {target}, which does not exist"


def tracked_sources():
    """Every file git tracks, but this one (which names the patterns it forbids)."""
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    me = Path(__file__).resolve()
    return [ROOT / p for p in out.stdout.split("\n") if p and (ROOT / p).resolve() != me
            and (ROOT / p).suffix in {".rs", ".py", ".sh", ".toml", ".md", ".xml", ".html", ".c", ""}]


def test_no_tracked_file_cites_a_description_outside_the_repository():
    bad = []
    for f in tracked_sources():
        if not f.is_file():
            continue
        text = f.read_text(encoding="utf-8", errors="replace")
        for pattern in [r"SPEC\.md", r"SPEC §", r"\.\./shared"]:
            if re.search(pattern, text):
                bad.append(f"{f.relative_to(ROOT)}: {pattern}")
    assert not bad, "files point outside the repository: " + "; ".join(bad)


# ---- links, anchors and flags ---------------------------------------------------------------

def prose(text):
    """The text outside fenced code blocks, inline code removed: what a renderer links."""
    out, fenced = [], False
    for line in text.split("\n"):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            out.append("")
            continue
        out.append("" if fenced else re.sub(r"`[^`]*`", "", line))
    return "\n".join(out)


def slug(heading):
    """GitHub's anchor for a heading: lower case, punctuation but `-` and `_` dropped, spaces
    to `-` (inline code keeps its text)."""
    text = re.sub(r"<[^>]+>", "", heading.replace("`", "")).strip().lower()
    text = re.sub(r"\]\([^)]*\)", "]", text).replace("[", "").replace("]", "")
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(doc):
    """Every anchor a document defines: its headings' slugs (a repeated one numbered -1, -2 as
    GitHub does) and explicit `id=`/`name=` attributes."""
    text, seen, out = doc.read_text(encoding="utf-8"), {}, set()
    fenced = False
    for line in text.split("\n"):
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        m = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    out |= set(re.findall(r"""<a\s+(?:id|name)=["']([^"']+)["']""", text))
    return out


def markdown_documents():
    return [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))


def test_slug_follows_github():
    assert slug("The vehicle and the system (`vehicle.fmu`, `vehicle-seat.ssp`)") == \
        "the-vehicle-and-the-system-vehiclefmu-vehicle-seatssp"
    assert slug("Systems: `--fmu system.ssp`") == "systems---fmu-systemssp"
    assert slug("What it finds, beside the paper") == "what-it-finds-beside-the-paper"
    assert slug("Several objectives: NSGA-II") == "several-objectives-nsga-ii"


@pytest.mark.parametrize("doc", markdown_documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_and_anchor_resolves(doc):
    bad = []
    for target in re.findall(r"\]\(([^)\s]+)\)", prose(doc.read_text(encoding="utf-8"))):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, anchor = target.partition("#")
        file = (doc.parent / path).resolve() if path else doc
        if not file.exists():
            bad.append(f"{target}: no such file")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            bad.append(f"{target}: {file.relative_to(ROOT)} has no heading #{anchor}")
    assert not bad, f"{doc.relative_to(ROOT)}: " + "; ".join(bad)


def test_readme_is_a_front_door():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 300, "README.md is over 300 lines: move the detail to docs/"
    commands = re.findall(r"^(scripts/\S+)\s", prose_blocks(text, "## Two commands"), flags=re.M)
    assert commands == ["scripts/run.sh", "scripts/test.sh"], commands
    assert (ROOT / ".ci" / "run").read_text(encoding="utf-8").count("scripts/test.sh") >= 1


def prose_blocks(text, heading):
    """The first fenced block after `heading`."""
    return text.split(heading + "\n", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]


@pytest.fixture(scope="module")
def optimiser_help():
    exe = os.environ.get("OPTIMISER")
    if not exe:
        subprocess.run(["cargo", "build", "-q", "-p", "optimiser", "--bin", "optimiser"], cwd=ROOT, check=True)
        exe = str(Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "debug" / "optimiser")
    return subprocess.run([exe, "--help"], check=True, capture_output=True, text=True).stdout


def test_every_flag_of_the_help_is_in_the_guide(optimiser_help):
    flags = sorted(set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", optimiser_help)))
    assert len(flags) > 30, f"--help lists too few flags to be read right: {flags}"
    guide = (ROOT / "docs" / "guide.md").read_text(encoding="utf-8")
    missing = [f for f in flags if not re.search(re.escape(f) + r"(?![\w-])", guide)]
    assert not missing, f"docs/guide.md does not describe {missing} (optimiser --help lists them)"


# ---- docs/design.md against the code ----------------------------------------------------------

def table_after(text, header):
    """The rows of the markdown table whose header line starts with `header`, as cell lists."""
    lines = text.split("\n")
    start = next(i for i, l in enumerate(lines) if l.startswith(header))
    rows = []
    for l in lines[start + 2:]:
        if not l.startswith("|"):
            break
        rows.append([c.strip() for c in l.strip().strip("|").split("|")])
    return rows


def names(cell):
    return {n for n in re.findall(r"`([A-Za-z_][\w-]*)`", cell)}


def test_design_layers_are_lib_rs_layers():
    """The optimiser's layer table in docs/design.md is the one at the top of
    optimiser/src/lib.rs, which the unit test `layers` holds the imports to."""
    lib = (ROOT / "optimiser" / "src" / "lib.rs").read_text(encoding="utf-8")
    code = {}
    for line in lib.split("\n"):
        m = re.match(r"//! \| (\d+) \| (.*?) \|", line)
        if m:
            code[int(m.group(1))] = set(re.findall(r"\[`(\w+)`\]", m.group(2)))
    assert code, "optimiser/src/lib.rs has no layer table"
    modules = set(re.findall(r"^pub mod (\w+);", lib, flags=re.M))
    assert set().union(*code.values()) == modules, "lib.rs: the table is not its modules"
    design = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    doc = {int(r[0]): names(r[1]) for r in table_after(design, "| layer | modules |")}
    assert doc == code, f"docs/design.md's layers {doc} differ from optimiser/src/lib.rs's {code}"


def path_dependencies(crate):
    """The workspace crates a crate's Cargo.toml names under [dependencies]."""
    import tomllib
    manifest = tomllib.loads((ROOT / crate / "Cargo.toml").read_text(encoding="utf-8"))
    return {name for name, spec in manifest.get("dependencies", {}).items()
            if isinstance(spec, dict) and "path" in spec}


def test_design_crates_are_the_workspace():
    import tomllib
    members = tomllib.loads((ROOT / "Cargo.toml").read_text(encoding="utf-8"))["workspace"]["members"]
    design = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    rows = {names(r[0]).pop(): r[2] for r in table_after(design, "| crate | what it holds |")}
    assert sorted(rows) == sorted(members), f"docs/design.md lists the crates {sorted(rows)}, the workspace {sorted(members)}"
    for crate, may in rows.items():
        doc = set() if may == "none" else names(may)
        assert doc == path_dependencies(crate), \
            f"docs/design.md: {crate} may import {sorted(doc)}, its Cargo.toml names {sorted(path_dependencies(crate))}"


# ---- the seat's default studies (resources/studies.toml) ---------------------------------------

PRESET = ROOT / "modelDescription" / "resources" / "studies.toml"


def test_page_documents_the_default_studies(page):
    """Every setting of resources/studies.toml is stated in the manual's section on it."""
    import tomllib
    preset = tomllib.loads(PRESET.read_text(encoding="utf-8"))
    section = page.split('id="studies"', 1)[1].split("<h2", 1)[0]
    shown = set(re.findall(r"<code>([^<]*)</code>", section))
    for key in ("excitation", "input", "params", "objective"):
        values = preset[key] if isinstance(preset[key], list) else [preset[key]]
        for v in values:
            assert v in shown, f"the manual's default studies do not state {key} {v!r}"
    assert "5 s at a communication step of\n  1 ms" in section
    assert "resources/studies.toml" in section


def test_fmu_carries_the_default_studies():
    if not FMU.exists():
        pytest.fail(f"{FMU} does not exist: build it with scripts/build-fmu.sh")
    with zipfile.ZipFile(FMU) as z:
        assert z.read("resources/studies.toml") == PRESET.read_bytes(), \
            f"{FMU}'s resources/studies.toml is stale: rebuild it"
