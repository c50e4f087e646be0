"""Scenario files: the shipped ones (read-only from the stand) and the user's folder.

The browser saves the operator's panel here; a saved file is an ordinary scenario file that
`python -m app run FILE` runs unchanged. A shipped scenario is never overwritten: a name
taken by a shipped file is refused, and a user file is replaced only when asked.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from app.output import write_file_atomic
from dynamics.scenario import Scenario, ScenarioError, load_scenario

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,59}$")
SHIPPED_TAG, USER_TAG = "shipped", "user"


def scenario_toml(sc: Scenario) -> str:
    """A scenario as the text of a TOML file (every value explicit; None values left out)."""
    data: dict[str, Any] = sc.model_dump(mode="python", exclude_none=True)
    if "oat_c" in data.get("weather", {}):  # the OAT is what was set: no ISA deviation beside it
        data["weather"].pop("isa_dev_c", None)
    head = "# Saved from the takeoff stand's operator panel.\n"
    return head + tomli_w.dumps(data)


@dataclass(frozen=True)
class Entry:
    """One scenario file of the library."""

    name: str
    path: Path
    shipped: bool

    @property
    def label(self) -> str:
        """How the panel lists it."""
        return f"{self.name} ({SHIPPED_TAG if self.shipped else USER_TAG})"


class ScenarioLibrary:
    """The shipped scenarios folder and the user scenarios folder."""

    def __init__(self, shipped_dir: Path, user_dir: Path) -> None:
        self.shipped_dir = shipped_dir
        self.user_dir = user_dir

    def _user_root(self) -> Path | None:
        try:
            return self.user_dir.resolve()
        except OSError:
            return None

    def entries(self) -> list[Entry]:
        """Shipped scenarios (top level of the shipped folder) then the user's, by name."""
        out = []
        user_root = self._user_root()
        for p in sorted(self.shipped_dir.glob("*.toml")):
            if user_root is not None and p.resolve().parent == user_root:
                continue
            out.append(Entry(p.stem, p, True))
        if self.user_dir.is_dir():
            out += [Entry(p.stem, p, False) for p in sorted(self.user_dir.glob("*.toml"))]
        return out

    def find(self, label_or_name: str) -> Entry:
        """The entry with that panel label or name (user files first for a bare name)."""
        es = self.entries()
        for e in es:
            if e.label == label_or_name:
                return e
        for e in sorted(es, key=lambda e: e.shipped):
            if e.name == label_or_name:
                return e
        raise ScenarioError([f"scenario {label_or_name!r}: not in the library"])

    def load(self, label_or_name: str) -> Scenario:
        """Load and validate a library scenario."""
        return load_scenario(self.find(label_or_name).path)

    def check_name(self, name: str) -> str:
        """A valid new file name for the user folder, or ScenarioError naming the rule."""
        name = name.strip().removesuffix(".toml")
        if not NAME_RE.match(name) or ".." in name:
            raise ScenarioError(
                [
                    f"name: {name!r} is not a valid scenario name "
                    "(allowed: 1 to 60 letters, digits, '_', '-', '.', starting with a letter or digit)"
                ]
            )
        if any(e.shipped and e.name.lower() == name.lower() for e in self.entries()):
            raise ScenarioError(
                [
                    f"name: {name!r} is a shipped scenario; shipped files are not overwritten, choose another name"
                ]
            )
        return name

    def save(self, sc: Scenario, name: str, overwrite: bool = False) -> Path:
        """Write a scenario to the user folder atomically; refuses to replace a file unless asked."""
        name = self.check_name(name)
        path = self.user_dir / f"{name}.toml"
        if path.exists() and not overwrite:
            raise ScenarioError(
                [f"name: {name!r} exists in {self.user_dir}; tick 'overwrite' to replace it"]
            )
        sc = sc.model_copy(update={"name": name})
        text = scenario_toml(sc)
        self.user_dir.mkdir(parents=True, exist_ok=True)
        write_file_atomic(path, text)
        return path

    def free_name(self, base: str) -> str:
        """A name not yet taken in either folder: base, base_2, base_3, ..."""
        taken = {e.name.lower() for e in self.entries()}
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", base)[:50] or "scenario"
        if stem.lower() not in taken:
            return stem
        k = 2
        while f"{stem}_{k}".lower() in taken:
            k += 1
        return f"{stem}_{k}"
