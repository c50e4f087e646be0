"""The scenario library: every path the stand uses, and scenarios found by name.

One listing serves the command line, the browser and the HTTP API: the shipped scenarios
(`scenarios/` and its subfolders, read-only from the stand) and the user's folder (where the
browser saves the operator's panel; `scenarios/user/` by default, not tracked by git). A name
is looked up in that listing, never turned into a path: '../', absolute paths and names that
are not plain file stems match nothing, and a file (or symlink) whose real path lies outside
its folder is not listed. A shipped scenario is never overwritten: a name taken by a shipped
file is refused, and a user file is replaced only when asked.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, load_scenario
from services.output import write_file_atomic

ROOT = Path(__file__).resolve().parent.parent
"""The repository (or installed project) root."""
SCENARIOS_DIR = ROOT / "scenarios"
"""The shipped scenarios (top level: the paper's cases; subfolders: fitting sets)."""
CALIBRATION_DIR = SCENARIOS_DIR / "calibration"
"""The monitor's fitting runs (`python -m app calibrate`), never the Table-1 cases."""
USER_SCENARIOS_DIR = SCENARIOS_DIR / "user"
"""Where the browser saves the operator's scenarios by default (not tracked by git)."""
DEFAULT_DB = ROOT / "results" / "stand.sqlite"
"""The results database unless --db names another (not tracked by git)."""

NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,59}$")
"""A scenario name: a file stem in a scenarios folder (no separators, no '..')."""
NAME_RULE = "1 to 60 letters, digits, '_', '-', '.', starting with a letter or digit; no paths"
SHIPPED_TAG, USER_TAG = "shipped", "user"


def is_scenario_name(name: str) -> bool:
    """True when name (with or without .toml) is a plain scenario name."""
    stem = name.removesuffix(".toml")
    return bool(NAME_RE.match(stem)) and ".." not in stem


def scenario_toml(sc: Scenario) -> str:
    """A scenario as the text of a TOML file (every value explicit; None values left out)."""
    data: dict[str, Any] = sc.model_dump(mode="python", exclude_none=True)
    if "oat_c" in data.get("weather", {}):  # the OAT is what was set: no ISA deviation beside it
        data["weather"].pop("isa_dev_c", None)
    head = "# Saved from the takeoff stand's operator panel.\n"
    return head + tomli_w.dumps(data)


@dataclass(frozen=True)
class Entry:
    """One scenario file of the library: its name, real path and folder."""

    name: str
    path: Path
    folder: str  # "" (shipped, top level), a shipped subfolder's name, or "user"
    shipped: bool

    @property
    def label(self) -> str:
        """How the browser's panel lists it."""
        return f"{self.name} ({SHIPPED_TAG if self.shipped else USER_TAG})"


def _real(p: Path) -> Path | None:
    try:
        return p.resolve(strict=True)
    except (OSError, RuntimeError):
        return None


class ScenarioLibrary:
    """The shipped scenarios folder (with its subfolders) and the user scenarios folder."""

    def __init__(
        self, shipped_dir: Path = SCENARIOS_DIR, user_dir: Path | None = USER_SCENARIOS_DIR
    ) -> None:
        self.shipped_dir = shipped_dir
        self.user_dir = user_dir

    def entries(self, subfolders: bool = True) -> list[Entry]:
        """Every listed scenario: shipped (top level, then its subfolders) then the user's.

        A name appears once (the first found); the user folder is not a shipped subfolder
        even when it lies inside the shipped folder.
        """
        out: dict[str, Entry] = {}
        shipped_root = _real(self.shipped_dir)
        user_root = _real(self.user_dir) if self.user_dir is not None else None

        def add(folder_path: Path, root: Path, folder: str, shipped: bool) -> None:
            for p in sorted(folder_path.glob("*.toml")):
                real = _real(p)
                if real is None or not real.is_file() or not real.is_relative_to(root):
                    continue
                if is_scenario_name(p.stem) and p.stem not in out:
                    out[p.stem] = Entry(p.stem, real, folder, shipped)

        if shipped_root is not None:
            add(self.shipped_dir, shipped_root, "", True)
            subs = sorted(q for q in self.shipped_dir.iterdir() if q.is_dir()) if subfolders else []
            for sub in subs:
                real_sub = _real(sub)
                if real_sub is None or not real_sub.is_relative_to(shipped_root):
                    continue
                if user_root is not None and real_sub == user_root:
                    continue
                add(sub, real_sub, sub.name, True)
        if user_root is not None and self.user_dir is not None:
            add(self.user_dir, user_root, USER_TAG, False)
        return list(out.values())

    def check_name(self, name: str, field: str = "name") -> str:
        """The name's stem; ScenarioError naming the field when it is not a plain name."""
        if not is_scenario_name(name):
            shown = repr(name) if len(repr(name)) <= 80 else repr(name)[:77] + "..."
            raise ScenarioError([f"{field}: {shown} is not a scenario name (allowed: {NAME_RULE})"])
        return name.removesuffix(".toml")

    def find(self, name: str, field: str = "name") -> Entry | None:
        """The entry of that name (with or without .toml), or None; ScenarioError when it is
        not a plain scenario name at all."""
        stem = self.check_name(name, field)
        return next((e for e in self.entries() if e.name == stem), None)

    def by_label(self, label: str) -> Entry:
        """The entry the panel lists under that label; ScenarioError when there is none."""
        for e in self.entries(subfolders=False):
            if e.label == label:
                return e
        raise ScenarioError([f"scenario {label!r}: not in the library"])

    def load(self, label: str) -> Scenario:
        """Load and validate the scenario the panel lists under that label."""
        return load_scenario(self.by_label(label).path)

    def resolve(self, ref: str) -> Path:
        """A command-line scenario reference: a file path, a path under the shipped folder
        (e.g. calibration/cal_085t_comfortable), or a name in the library."""
        p = Path(ref)
        if p.exists():
            return p
        root = _real(self.shipped_dir)
        for cand in (self.shipped_dir / ref, self.shipped_dir / f"{ref}.toml"):
            real = _real(cand)
            if (
                root is not None
                and real is not None
                and real.is_relative_to(root)
                and real.is_file()
            ):
                return cand
        entry = self.find(ref, "scenario") if is_scenario_name(ref) else None
        if entry is None:
            raise ScenarioError(
                [
                    f"scenario {ref!r}: no such file, and no scenario of that name in {self.shipped_dir}"
                ]
            )
        return entry.path

    def check_new_name(self, name: str) -> str:
        """A valid new file name for the user folder, or ScenarioError naming the rule."""
        name = name.strip().removesuffix(".toml")
        if not is_scenario_name(name):
            raise ScenarioError(
                [
                    f"name: {name!r} is not a valid scenario name "
                    "(allowed: 1 to 60 letters, digits, '_', '-', '.', starting with a letter or digit)"
                ]
            )
        if any(e.shipped and e.name.lower() == name.lower() for e in self.entries(False)):
            raise ScenarioError(
                [
                    f"name: {name!r} is a shipped scenario; shipped files are not overwritten, choose another name"
                ]
            )
        return name

    def save(self, sc: Scenario, name: str, overwrite: bool = False) -> Path:
        """Write a scenario to the user folder atomically; refuses to replace a file unless asked."""
        if self.user_dir is None:
            raise ScenarioError(["name: this library has no user folder to save to"])
        name = self.check_new_name(name)
        path = self.user_dir / f"{name}.toml"
        if path.exists() and not overwrite:
            raise ScenarioError(
                [f"name: {name!r} exists in {self.user_dir}; tick 'overwrite' to replace it"]
            )
        text = scenario_toml(sc.model_copy(update={"name": name}))
        self.user_dir.mkdir(parents=True, exist_ok=True)
        write_file_atomic(path, text)
        return path

    def free_name(self, base: str) -> str:
        """A name not yet taken in the panel's list: base, base_2, base_3, ..."""
        taken = {e.name.lower() for e in self.entries(False)}
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", base)[:50] or "scenario"
        if stem.lower() not in taken:
            return stem
        k = 2
        while f"{stem}_{k}".lower() in taken:
            k += 1
        return f"{stem}_{k}"

    def fitting_set(
        self, folder: Path, aircraft: str, style: str, pattern: str = "*.toml"
    ) -> list[Scenario]:
        """The scenarios of a folder flown by this aircraft with this procedure."""
        out = []
        for p in sorted(folder.glob(pattern)):
            sc = load_scenario(p)
            if (sc.aircraft, sc.procedure.style) == (aircraft, style):
                out.append(sc)
        return out
