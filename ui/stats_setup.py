"""The Statistics tab's campaign set-up: the panel's raw values checked, one message per field.

The bounds are the campaign's own (`services.stats_campaign.StatsOptions`) and the browser's
limits (`services.limits.BROWSER_CAMPAIGN`); the labels are the panel's.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

from dynamics.scenario_fields import bounds
from services.campaign import checked_options
from services.limits import BROWSER_CAMPAIGN, SEED_MAX
from services.stats_campaign import StatsOptions

LABELS = {
    "trials": "Trials",
    "mass_3sigma_pct": "Mass 3σ, %",
    "cg_3sigma_pct": "CG 3σ, %",
    "dist": "Distribution",
}
"""The panel's names of the campaign's options (its messages use them)."""


@dataclass(frozen=True)
class Setup:
    """What the operator set for a campaign, checked (`check_setup` builds it)."""

    options: StatsOptions
    seed: int | None  # None: drawn when the campaign starts
    workers: int
    gust_mps: float = 0.0  # the gusts' sigma, a random factor of each trial (0: none), m/s


def max_workers() -> int:
    """Most worker processes the panel offers: the machine's cores."""
    return max(1, os.cpu_count() or 1)


def _whole(label: str, raw: Any, lo: int, hi: int) -> int:
    """A whole number within lo..hi from a panel value; ValueError naming the field."""
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: {raw!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{label}: {raw!r} is not a finite number")
    if v != round(v):
        raise ValueError(f"{label}: {raw} is not a whole number (allowed: {lo} to {hi})")
    if not lo <= v <= hi:
        raise ValueError(f"{label}: {v:g} (allowed: {lo} to {hi})")
    return round(v)


def _seed(raw: Any) -> int | None:
    """The seed field: empty (None: drawn) or a whole number 0..SEED_MAX; ValueError if not."""
    text = str(raw or "").strip()
    if not text:
        return None
    try:
        v = int(text)
    except ValueError:
        raise ValueError(
            f"Seed: {text!r} is not a whole number (allowed: empty or 0 to {SEED_MAX})"
        ) from None
    if not 0 <= v <= SEED_MAX:
        raise ValueError(f"Seed: {v} (allowed: empty or 0 to {SEED_MAX})")
    return v


def _gust(raw: Any) -> float:
    """The gusts' sigma within the scenario's bounds, m/s; ValueError naming the field."""
    lo, hi = bounds("weather.gust_mps")
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise ValueError(f"Gusts σ: {raw!r} is not a number (allowed: {lo:g} to {hi:g})") from None
    if not (lo <= v <= hi):  # NaN too
        raise ValueError(f"Gusts σ: {raw} (allowed: {lo:g} to {hi:g} m/s)")
    return v


def check_setup(
    trials: Any,
    mass_3sigma_pct: Any,
    cg_3sigma_pct: Any,
    dist: Any,
    seed: Any,
    workers: Any,
    gust_mps: Any = 0.0,
) -> tuple[Setup | None, list[str]]:
    """The panel's raw values checked: a Setup, or None and one message per bad field."""
    problems: list[str] = []
    values: dict[str, Any] = {
        "mass_3sigma_pct": mass_3sigma_pct,
        "cg_3sigma_pct": cg_3sigma_pct,
        "dist": dist,
    }
    n_workers = seed_v = None
    try:
        values["trials"] = _whole("Trials", trials, 1, BROWSER_CAMPAIGN.max_trials)
    except ValueError as exc:
        problems.append(str(exc))
    try:
        n_workers = _whole("Workers", workers, 1, max_workers())
    except ValueError as exc:
        problems.append(str(exc))
    try:
        seed_v = _seed(seed)
    except ValueError as exc:
        problems.append(str(exc))
    gust = 0.0
    try:
        gust = _gust(gust_mps)
    except ValueError as exc:
        problems.append(str(exc))
    opt, more = checked_options(StatsOptions, values, LABELS)
    problems += [p for p in more if not p.startswith(LABELS["trials"] + ":")]
    if problems or opt is None or n_workers is None:
        return None, problems
    return Setup(opt, seed_v, n_workers, gust), []
