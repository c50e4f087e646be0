"""The scenario model's declarations read back: each field's bounds and vocabulary.

The panel's ranges and dropdowns, the command line's choices, the campaign's clamps and the
messages of bad input all come from here, so that a bound or a word is written once, in
`dynamics.scenario`.
"""

from __future__ import annotations

import types
import typing
from typing import Any, Literal

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from dynamics.scenario import Scenario


def _field(loc: tuple[Any, ...], root: type[BaseModel] | None = None) -> FieldInfo | None:
    """The declaration of a (dotted) field of a model, or None."""
    cls: Any = root or Scenario
    info = None
    for part in loc:
        fields = getattr(cls, "model_fields", None)
        if not fields or part not in fields:
            return None
        info = fields[part]
        cls = _model_of(info.annotation)
    return info


def _model_of(annotation: Any) -> Any:
    """The model class inside an optional table's annotation (`RandomFactor | None`), else the
    annotation itself."""
    models = [
        a for a in typing.get_args(annotation) if isinstance(a, type) and issubclass(a, BaseModel)
    ]
    return models[0] if len(models) == 1 else annotation


def field_range(
    loc: tuple[Any, ...], root: type[BaseModel] | None = None
) -> tuple[Any, Any] | None:
    """The (low, high) bounds declared on a scenario field, or None."""
    info = _field(loc, root)
    if info is None:
        return None
    lo = hi = None
    for m in info.metadata:
        if hasattr(m, "ge"):
            lo = m.ge
        elif hasattr(m, "gt"):
            lo = f">{m.gt}"
        if hasattr(m, "le"):
            hi = m.le
        elif hasattr(m, "lt"):
            hi = f"<{m.lt}"
    return (lo, hi) if lo is not None or hi is not None else None


def bounds(key: str) -> tuple[float, float]:
    """The numeric (low, high) bounds of a dotted scenario key; KeyError if it has none."""
    rng = field_range(tuple(key.split(".")))
    if rng is None or not all(isinstance(v, int | float) for v in rng):
        raise KeyError(f"{key}: no numeric bounds declared")
    return float(rng[0]), float(rng[1])


def clamp(key: str, value: float) -> float:
    """A value held inside the bounds of a dotted scenario key."""
    lo, hi = bounds(key)
    return min(hi, max(lo, value))


def literal_values(annotation: Any) -> tuple[str, ...]:
    """The words of a Literal annotation (an optional one too), else ()."""
    if typing.get_origin(annotation) is Literal:
        return tuple(str(a) for a in typing.get_args(annotation))
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        for arg in typing.get_args(annotation):
            words = literal_values(arg)
            if words:
                return words
    return ()


def choices(key: str, root: type[BaseModel] | None = None) -> tuple[str, ...]:
    """The vocabulary of a dotted field (its Literal's words); KeyError if it has none."""
    info = _field(tuple(key.split(".")), root)
    words = literal_values(info.annotation) if info is not None else ()
    if not words:
        raise KeyError(f"{key}: not a field with a vocabulary")
    return words


def allowed_keys(loc: tuple[Any, ...]) -> list[str]:
    """The keys of the table that holds the last part of loc (for 'unknown key' messages)."""
    cls: Any = Scenario
    for part in loc[:-1]:
        fields = getattr(cls, "model_fields", None)
        if not fields or part not in fields:
            return []
        cls = fields[part].annotation
    return list(getattr(cls, "model_fields", {}))
