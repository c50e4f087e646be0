"""The aircraft files JSBSim loads: ours as written, a bundled one as a derived copy.

Reads the ground contacts of a file, writes (once, in a cache folder) the copy of a bundled
aircraft with the stand's payload stations, tail point and thrust-scatter forces added, and
opens an FGFDMExec with the type loaded.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import jsbsim

from dynamics.catalog import AIRCRAFT_DIR, ENGINE_DIR, JSBSIM_ROOT, SYSTEMS_DIR, AircraftType
from dynamics.units import FT_M, IN_M

_CACHE_ROOT = Path(tempfile.gettempdir()) / "takeoff-stand-aircraft"


@dataclass(frozen=True)
class Contact:
    """One ground contact of the JSBSim model (structural frame, m)."""

    name: str
    kind: str
    x_m: float
    y_m: float
    z_m: float
    brake_group: str
    max_steer_deg: float = 0.0


def _loc_m(loc: ET.Element) -> tuple[float, float, float]:
    unit = (loc.get("unit") or "IN").upper()
    scale = {"IN": IN_M, "FT": FT_M, "M": 1.0}[unit]
    return tuple(float((loc.findtext(k) or "0").strip()) * scale for k in ("x", "y", "z"))  # type: ignore[return-value]


def read_contacts(xml_path: Path) -> list[Contact]:
    """The ground contacts of an aircraft file, in the order JSBSim numbers them."""
    root = ET.parse(xml_path).getroot()
    gr = root.find("ground_reactions")
    out: list[Contact] = []
    if gr is None:
        return out
    for c in gr.findall("contact"):
        loc = c.find("location")
        x, y, z = _loc_m(loc) if loc is not None else (0.0, 0.0, 0.0)
        out.append(
            Contact(
                name=c.get("name", ""),
                kind=c.get("type", "BOGEY").upper(),
                x_m=x,
                y_m=y,
                z_m=z,
                brake_group=(c.findtext("brake_group") or "NONE").strip().upper(),
                max_steer_deg=abs(float(c.findtext("max_steer") or 0.0)),
            )
        )
    return out


PAYLOAD_STATIONS = ("payload_fwd", "payload_aft")
"""The two point masses the stand loads to set mass and CG (ours, or added to a bundled file)."""


def read_pointmass_names(xml_path: Path) -> list[str]:
    """The point masses of an aircraft file by name, in the order JSBSim numbers them."""
    root = ET.parse(xml_path).getroot()
    return [pm.get("name", "") for pm in root.findall("mass_balance/pointmass")]


def _derive_bundled(at: AircraftType) -> Path:
    """Write (once) a copy of a bundled aircraft with payload stations and a tail point added."""
    src = JSBSIM_ROOT / "aircraft" / at.name / f"{at.name}.xml"
    text = src.read_bytes()
    key = hashlib.sha256(
        text
        + repr(
            (
                "derive-v4",
                at.payload_x_m,
                at.tail_x_m,
                at.tail_strike_pitch_deg,
                at.lift_correction,
                at.flap_position_property,
                at.omit_systems,
                at.rudder_correction_cn,
                at.omit_fcs_inputs,
            )
        ).encode()
    ).hexdigest()[:12]
    out_dir = _CACHE_ROOT / key
    out = out_dir / at.name / f"{at.name}.xml"
    if out.exists():
        return out_dir
    root = ET.fromstring(text)
    tree = ET.ElementTree(root)
    for tag in ("input", "output"):  # sockets and log files of the original are not wanted here
        for el in root.findall(tag):
            root.remove(el)
    for el in root.findall("system"):  # systems the metadata leaves out, e.g. FlightGear glue
        if {el.get("file"), el.get("name")} & set(at.omit_systems):
            root.remove(el)
    omit_fcs_inputs(root, at.omit_fcs_inputs)
    mb = root.find("mass_balance")
    if mb is None or at.payload_x_m is None:
        raise ValueError(
            f"{at.name}: bundled metadata needs [stand] payload_x_m and a mass_balance"
        )
    cg = mb.find("location")
    z_cg_in = float(cg.findtext("z") or 0.0) if cg is not None else 0.0
    for name, x_m in zip(PAYLOAD_STATIONS, at.payload_x_m, strict=True):
        pm = ET.SubElement(mb, "pointmass", {"name": name})
        ET.SubElement(pm, "weight", {"unit": "LBS"}).text = "0"
        loc = ET.SubElement(pm, "location", {"unit": "IN"})
        ET.SubElement(loc, "x").text = f"{x_m / IN_M:.2f}"
        ET.SubElement(loc, "y").text = "0"
        ET.SubElement(loc, "z").text = f"{z_cg_in:.2f}"
    contacts = read_contacts(src)
    mains = [c for c in contacts if c.brake_group in ("LEFT", "RIGHT")]
    if at.tail_x_m is not None and mains:
        gr = root.find("ground_reactions")
        assert gr is not None
        xg = sum(c.x_m for c in mains) / len(mains)
        zg = sum(c.z_m for c in mains) / len(mains)
        # tail point height so that the tail touches at the documented pitch, mains on the ground
        zt = zg + math.tan(math.radians(at.tail_strike_pitch_deg)) * (at.tail_x_m - xg)
        c = ET.SubElement(gr, "contact", {"type": "STRUCTURE", "name": "TAIL"})
        loc = ET.SubElement(c, "location", {"unit": "IN"})
        ET.SubElement(loc, "x").text = f"{at.tail_x_m / IN_M:.2f}"
        ET.SubElement(loc, "y").text = "0"
        ET.SubElement(loc, "z").text = f"{zt / IN_M:.2f}"
        ET.SubElement(c, "static_friction").text = "0.8"
        ET.SubElement(c, "dynamic_friction").text = "0.5"
        ET.SubElement(c, "spring_coeff", {"unit": "LBS/FT"}).text = "200000"
        ET.SubElement(c, "damping_coeff", {"unit": "LBS/FT/SEC"}).text = "20000"
    if at.lift_correction:
        add_lift_correction(root, at.flap_position_property, at.lift_correction)
    if at.rudder_correction_cn:
        add_rudder_correction(root, at.rudder_correction_cn)
    add_thrust_scatter(root)
    out.parent.mkdir(parents=True, exist_ok=True)
    # the file's own folder may hold the engines and systems it loads by name (Engines/,
    # Systems/: JSBSim looks beside the aircraft file first): the copy sees them as links
    for entry in src.parent.iterdir():
        link = out.parent / entry.name
        if entry.name != src.name and not link.is_symlink() and not link.exists():
            with contextlib.suppress(FileExistsError):  # another process linked it first
                link.symlink_to(entry)
    fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".tmp")
    with os.fdopen(fd, "wb") as fh:
        tree.write(fh, encoding="utf-8", xml_declaration=True)
    os.replace(tmp, out)
    return out_dir


def omit_fcs_inputs(root: ET.Element, pairs: tuple[tuple[str, str], ...]) -> None:
    """Remove an input from a named component of the file's control laws, e.g. a yaw
    damper's sideslip term that the file applies at every speed, on the ground too.
    An input that is not there is an error (a misspelt name must not pass silently)."""
    for comp_name, prop in pairs:
        removed = 0
        for comp in root.iter():
            if comp.get("name") != comp_name:
                continue
            for inp in comp.findall("input"):
                if (inp.text or "").strip() == prop:
                    comp.remove(inp)
                    removed += 1
        if not removed:
            raise ValueError(f"omit_fcs_inputs: no input {prop!r} in a component {comp_name!r}")


def _added_aero_product(root: ET.Element, axis: str, name: str, what: str) -> ET.Element:
    """A new function (a product, to be filled) on one axis of the file's aerodynamics."""
    aero = root.find("aerodynamics")
    if aero is None:
        raise ValueError("the aircraft file has no aerodynamics to correct")
    ax = next((a for a in aero.findall("axis") if a.get("name", "").upper() == axis), None)
    if ax is None:
        ax = ET.SubElement(aero, "axis", {"name": axis})
    fn = ET.SubElement(ax, "function", {"name": name})
    ET.SubElement(fn, "description").text = f"stand: {what}"
    return ET.SubElement(fn, "product")


def add_rudder_correction(root: ET.Element, cn_per_cmd: float) -> None:
    """Add to the file's yaw moment qbar * Sw * bw * cn_per_cmd * fcs/rudder-cmd-norm.

    The stand's correction of a bundled model whose rudder is too weak to hold an engine
    failure at the type's minimum control speeds (e.g. a pedal command clipped before the
    rudder's range); the file's own rudder is left as it is.
    """
    prod = _added_aero_product(
        root, "YAW", "aero/moment/stand_rudder_correction", "yaw moment per unit of rudder pedal"
    )
    for prop in ("aero/qbar-psf", "metrics/Sw-sqft", "metrics/bw-ft", "fcs/rudder-cmd-norm"):
        ET.SubElement(prod, "property").text = prop
    ET.SubElement(prod, "value").text = f"{cn_per_cmd:.5f}"


def add_lift_correction(
    root: ET.Element, flap_property: str, table: tuple[tuple[float, float], ...]
) -> None:
    """Add to the file's lift a coefficient increment by flap position: qbar * Sw * dCL(flap).

    The stand's correction of a bundled model whose flaps lift too little (or too much)
    against the type's published speeds; the file's own lift is left as it is.
    """
    prod = _added_aero_product(
        root, "LIFT", "aero/force/stand_lift_correction", "lift increment by flap position"
    )
    ET.SubElement(prod, "property").text = "aero/qbar-psf"
    ET.SubElement(prod, "property").text = "metrics/Sw-sqft"
    tab = ET.SubElement(prod, "table")
    ET.SubElement(tab, "independentVar").text = flap_property
    ET.SubElement(tab, "tableData").text = "\n" + "\n".join(
        f"{p:10.4f} {c:10.5f}" for p, c in sorted(table)
    )


THRUST_DEVIATION = "stand/thrust-deviation"
"""Property the stand sets to engines.thrust_factor - 1 (declared by the aircraft file)."""


def add_thrust_scatter(root: ET.Element) -> None:
    """Add, at each engine's thruster, a force of stand/thrust-deviation times its thrust."""
    prop = root.find("propulsion")
    if prop is None:
        return
    er = root.find("external_reactions")
    if er is None:
        er = ET.SubElement(root, "external_reactions")
    for i, eng in enumerate(prop.findall("engine")):
        loc = eng.find("thruster/location")
        if loc is None:
            continue
        f = ET.SubElement(er, "force", {"name": f"engine{i}-thrust-scatter", "frame": "BODY"})
        f.append(copy.deepcopy(loc))
        d = ET.SubElement(f, "direction")
        for axis, v in zip("xyz", ("1.0", "0.0", "0.0"), strict=True):
            ET.SubElement(d, axis).text = v
        prod = ET.SubElement(ET.SubElement(f, "function"), "product")
        ET.SubElement(prod, "property").text = THRUST_DEVIATION
        ET.SubElement(prod, "property").text = f"propulsion/engine[{i}]/thrust-lbs"
    system = ET.SubElement(root, "system", {"name": "stand"})
    ET.SubElement(system, "property", {"value": "0.0"}).text = THRUST_DEVIATION


def aircraft_xml_path(at: AircraftType) -> Path:
    """Path of the aircraft file JSBSim loads for this type."""
    if at.source == "project":
        return AIRCRAFT_DIR / at.name / f"{at.name}.xml"
    return _derive_bundled(at) / at.name / f"{at.name}.xml"


def new_fdm(at: AircraftType, dt_s: float) -> jsbsim.FGFDMExec:
    """A fresh FGFDMExec with the type loaded, quiet, at the given step."""
    os.environ.setdefault("JSBSIM_DEBUG", "0")  # no banner on stdout
    fdm = jsbsim.FGFDMExec(str(JSBSIM_ROOT), None)
    fdm.set_debug_level(0)
    if at.source == "project":
        fdm.set_aircraft_path(str(AIRCRAFT_DIR))
        fdm.set_engine_path(str(ENGINE_DIR))
        fdm.set_systems_path(str(SYSTEMS_DIR))
    else:
        fdm.set_aircraft_path(str(_derive_bundled(at)))
        fdm.set_engine_path(str(JSBSIM_ROOT / "engine"))
        fdm.set_systems_path(str(JSBSIM_ROOT / "systems"))
    if not fdm.load_model(at.name):
        raise RuntimeError(f"JSBSim could not load aircraft {at.name!r}")
    fdm.set_dt(dt_s)
    return fdm
