"""Display units of the indicator: what a pilot reads (kt, ft) or SI (km/h, m). SI inside."""

from __future__ import annotations

import math
import re
from typing import Literal

from dynamics.units import FT_M, KT_MPS

System = Literal["pilot", "si"]
SYSTEMS: tuple[System, ...] = ("pilot", "si")
SYSTEM_LABELS = {"pilot": "kt / ft", "si": "km/h / m"}


def speed_unit(system: System) -> str:
    """The speed unit's symbol."""
    return "kt" if system == "pilot" else "km/h"


def length_unit(system: System) -> str:
    """The distance and height unit's symbol."""
    return "ft" if system == "pilot" else "m"


def speed_value(v_mps: float, system: System) -> float:
    """A speed in the display unit, from m/s."""
    return v_mps / KT_MPS if system == "pilot" else v_mps * 3.6


def length_value(x_m: float, system: System) -> float:
    """A distance or height in the display unit, from m."""
    return x_m / FT_M if system == "pilot" else x_m


def _number(v: float, digits: int, sign: bool) -> str:
    """A number to so many digits after the point, a "+" before a positive one if sign; no
    "-0" for what rounds to zero."""
    text = f"{v:{'+' if sign else ''}.{digits}f}"
    return text if float(text) != 0.0 else f"{0.0:{'+' if sign else ''}.{digits}f}"


def fmt_speed(v_mps: float | None, system: System, digits: int = 0, sign: bool = False) -> str:
    """A speed as text with its unit ("-" when unknown); digits after the point, sign: "+"
    before a positive value."""
    if v_mps is None or not math.isfinite(v_mps):
        return "-"
    return f"{_number(speed_value(v_mps, system), digits, sign)} {speed_unit(system)}"


def fmt_length(x_m: float | None, system: System, digits: int = 0, sign: bool = False) -> str:
    """A distance or height as text with its unit ("-" when unknown, "never" when infinite);
    digits after the point, sign: "+" before a positive value."""
    if x_m is None or math.isnan(x_m):
        return "-"
    if math.isinf(x_m):
        return "never" if x_m > 0 else "none"
    return f"{_number(length_value(x_m, system), digits, sign)} {length_unit(system)}"


def tick_step(span: float) -> float:
    """A round tick spacing (1, 2 or 5 times a power of ten) giving 6 to 15 ticks over a span."""
    if span <= 0:
        return 1.0
    raw = span / 10.0
    p = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * p * 1.5:
            return m * p
    return 10.0 * p


def runway_ticks(x_from_m: float, x_to_m: float, system: System) -> list[tuple[float, str]]:
    """Labelled ticks along the track at round values of the display unit: (x m, label)."""
    a, b = length_value(x_from_m, system), length_value(x_to_m, system)
    step = tick_step(b - a)
    out = []
    k = math.ceil(a / step - 1e-9)
    while k * step <= b + 1e-9:
        v = k * step
        x_m = v * FT_M if system == "pilot" else v
        out.append((x_m, f"{v:.0f}"))
        k += 1
    return out


_SI_QUANTITY = re.compile(r"(?<![\w.])([-+]?\d+(?:\.(\d+))?) (m/s|km|m)(?![\w/])")
"""A number with an SI unit in a sentence: "54.1 m", "72.3 m/s", "6 km" (not "35 ft", "t=2 s")."""


def si_text(text: str, system: System) -> str:
    """A sentence the simulation wrote in SI ("54.1 m below the obstacle top", "72.3 m/s CAS")
    with its distances and speeds in the display unit, to the digits it gave them."""

    def convert(m: re.Match[str]) -> str:
        v, digits, unit = float(m.group(1)), len(m.group(2) or ""), m.group(3)
        sign = m.group(1).startswith("+")
        if unit == "m/s":
            return fmt_speed(v, system, digits, sign)
        if unit == "km" and system != "pilot":
            return m.group(0)
        return fmt_length(v * (1000.0 if unit == "km" else 1.0), system, digits, sign)

    return _SI_QUANTITY.sub(convert, text)
