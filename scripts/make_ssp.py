#!/usr/bin/env python3
"""Writes the system file vehicle_seat.ssp: an SSP 1.0 archive of SystemStructure.ssd and both
FMUs under resources/. Components `vehicle` and `seat`; the floor's motion goes to the seat,
the seat's total force (static weight included) back to the vehicle; 10 s default experiment.
The FMUs may be FMI 2.0 or FMI 3.0 (target/fmu/fmi3/vehicle_seat.ssp holds the FMI 3.0 ones).

Usage: scripts/make_ssp.py VEHICLE_FMU SEAT_FMU OUT_SSP   (standard library only)

Each connector's kind and unit are read from the FMU's own model description, so the file
cannot name a variable the FMU lacks. The system is named `vehicle_seat`, an identifier, as
importers that address it by name need (OMSimulator refuses other names). OMSimulator also
reads the kind of system, a co-simulation with a fixed-step master, only from its vendor
annotation (`org.openmodelica`), which SSP 1.0 allows and other importers ignore: it is
written with the 1 ms step the optimiser and libcosim use by default.
tests/test_ssp_schema.py validates the SSD against the SSP 1.0 XML schemas."""
import sys
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.sax.saxutils import quoteattr

# (start component, variable, end component, variable)
CONNECTIONS = [
    ("vehicle", "x_floor", "seat", "x_b"),
    ("vehicle", "v_floor", "seat", "v_b"),
    ("seat", "F_total", "vehicle", "F_seat"),
]
STOP_TIME = 10.0
STEP = 1e-3
NAME = "vehicle_seat"
OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"


def variables(fmu):
    """name: (causality, unit or None) of every Real (FMI 2.0) or Float64 (FMI 3.0) variable."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = {}
    if root.get("fmiVersion", "").startswith("3."):
        mv = root.find("ModelVariables")
        for v in (mv if mv is not None else []):
            if v.tag in ("Float64", "Float32"):
                out[v.get("name")] = (v.get("causality", "local"), v.get("unit"))
    else:
        for sv in root.iter("ScalarVariable"):
            real = sv.find("Real")
            if real is not None:
                out[sv.get("name")] = (sv.get("causality", "local"), real.get("unit"))
    return out


def connector(name, var):
    causality, unit = var
    unit_attr = f" unit={quoteattr(unit)}" if unit else ""
    return (f'          <ssd:Connector name={quoteattr(name)} kind="{causality}">'
            f"<ssc:Real{unit_attr}/></ssd:Connector>")


def ssd(fmus):
    units = set()
    comps = []
    for name, fmu in fmus.items():
        vs = variables(fmu)
        used = [v for c in CONNECTIONS for (comp, v) in ((c[0], c[1]), (c[2], c[3])) if comp == name]
        for v in used:
            if v not in vs:
                raise SystemExit(f"make_ssp: {fmu} has no Real variable {v}")
            if vs[v][1]:
                units.add(vs[v][1])
        conns = "\n".join(connector(v, vs[v]) for v in dict.fromkeys(used))
        comps.append(
            f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
            f'source="resources/{name}.fmu">\n        <ssd:Connectors>\n{conns}\n'
            "        </ssd:Connectors>\n      </ssd:Component>")
    links = "\n".join(
        f'      <ssd:Connection startElement="{a}" startConnector="{x}" endElement="{b}" endConnector="{y}"/>'
        for a, x, b, y in CONNECTIONS)
    base = {"m": 'm="1"', "m/s": 'm="1" s="-1"', "N": 'kg="1" m="1" s="-2"'}
    unit_defs = "\n".join(f'    <ssc:Unit name="{u}"><ssc:BaseUnit {base[u]}/></ssc:Unit>' for u in sorted(units))
    return f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:oms="{OMS_NS}" version="1.0" name="{NAME}"
  generationTool="seat-fmu scripts/make_ssp.py">
  <ssd:System name="{NAME}" description="the seat and driver on a quarter car on an ISO 8608 road; the floor's motion to the seat, the seat's total force to the vehicle">
    <ssd:Elements>
{chr(10).join(comps)}
    </ssd:Elements>
    <ssd:Connections>
{links}
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{STEP:g}"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:Units>
{unit_defs}
  </ssd:Units>
  <ssd:DefaultExperiment startTime="0" stopTime="{STOP_TIME:g}"/>
</ssd:SystemStructureDescription>
'''


def main(argv):
    if len(argv) != 3:
        raise SystemExit("usage: make_ssp.py VEHICLE_FMU SEAT_FMU OUT_SSP")
    vehicle, seat, out = map(Path, argv)
    fmus = {"vehicle": vehicle, "seat": seat}
    text = ssd(fmus)
    tmp = out.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", text)
        for name, fmu in fmus.items():
            z.write(fmu, f"resources/{name}.fmu")
    tmp.replace(out)


if __name__ == "__main__":
    main(sys.argv[1:])
