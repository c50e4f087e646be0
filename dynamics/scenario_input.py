"""Reading scenarios: TOML files, dicts, dotted overrides, with one message per problem.

Every entry point (command line, browser panel, HTTP API, campaign workers) builds its
scenario through `scenario_from_dict`; a problem is reported as the field, the value given
and what is allowed, all at once.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from dynamics.scenario import Scenario, type_problems
from dynamics.scenario_fields import allowed_keys, field_range


class ScenarioError(Exception):
    """Bad scenario input; carries one message per problem."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems

    def __reduce__(self) -> tuple[type[ScenarioError], tuple[list[str]]]:
        """Pickled with its list of problems (a campaign or accuracy worker's error reaches the
        parent as it was raised, not as one string taken letter by letter)."""
        return (ScenarioError, (self.problems,))


def _fmt_loc(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc) if loc else "(scenario)"


def format_validation_error(err: ValidationError) -> list[str]:
    """One human message per problem: the field, the value given, what is allowed."""
    out: list[str] = []
    for e in err.errors():
        loc = _fmt_loc(tuple(e["loc"]))
        given = e.get("input")
        msg = e["msg"].removeprefix("Value error, ")
        allowed = ""
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
            keys = allowed_keys(tuple(e["loc"]))
            allowed = f" (allowed keys here: {', '.join(keys)})" if keys else ""
        elif not e["loc"] and e["type"] == "value_error":
            # a scenario-level check: its message already names field, value and range
            out.extend(m for m in msg.split("\n") if m)
            continue
        else:
            rng = field_range(tuple(e["loc"]))
            if rng is not None:
                allowed = f" (allowed: {rng[0]} to {rng[1]})"
        if isinstance(given, dict):  # a check of a whole table: its message names the fields
            out.append(f"{loc}: {msg}{allowed}")
        else:
            out.append(f"{loc}: {msg}; given {given!r}{allowed}")
    return out


def get_dotted(data: dict[str, Any], key: str) -> Any:
    """The value at a dotted key of a nested dict, or None."""
    cur: Any = data
    for p in key.split("."):
        if not isinstance(cur, dict) or p not in cur:
            return None
        cur = cur[p]
    return cur


def set_dotted(data: dict[str, Any], key: str, value: Any, remove_none: bool = False) -> None:
    """Set a dotted key of a raw scenario dict in place. With remove_none, None removes the key
    (the model's default applies: how the panel clears a value); otherwise None is a value
    like any other (an optional field's "not set"). ScenarioError when a part of the key is a
    value, not a table."""
    parts = key.split(".")
    cur = data
    for p in parts[:-1]:
        nxt = cur.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ScenarioError([f"{key}: {p} is not a table"])
        cur = nxt
    if value is None and remove_none:
        cur.pop(parts[-1], None)
    else:
        cur[parts[-1]] = value


def parse_set_value(text: str) -> Any:
    """Parse a --set value: TOML scalar syntax (numbers, true/false, quoted strings), else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply KEY=VALUE dotted overrides to a raw scenario dict (in place, returned)."""
    problems = []
    for item in overrides:
        if "=" not in item:
            problems.append(f"--set {item!r}: expected KEY=VALUE")
            continue
        key, text = item.split("=", 1)
        key = key.strip()
        if not key:
            problems.append(f"--set {item!r}: empty key")
            continue
        try:
            value = parse_set_value(text.strip())
        except ValueError:  # e.g. an integer of more digits than Python converts
            problems.append(
                f"{key}: not a usable number (given "
                f"{len(text.strip())} characters; allowed: at most {sys.get_int_max_str_digits()} "
                "digits)"
            )
            continue
        try:
            set_dotted(data, key, value)
        except ScenarioError as exc:
            problems.extend(exc.problems)
    if problems:
        raise ScenarioError(problems)
    return data


def derive(sc: Scenario, changes: dict[str, Any]) -> Scenario:
    """A validated copy of a scenario with dotted-key changes, e.g. {"failure.engine": 1}."""
    data = sc.model_dump(mode="python")
    for k, v in changes.items():
        set_dotted(data, k, v)
    return scenario_from_dict(data)


def scenario_from_dict(data: dict[str, Any]) -> Scenario:
    """Validate a raw dict into a Scenario, raising ScenarioError with one message per problem."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        problems = format_validation_error(err)
        # the type checks run only on a valid model: add theirs so all problems show at once
        named = {q.split(":", 1)[0] for q in problems}
        problems.extend(q for q in type_problems(data) if q.split(":", 1)[0] not in named)
        raise ScenarioError(problems) from None


def load_scenario_dict(path: Path) -> dict[str, Any]:
    """Read a TOML scenario file into a raw dict, raising ScenarioError when unreadable or not TOML."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError([f"{path}: cannot read: {exc.strerror}"]) from None
    except UnicodeDecodeError:
        raise ScenarioError([f"{path}: not a UTF-8 text file"]) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{path}: not valid TOML: {exc}"]) from None


def load_scenario(path: Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override and validate a scenario file."""
    data = load_scenario_dict(path)
    return scenario_from_dict(apply_overrides(data, overrides or []))
