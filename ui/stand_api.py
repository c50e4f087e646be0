"""What a browser's panel uses of the stand (ui/stand.py's `StandServer`), as a protocol: the
panel (ui/client_view.py) depends on this, not on the server that owns the panels."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from dynamics.scenario import Scenario
from services.library import ScenarioLibrary
from services.session import LiveRun, StandSession
from ui.fields import Draft, FieldSpec
from ui.operator_role import OperatorRole
from ui.stats_panel import StatsController
from ui.units import System


class PanelView(Protocol):
    """What a browser's panel uses of another browser's panel: its throttle slider (pilot
    mode keeps every panel's throttle at the trainee's)."""

    throttle: Any


class Stand(Protocol):
    """What a browser's panel uses of the stand (ui/stand.py's `StandServer`)."""

    loaded_name: str
    replay_t: float | None  # None: live; else the replayed run's time, s
    replay_playing: bool

    @property
    def role(self) -> OperatorRole:
        """Which browser operates."""

    @property
    def session(self) -> StandSession:
        """The live session running the takeoffs."""

    @property
    def library(self) -> ScenarioLibrary | None:
        """The scenario files (shipped and the user's), if any."""

    @property
    def stats(self) -> StatsController:
        """The Statistics tab's campaigns."""

    @property
    def fields(self) -> list[FieldSpec]:
        """The Scenario tab's controls, in their order."""

    @property
    def draft(self) -> Draft:
        """The scenario being edited, with its problems."""

    @property
    def job_text(self) -> str:
        """The coefficient search's message."""

    @property
    def views(self) -> Mapping[int, PanelView]:
        """Every connected browser's panel by client id."""

    def debrief_lines(self, system: System) -> list[str]:
        """The last pilot-mode run's debrief, as sentences for the trainee in a browser's units."""

    def start(self, manual: bool = False) -> str:
        """Start a run of the draft; an error message when it cannot start ("" when started)."""

    def replay_run(self) -> LiveRun | None:
        """The run a replay shows."""

    def edit(self, spec: FieldSpec, value: Any) -> None:
        """Apply one control's value to the draft and validate it."""

    def set_draft(self, sc: Scenario, name: str | None = None) -> None:
        """Replace the draft by a scenario."""

    def refresh_file_lists(self) -> None:
        """Show the library's present files in every panel."""

    def start_search(self, kind: str) -> None:
        """Start a coefficient search on the draft in the background."""
