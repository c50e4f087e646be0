"""The defaults file (services/defaults.toml): coefficients and gains per aircraft and procedure."""

from __future__ import annotations

import contextlib
import fcntl
import os
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from services.output import write_file_atomic

DEFAULTS_PATH = Path(__file__).resolve().parent / "defaults.toml"


def load_defaults(path: Path = DEFAULTS_PATH) -> dict[str, Any]:
    """The whole defaults file as a dict (empty if missing)."""
    if not path.exists():
        return {}
    return tomllib.loads(path.read_text(encoding="utf-8"))


def prediction_defaults(aircraft: str, style: str, path: Path = DEFAULTS_PATH) -> dict[str, Any]:
    """Correction and coefficients for an aircraft and procedure: most specific table wins."""
    pred = load_defaults(path).get("prediction", {})
    out: dict[str, Any] = {"coefficients": {}}
    for key in ("default", aircraft, f"{aircraft}.{style}"):
        node: Any = pred
        for part in key.split("."):
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if not isinstance(node, dict):
            continue
        if "correction" in node:
            out["correction"] = node["correction"]
        coef = node.get("coefficients", {})
        if isinstance(coef, dict) and "correction" in node:
            out["coefficients"] = dict(coef)  # coefficients belong to their correction
        elif isinstance(coef, dict):
            out["coefficients"].update(coef)
    return out


def energy_defaults(aircraft: str, style: str, path: Path = DEFAULTS_PATH) -> dict[str, float]:
    """Energy control gains for an aircraft and procedure: most specific table wins."""
    en = load_defaults(path).get("energy", {})
    out: dict[str, float] = {}
    for node in (en.get("default", {}), en.get(aircraft, {}), en.get(aircraft, {}).get(style, {})):
        if isinstance(node, dict):
            out.update(
                {
                    k: float(v)
                    for k, v in node.items()
                    if isinstance(v, int | float) and not isinstance(v, bool)
                }
            )
    return out


@contextlib.contextmanager
def _exclusive(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on the defaults file's folder while one writer reads, changes
    and rewrites the file (a calibrate and a tune-energy writing at once lose neither's
    tables; the file itself is replaced on write, so the lock is on its folder)."""
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def write_energy_defaults(
    aircraft: str, style: str, gains: dict[str, float], note: str, path: Path = DEFAULTS_PATH
) -> None:
    """Store tuned energy control gains for an aircraft and procedure (atomic, others kept)."""
    with _exclusive(path):
        data = load_defaults(path)
        data.setdefault("energy", {}).setdefault(aircraft, {})[style] = {**gains, "note": note}
        _write(data, path)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(float(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def write_prediction_defaults(
    aircraft: str,
    style: str,
    correction: str,
    coefficients: dict[str, float],
    note: str,
    path: Path = DEFAULTS_PATH,
) -> None:
    """Store a calibrated correction for an aircraft and procedure (atomic rewrite, other tables kept)."""
    with _exclusive(path):
        data = load_defaults(path)
        pred = data.setdefault("prediction", {})
        ac = pred.setdefault(aircraft, {})
        ac[style] = {"correction": correction, "coefficients": dict(coefficients), "note": note}
        _write(data, path)


def _write(data: dict[str, Any], path: Path) -> None:
    """Write the whole defaults file atomically (and check it reads back)."""
    lines = [
        "# The stand's defaults per aircraft and procedure: one source of truth.",
        "# A scenario's own values override these. `python -m app calibrate --write` rewrites",
        "# the [prediction.*] tables, `python -m app tune-energy --write` the [energy.*] ones.",
        "",
    ]

    def emit(prefix: str, table: dict[str, Any]) -> None:
        scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
        subs = {k: v for k, v in table.items() if isinstance(v, dict)}
        if scalars or not subs:
            lines.append(f"[{prefix}]")
            for k, v in scalars.items():
                lines.append(f"{k} = {_toml_value(v)}")
            lines.append("")
        for k, v in subs.items():
            emit(f"{prefix}.{k}", v)

    for top, table in data.items():
        if isinstance(table, dict):
            emit(top, table)
    text = "\n".join(lines) + "\n"
    tomllib.loads(text)  # never write what cannot be read back
    write_file_atomic(path, text)
