"""The API's scenario calls: the library's scenarios by name (a name never becomes a path).

No `from __future__ import annotations`: FastAPI reads the routes' annotations at run time,
and they name this module's limits.
"""

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException
from fastapi import Path as PathParam

from api.context import ApiContext
from api.errors import BadInputError, error_responses
from dynamics.scenario_input import ScenarioError, load_scenario_dict, scenario_from_dict
from services.library import NAME_RE, NAME_RULE
from services.output import jsonable

SCENARIO_REF_RE = NAME_RE.pattern.removesuffix("$") + r"(\.toml)?$"
"""A scenario name in a path, as the library enforces it: its documented pattern and length."""


def scenario_routes(ctx: ApiContext) -> APIRouter:
    """GET /scenarios, /scenarios/{name}."""
    r = APIRouter()
    library = ctx.library

    @r.get("/scenarios", summary="Shipped and user scenarios by name")
    def list_scenarios() -> dict[str, Any]:
        """The scenario names a run or campaign may name."""
        return {
            "scenarios": [
                {"name": e.name, "folder": e.folder, "shipped": e.shipped}
                for e in library.entries()
            ]
        }

    @r.get("/scenarios/{name}", responses=error_responses(404, 422))
    def get_scenario(
        name: Annotated[
            str,
            PathParam(
                pattern=SCENARIO_REF_RE,
                description=f"a scenario name: {NAME_RULE} (with or without .toml)",
            ),
        ],
    ) -> dict[str, Any]:
        """A scenario by name: its validated content (or the file's problems) and [expect]."""
        try:
            entry = library.find(name)
        except ScenarioError as exc:
            raise BadInputError(exc.problems) from None
        if entry is None:
            raise HTTPException(404, f"scenario {name!r}: not in the scenarios folders")
        try:
            data = load_scenario_dict(entry.path)
        except ScenarioError:
            raise HTTPException(404, f"scenario {name!r}: the file cannot be read") from None
        expect = data.pop("expect", None)
        try:
            sc: dict[str, Any] | None = scenario_from_dict(data).model_dump(mode="json")
            problems: list[str] = []
        except ScenarioError as exc:
            sc, problems = None, exc.problems
        return jsonable(
            {
                "name": entry.name,
                "folder": entry.folder,
                "shipped": entry.shipped,
                "valid": sc is not None,
                "problems": problems,
                "scenario": sc,
                "expect": expect,
            }
        )

    return r
