"""Reading scenarios: TOML files, dicts, dotted overrides, with one message per problem.

Every entry point (command line, browser panel, HTTP API, campaign workers) builds its
scenario through `scenario_from_dict`; a problem is reported as the field, the value given
and what is allowed, all at once.
"""

from __future__ import annotations

import os
import re
import stat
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
        if len(problems) > MAX_PROBLEMS:
            more = len(problems) - MAX_PROBLEMS
            problems = [*problems[:MAX_PROBLEMS], f"(scenario): and {more} more problems"]
        raise ScenarioError(problems) from None


MAX_SCENARIO_BYTES = 1 << 20
"""The largest scenario file read, bytes (1 MiB; the shipped ones are under 4 KiB)."""
MAX_SCENARIO_DEPTH = 8
"""The deepest nesting of tables and arrays in a scenario file (the model's is 3:
expect.x_tvv_m.min)."""
MAX_SCENARIO_ITEMS = 5000
"""The most values and tables in a scenario file (a complete scenario with every [expect]
bound holds under 400)."""
MAX_PROBLEMS = 50
"""The most problems reported for one scenario; the rest counted in one more line."""

_DEEP_KEY = re.compile(
    r"^[ \t]*\[*[ \t]*[\w-]+([ \t]*\.[ \t]*[\w-]+){" + str(MAX_SCENARIO_DEPTH) + ",}",
    re.MULTILINE,
)
"""A dotted key (or table header) of more parts than the nesting allows: refused before the
TOML reader, whose time grows with the square of a key's parts."""

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _not_regular(path: Path, mode: int) -> ScenarioError:
    kind = next((k for test, k in _KINDS if test(mode)), "not a regular file")
    return ScenarioError([f"{path}: {kind}, not a scenario file (allowed: a regular TOML file)"])


def read_scenario_text(path: Path, folder: Path | None = None) -> str:
    """A scenario file's text, refused (ScenarioError naming the file) when it is not a regular
    file, a symlink out of its folder (the link's own, unless folder is given), larger than
    MAX_SCENARIO_BYTES or not UTF-8; never blocks on a FIFO or reads a device."""
    try:
        if stat.S_ISLNK(os.lstat(path).st_mode):
            home = (folder or path.absolute().parent).resolve()
            real = path.resolve(strict=True)
            if not real.is_relative_to(home):
                raise ScenarioError(
                    [f"{path}: a symlink out of its folder, to {real} (allowed: a file in {home})"]
                )
        st = os.stat(path)
    except RuntimeError:
        raise ScenarioError([f"{path}: a symlink loop"]) from None
    except OSError as exc:
        raise ScenarioError([f"{path}: cannot read: {exc.strerror}"]) from None
    if not stat.S_ISREG(st.st_mode):
        raise _not_regular(path, st.st_mode)
    too_big = ScenarioError(
        [
            f"{path}: larger than a scenario file may be (allowed: at most {MAX_SCENARIO_BYTES} bytes)"
        ]
    )
    if st.st_size > MAX_SCENARIO_BYTES:
        raise too_big
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY)
    except OSError as exc:
        raise ScenarioError([f"{path}: cannot read: {exc.strerror}"]) from None
    try:
        mode = os.fstat(fd).st_mode  # what was opened, had the path changed since the stat
        if not stat.S_ISREG(mode):
            raise _not_regular(path, mode)
        chunks: list[bytes] = []
        size = 0
        while size <= MAX_SCENARIO_BYTES and (chunk := os.read(fd, 1 << 16)):
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise ScenarioError([f"{path}: cannot read: {exc.strerror}"]) from None
    finally:
        os.close(fd)
    if size > MAX_SCENARIO_BYTES:  # grown since the stat
        raise too_big
    try:
        return b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError([f"{path}: not a UTF-8 text file"]) from None


def toml_shape(data: Any) -> tuple[int, int]:
    """How deep tables and arrays nest in parsed TOML (a scalar: 0) and how many values and
    tables it holds, without recursion (stopping once past either limit)."""
    deepest, items, stack = 0, 0, [(data, 0)]
    while stack:
        v, d = stack.pop()
        items += 1
        if items > MAX_SCENARIO_ITEMS or d > MAX_SCENARIO_DEPTH:
            return max(deepest, d), items
        if isinstance(v, dict | list):
            deepest = max(deepest, d + 1)
            stack.extend((x, d + 1) for x in (v.values() if isinstance(v, dict) else v))
    return deepest, items


def load_scenario_dict(path: Path, folder: Path | None = None) -> dict[str, Any]:
    """Read a TOML scenario file into a raw dict, raising ScenarioError naming the file when it
    cannot be read (read_scenario_text), is not TOML, nests deeper than MAX_SCENARIO_DEPTH or
    holds more than MAX_SCENARIO_ITEMS keys and values."""
    text = read_scenario_text(path, folder)
    deep = ScenarioError(
        [f"{path}: nested too deeply (allowed: at most {MAX_SCENARIO_DEPTH} levels of tables)"]
    )
    many = ScenarioError(
        [f"{path}: too many keys and values (allowed: at most {MAX_SCENARIO_ITEMS})"]
    )
    if _DEEP_KEY.search(text):  # both before the reader, whose time they would blow up
        raise deep
    if text.count("=") + text.count(",") > MAX_SCENARIO_ITEMS:
        raise many
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError([f"{path}: not valid TOML: {exc}"]) from None
    except RecursionError:
        raise deep from None
    depth, items = toml_shape(data)
    if depth > MAX_SCENARIO_DEPTH:
        raise deep
    if items > MAX_SCENARIO_ITEMS:
        raise many
    return data


def load_scenario(path: Path, overrides: list[str] | None = None) -> Scenario:
    """Load, override and validate a scenario file."""
    data = load_scenario_dict(path)
    return scenario_from_dict(apply_overrides(data, overrides or []))
