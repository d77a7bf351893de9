"""The systems' SystemStructure.ssd against the SSP 1.0 XML schemas (the standard's published
files, vendored in tests/schemas/ssp1.0 with their licence), checked by xmllint, an
independent validator; and what OMSimulator needs beyond the schema: identifiers for names,
its fixed-step master annotation."""
import os
import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FMUS = Path(os.environ.get("FMU_DIR", ROOT / "target" / "fmu"))
SCHEMA = ROOT / "tests" / "schemas" / "ssp1.0" / "SystemStructureDescription.xsd"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
SYSTEMS = {"fmi2": FMUS / "vehicle_seat.ssp", "fmi3": FMUS / "fmi3" / "vehicle_seat.ssp"}
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def ssd_text(ssp):
    if not ssp.exists():
        pytest.fail(f"{ssp} does not exist: build it with scripts/build-fmu.sh")
    with zipfile.ZipFile(ssp) as z:
        return z.read("SystemStructure.ssd")


def xmllint(text, tmp_path):
    f = tmp_path / "SystemStructure.ssd"
    f.write_bytes(text)
    return subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA), str(f)],
                          capture_output=True, text=True)


def systems():
    # The FMI 3.0 system is built with the FMI 3.0 archives; until build-fmu.sh makes those,
    # only the FMI 2.0 one is there to check.
    return [k for k, p in SYSTEMS.items() if k == "fmi2" or p.parent.exists()]


@pytest.mark.parametrize("which", systems())
def test_the_ssd_is_valid_against_the_ssp_1_0_schemas(which, tmp_path):
    r = xmllint(ssd_text(SYSTEMS[which]), tmp_path)
    assert r.returncode == 0, r.stderr
    assert "validates" in r.stderr


def test_the_schema_check_refuses_what_ssp_1_0_does_not_allow(tmp_path):
    """So that the test above can fail: each change makes the file invalid SSP 1.0."""
    text = ssd_text(SYSTEMS["fmi2"]).decode()
    broken = {
        "no version": text.replace(' version="1.0"', "", 1),
        "a version 2.0": text.replace(' version="1.0"', ' version="2.0"', 1),
        "a connector kind that does not exist": text.replace('kind="input"', 'kind="in"', 1),
        "the connections before the elements": re.sub(
            r"(<ssd:Elements>.*</ssd:Elements>)\s*(<ssd:Connections>.*</ssd:Connections>)",
            r"\2\1", text, flags=re.S),
        "an annotation without its type": text.replace(' type="org.openmodelica"', "", 1),
    }
    for what, bad in broken.items():
        assert bad != text, what
        r = xmllint(bad.encode(), tmp_path)
        assert r.returncode != 0, f"{what}: xmllint accepted it\n{r.stderr}"


@pytest.mark.parametrize("which", systems())
def test_names_are_identifiers_and_the_fixed_step_master_is_annotated(which):
    root = ET.fromstring(ssd_text(SYSTEMS[which]))
    system = root.find("ssd:System", NS)
    names = [root.get("name"), system.get("name")]
    names += [c.get("name") for c in system.iterfind("ssd:Elements/ssd:Component", NS)]
    names += [c.get("name") for c in system.iterfind(".//ssd:Connector", NS)]
    assert root.get("name") == system.get("name") == "vehicle_seat"
    for n in names:
        assert IDENTIFIER.fullmatch(n), f"{n!r} is not an identifier"
    a = system.findall("ssd:Annotations/ssc:Annotation", NS)
    assert [x.get("type") for x in a] == ["org.openmodelica"]
    master = a[0].findall("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert len(master) == 1
    assert master[0].get("description") == "oms-ma"
    assert float(master[0].get("stepSize")) == 1e-3
    stop = float(root.find("ssd:DefaultExperiment", NS).get("stopTime"))
    assert stop == 10.0
