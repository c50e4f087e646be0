"""The aircraft types the stand knows: the project's own and JSBSim's bundled airliners.

Each type has a metadata file the stand reads beside its JSBSim definition:
- project aircraft: ``dynamics/aircraft/<name>/stand.toml``;
- JSBSim's bundled aircraft: ``dynamics/bundled/<name>.toml`` (our documented assumptions
  about a file we do not own, e.g. where the MAC leading edge is).
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

PACKAGE_DIR = Path(__file__).resolve().parent
AIRCRAFT_DIR = PACKAGE_DIR / "aircraft"
ENGINE_DIR = PACKAGE_DIR / "engine"
SYSTEMS_DIR = PACKAGE_DIR / "systems"
BUNDLED_META_DIR = PACKAGE_DIR / "bundled"
JSBSIM_ROOT = Path(jsbsim.get_default_root_dir())


CLIMB_GRADIENT_MIN = {2: 0.024, 3: 0.027, 4: 0.030}
"""CS 25.121(b): the takeoff second segment's minimum gradient by number of engines."""


class AircraftRefusedError(KeyError):
    """A type whose model cannot fly a takeoff (the metadata says why, as measured)."""


@dataclass(frozen=True)
class PublishedSpeeds:
    """A type's published takeoff speeds (knots CAS by mass), with their source."""

    source: str
    mass_kg: tuple[float, ...]
    v2_kt: dict[float, tuple[float | None, ...]]  # by flap setting, deg
    vr_kt: dict[float, tuple[float | None, ...]] = field(default_factory=dict)

    def column(self, flaps_deg: float) -> tuple[float | None, ...] | None:
        """The V2 column for a flap setting (the VR one where only VR is published), or None."""
        return self.v2_kt.get(float(flaps_deg)) or self.vr_kt.get(float(flaps_deg))

    def at(self, table: str, flaps_deg: float, mass_kg: float) -> float | None:
        """A published speed (kt) at a mass, interpolated; None outside the table."""
        col = (self.v2_kt if table == "v2" else self.vr_kt).get(float(flaps_deg))
        if col is None:
            return None
        pts = [(m, v) for m, v in zip(self.mass_kg, col, strict=True) if v is not None]
        if not pts or not pts[0][0] <= mass_kg <= pts[-1][0]:
            return None
        return float(np.interp(mass_kg, [p[0] for p in pts], [p[1] for p in pts]))


def _published(d: dict[str, Any] | None) -> PublishedSpeeds | None:
    if not d:
        return None
    scale = {"t": 1000.0, "kg": 1.0, "lb": 0.45359237}[str(d.get("mass_unit", "t"))]

    def cols(key: str) -> dict[float, tuple[float | None, ...]]:
        return {
            float(k): tuple(None if v is None or v < 0 else float(v) for v in col)
            for k, col in d.get(key, {}).items()
        }

    return PublishedSpeeds(
        source=str(d["source"]),
        mass_kg=tuple(float(m) * scale for m in d["mass"]),
        v2_kt=cols("v2_kt"),
        vr_kt=cols("vr_kt"),
    )


@dataclass(frozen=True)
class AircraftType:
    """Metadata of one aircraft type, SI."""

    name: str
    title: str
    source: str  # "project" or "jsbsim"
    mtow_kg: float
    oew_kg: float
    min_takeoff_mass_kg: float
    max_accepted_mass_kg: float
    mac_m: float
    lemac_x_m: float
    engines: int
    fuel_kg: float
    takeoff_flaps_deg: float
    flap_detents_deg: tuple[float, ...]
    flap_detents_cmd_norm: tuple[float, ...]
    tail_strike_pitch_deg: float
    vr_over_v2: float
    vmcg_mps: float
    vmca_mps: float
    notes: str = ""
    cg_range_mac: tuple[float, float] = (0.10, 0.50)  # the takeoff CGs the stand flies it at
    payload_x_m: tuple[float, float] | None = None  # bundled: stations the stand adds
    tail_x_m: float | None = None  # bundled: tail-strike point the stand adds
    takeoff_trim_cg_mac: tuple[float, ...] = (0.35,)
    takeoff_trim: tuple[float, ...] = (0.0,)
    flap_position_property: str = "fcs/flap-pos-norm"  # the property the file's lift reads
    flap_position_unit: str = "norm"  # "norm" (0..1) or "deg"
    takeoff_flaps_options_deg: tuple[float, ...] = ()  # the takeoff settings a crew may choose
    critical_engine: int = 1  # the engine the card fails (1 = left outboard, as pilots count)
    engine_names: tuple[str, ...] = ()  # one name per engine, in JSBSim's order
    v2_over_vsr: float = 1.13  # CS 25.107(b)(1): 1.13; (b)(2) four-engine turboprops: 1.08
    tyre_pressure_psi: float = 200.0  # main-gear tyre pressure (CS 25.109(c) wet braking)
    anti_skid: str = "fully_modulating"  # CS 25.109(c)(2): on_off, quasi_modulating, fully_...
    lift_correction: tuple[tuple[float, float], ...] = ()  # (flap position, delta CL) added
    published: PublishedSpeeds | None = None
    refused: str | None = None  # the measured reason a type cannot fly a takeoff
    adapted: tuple[str, ...] = ()  # what the stand adapts of the file, said in the metadata
    # how the stand drives a file that differs from JSBSim's conventions ([stand] table):
    inputs: dict[str, str] = field(default_factory=dict)  # stand property -> the file's ("{i}")
    properties: dict[str, float] = field(default_factory=dict)  # constant inputs set first
    omit_systems: tuple[str, ...] = ()  # <system> elements (file or name) left out of the copy
    omit_fcs_inputs: tuple[tuple[str, str], ...] = ()  # (component, input) left out
    rudder_correction_cn: float = 0.0  # yaw-moment coefficient added per unit rudder pedal
    engine_rundown_in_model: bool = False  # the file models a failed engine's run-down

    @property
    def climb_gradient_min(self) -> float:
        """CS 25.121(b) second-segment minimum gradient, one engine out: 2.4/2.7/3.0 %."""
        return CLIMB_GRADIENT_MIN[min(max(self.engines, 2), 4)]

    @property
    def speeds_status(self) -> str:
        """What of the takeoff speeds a published table covers at the takeoff flaps: "speeds
        checked" (VR and V2), "V2 checked, VR unchecked" or "VR checked, V2 unchecked" (one
        published), else "flies, speeds unchecked"."""
        p, f = self.published, float(self.takeoff_flaps_deg)
        v2 = p is not None and bool(p.v2_kt.get(f))
        vr = p is not None and bool(p.vr_kt.get(f))
        if v2 and vr:
            return "speeds checked"
        if v2 or vr:
            return f"{'V2' if v2 else 'VR'} checked, {'VR' if v2 else 'V2'} unchecked"
        return "flies, speeds unchecked"

    def engine_name(self, engine: int) -> str:
        """The name of engine 1..n (as pilots count), e.g. "1 (left outboard)"."""
        if 1 <= engine <= len(self.engine_names):
            return f"{engine} ({self.engine_names[engine - 1]})"
        return str(engine)

    def flap_position(self, flaps_deg: float) -> float:
        """The value of the flap position property at the detent nearest to flaps_deg."""
        i = self._detent(flaps_deg)
        if self.flap_position_unit == "deg":
            return self.flap_detents_deg[i]
        return self.flap_detents_cmd_norm[i]

    def _detent(self, flaps_deg: float) -> int:
        return min(
            range(len(self.flap_detents_deg)),
            key=lambda k: abs(self.flap_detents_deg[k] - flaps_deg),
        )

    def flap_cmd_norm(self, flaps_deg: float) -> float:
        """The flap command (0..1) of the detent nearest to flaps_deg."""
        return self.flap_detents_cmd_norm[self._detent(flaps_deg)]

    def takeoff_trim_for(self, cg_mac: float) -> float:
        """Take-off stabilizer setting (pitch-trim-cmd-norm) for a CG, interpolated."""
        return float(np.interp(cg_mac, self.takeoff_trim_cg_mac, self.takeoff_trim))

    def cg_x_m(self, cg_mac: float) -> float:
        """Structural x of a CG given as a fraction of MAC, m."""
        return self.lemac_x_m + cg_mac * self.mac_m


METADATA_KEYS: dict[str, tuple[str, ...]] = {
    "aircraft": (
        "title", "mtow_kg", "oew_kg", "min_takeoff_mass_kg", "max_accepted_mass_kg", "mac_m",
        "lemac_x_m", "engines", "fuel_kg", "notes", "critical_engine", "engine_names",
        "cg_range_mac",
    ),
    "flaps": (
        "takeoff_deg", "detents_deg", "detents_cmd_norm", "position_property", "position_unit",
        "takeoff_options_deg",
    ),
    "geometry": ("tail_strike_pitch_deg", "tyre_pressure_psi", "anti_skid"),
    "speeds": ("vr_over_v2", "vmcg_mps", "vmca_mps", "v2_over_vsr"),
    "stand": (
        "payload_x_m", "tail_x_m", "takeoff_trim_cg_mac", "takeoff_trim", "lift_correction",
        "adapted", "inputs", "properties", "omit_systems", "omit_fcs_inputs",
        "rudder_correction_cn", "engine_rundown_in_model",
    ),
    "published": ("source", "mass", "mass_unit", "v2_kt", "vr_kt"),
    "refused": ("reason",),
}  # fmt: skip
"""The tables and keys a type's metadata file may hold (anything else is a misspelling)."""


def _check_keys(d: dict[str, Any], path: Path) -> None:
    """Refuse a metadata file with a table or key the stand does not read, naming it."""
    problems = [
        f"[{t}]: not a metadata table (allowed: {', '.join(METADATA_KEYS)})"
        for t in d
        if t not in METADATA_KEYS
    ]
    for t, keys in METADATA_KEYS.items():
        table = d.get(t, {})
        if not isinstance(table, dict):
            problems.append(f"[{t}]: a table expected")
            continue
        problems += [
            f"[{t}] {k}: not a key of this table (allowed: {', '.join(keys)})"
            for k in table
            if k not in keys
        ]
    if problems:
        raise ValueError(f"{path}: " + "; ".join(problems))


def _cg_range(v: Any, path: Path) -> tuple[float, float]:
    """[aircraft] cg_range_mac: [forward, aft], fractions of the MAC, forward < aft."""
    if not (isinstance(v, list) and len(v) == 2 and 0.0 <= float(v[0]) < float(v[1]) <= 1.0):
        raise ValueError(
            f"{path}: [aircraft] cg_range_mac: give [forward, aft] in MAC fractions, "
            f"0 <= forward < aft <= 1; given {v!r}"
        )
    return float(v[0]), float(v[1])


def read_metadata(name: str, path: Path, source: str) -> AircraftType:
    """A type's metadata file read (source: "project" or "jsbsim"); ValueError naming any
    table or key the stand does not read."""
    d = tomllib.loads(path.read_text(encoding="utf-8"))
    _check_keys(d, path)
    a, fl, geo, sp = d["aircraft"], d["flaps"], d["geometry"], d["speeds"]
    st = d.get("stand", {})
    return AircraftType(
        name=name,
        title=a["title"],
        source=source,
        mtow_kg=float(a["mtow_kg"]),
        oew_kg=float(a["oew_kg"]),
        min_takeoff_mass_kg=float(a["min_takeoff_mass_kg"]),
        max_accepted_mass_kg=float(a["max_accepted_mass_kg"]),
        mac_m=float(a["mac_m"]),
        lemac_x_m=float(a["lemac_x_m"]),
        engines=int(a["engines"]),
        fuel_kg=float(a["fuel_kg"]),
        takeoff_flaps_deg=float(fl["takeoff_deg"]),
        flap_detents_deg=tuple(float(x) for x in fl["detents_deg"]),
        flap_detents_cmd_norm=tuple(float(x) for x in fl["detents_cmd_norm"]),
        tail_strike_pitch_deg=float(geo["tail_strike_pitch_deg"]),
        vr_over_v2=float(sp["vr_over_v2"]),
        vmcg_mps=float(sp["vmcg_mps"]),
        vmca_mps=float(sp["vmca_mps"]),
        notes=str(a.get("notes", "")),
        cg_range_mac=_cg_range(a.get("cg_range_mac", [0.10, 0.50]), path),
        payload_x_m=(float(st["payload_x_m"][0]), float(st["payload_x_m"][1]))
        if "payload_x_m" in st
        else None,
        tail_x_m=float(st["tail_x_m"]) if "tail_x_m" in st else None,
        takeoff_trim_cg_mac=tuple(float(x) for x in st.get("takeoff_trim_cg_mac", [0.35])),
        takeoff_trim=tuple(float(x) for x in st.get("takeoff_trim", [0.0])),
        flap_position_property=str(fl.get("position_property", "fcs/flap-pos-norm")),
        flap_position_unit=str(fl.get("position_unit", "norm")),
        takeoff_flaps_options_deg=tuple(
            float(x) for x in fl.get("takeoff_options_deg", [fl["takeoff_deg"]])
        ),
        critical_engine=int(a.get("critical_engine", 1)),
        engine_names=tuple(str(x) for x in a.get("engine_names", [])),
        v2_over_vsr=float(sp.get("v2_over_vsr", 1.13)),
        tyre_pressure_psi=float(geo.get("tyre_pressure_psi", 200.0)),
        anti_skid=str(geo.get("anti_skid", "fully_modulating")),
        lift_correction=tuple(
            (float(p), float(c)) for p, c in st.get("lift_correction", {}).get("table", [])
        ),
        published=_published(d.get("published")),
        refused=d.get("refused", {}).get("reason"),
        adapted=tuple(str(x) for x in st.get("adapted", [])),
        inputs={str(k): str(v) for k, v in st.get("inputs", {}).items()},
        properties={str(k): float(v) for k, v in st.get("properties", {}).items()},
        omit_systems=tuple(str(x) for x in st.get("omit_systems", [])),
        omit_fcs_inputs=tuple((str(c), str(i)) for c, i in st.get("omit_fcs_inputs", [])),
        rudder_correction_cn=float(st.get("rudder_correction_cn", 0.0)),
        engine_rundown_in_model=bool(st.get("engine_rundown_in_model", False)),
    )


@functools.cache
def _catalog() -> dict[str, AircraftType]:
    out: dict[str, AircraftType] = {}
    for meta in sorted(AIRCRAFT_DIR.glob("*/stand.toml")):
        name = meta.parent.name
        if (meta.parent / f"{name}.xml").exists():
            out[name] = read_metadata(name, meta, "project")
    for meta in sorted(BUNDLED_META_DIR.glob("*.toml")):
        name = meta.stem
        if (JSBSIM_ROOT / "aircraft" / name / f"{name}.xml").exists():
            out[name] = read_metadata(name, meta, "jsbsim")
    return out


def known_aircraft() -> list[str]:
    """Names of the aircraft types the stand can fly (refused types left out)."""
    return [n for n, at in _catalog().items() if at.refused is None]


def refused_aircraft() -> dict[str, str]:
    """Types with metadata whose model cannot fly a takeoff: name -> the measured reason."""
    return {n: at.refused for n, at in _catalog().items() if at.refused is not None}


def aircraft_type(name: str) -> AircraftType:
    """Metadata of the named type; KeyError with the allowed names if unknown,
    AircraftRefusedError with the measured reason if its model cannot fly a takeoff."""
    cat = _catalog()
    if name not in cat:
        raise KeyError(f"unknown aircraft {name!r}; allowed: {', '.join(known_aircraft())}")
    at = cat[name]
    if at.refused is not None:
        raise AircraftRefusedError(f"aircraft {name!r} cannot fly a takeoff: {at.refused}")
    return at
