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
    payload_x_m: tuple[float, float] | None = None  # bundled: stations the stand adds
    tail_x_m: float | None = None  # bundled: tail-strike point the stand adds
    takeoff_trim_cg_mac: tuple[float, ...] = (0.35,)
    takeoff_trim: tuple[float, ...] = (0.0,)
    extra: dict[str, Any] = field(default_factory=dict)

    def flap_cmd_norm(self, flaps_deg: float) -> float:
        """The flap command (0..1) of the detent nearest to flaps_deg."""
        i = min(
            range(len(self.flap_detents_deg)),
            key=lambda k: abs(self.flap_detents_deg[k] - flaps_deg),
        )
        return self.flap_detents_cmd_norm[i]

    def takeoff_trim_for(self, cg_mac: float) -> float:
        """Take-off stabilizer setting (pitch-trim-cmd-norm) for a CG, interpolated."""
        return float(np.interp(cg_mac, self.takeoff_trim_cg_mac, self.takeoff_trim))

    def cg_x_m(self, cg_mac: float) -> float:
        """Structural x of a CG given as a fraction of MAC, m."""
        return self.lemac_x_m + cg_mac * self.mac_m


def _from_toml(name: str, path: Path, source: str) -> AircraftType:
    d = tomllib.loads(path.read_text(encoding="utf-8"))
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
        payload_x_m=(float(st["payload_x_m"][0]), float(st["payload_x_m"][1]))
        if "payload_x_m" in st
        else None,
        tail_x_m=float(st["tail_x_m"]) if "tail_x_m" in st else None,
        takeoff_trim_cg_mac=tuple(float(x) for x in st.get("takeoff_trim_cg_mac", [0.35])),
        takeoff_trim=tuple(float(x) for x in st.get("takeoff_trim", [0.0])),
        extra=d,
    )


@functools.cache
def _catalog() -> dict[str, AircraftType]:
    out: dict[str, AircraftType] = {}
    for meta in sorted(AIRCRAFT_DIR.glob("*/stand.toml")):
        name = meta.parent.name
        if (meta.parent / f"{name}.xml").exists():
            out[name] = _from_toml(name, meta, "project")
    for meta in sorted(BUNDLED_META_DIR.glob("*.toml")):
        name = meta.stem
        if (JSBSIM_ROOT / "aircraft" / name / f"{name}.xml").exists():
            out[name] = _from_toml(name, meta, "jsbsim")
    return out


def known_aircraft() -> list[str]:
    """Names of the aircraft types the stand can fly."""
    return list(_catalog())


def aircraft_type(name: str) -> AircraftType:
    """Metadata of the named type; KeyError with the allowed names if unknown."""
    cat = _catalog()
    if name not in cat:
        raise KeyError(f"unknown aircraft {name!r}; allowed: {', '.join(sorted(cat))}")
    return cat[name]
