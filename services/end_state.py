"""How a run ended, in words: the annunciator's headline, the after-run outcome, the debrief's
outcome line and the outcome's own marker on the profile (SI inside; the words take the
display's units through the `speed` and `length` writers they are given).

A display matter: it reads a run's summary (`dynamics.takeoff.TakeoffSim.summary`, its
outcome and events) and where the run stopped; it changes no outcome and no advisory code.
Who rejected comes from the events: `trainee_reject` is the pilot's, a `reject` after an
`engine_failure` the automation's answer to it, any other `reject` the scenario's speed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

Writer = Callable[[float], str]

REJECTED_BY_PILOT = "the pilot"
REJECTED_BY_FAILURE = "engine failure"
REJECTED_BY_SCENARIO = "scenario"

PHRASE = {
    "cleared": "takeoff completed, the obstacle cleared",
    "obstacle_strike": "the aircraft struck the obstacle",
    "overrun": "still on the ground at the runway end",
    "rejected_stopped": "rejected takeoff",
    "rejected_overrun": "rejected takeoff, ran off the end of the stopway",
    "diverged": "the run diverged (loss of control or simulation stop)",
    "runway_excursion": "ran off the side of the runway",
    "timeout": "no outcome within the time limit",
}
"""The debrief's plain words for the outcomes of dynamics.recording.OUTCOMES."""
WORD = {
    "cleared": "CLEARED",
    "obstacle_strike": "OBSTACLE STRIKE",
    "overrun": "OVERRUN",
    "diverged": "RUN DIVERGED",
    "runway_excursion": "RUNWAY EXCURSION",
    "timeout": "NO OUTCOME",
}
"""The annunciator's word for the outcomes that are not a reject."""
SEVERITY = {
    "cleared": "ok",
    "rejected_stopped": "stopped",
    "timeout": "none",
}
"""How the annunciator colours an outcome: ok, stopped, none, bad (the rest)."""


def rejected_by(event_names: Iterable[str]) -> str:
    """Who rejected, from a run's event names so far: the pilot, the engine failure (the
    automation's answer to it), the scenario's reject speed, or "" (no reject)."""
    names = set(event_names)
    if "trainee_reject" in names:
        return REJECTED_BY_PILOT
    if "reject" not in names:
        return ""
    return REJECTED_BY_FAILURE if "engine_failure" in names else REJECTED_BY_SCENARIO


def reject_word(by: str, done: bool = True) -> str:
    """The annunciator's word for a reject by whom (`rejected_by`): "REJECTED BY THE PILOT",
    "REJECTED (engine failure)"; "REJECT ..." while still stopping (done False)."""
    head = "REJECTED" if done else "REJECT"
    if by == REJECTED_BY_PILOT:
        return f"{head} BY THE PILOT"
    if by == REJECTED_BY_FAILURE:
        return f"{head} (engine failure)"
    return f"{head} (scenario's reject speed)" if by else head


@dataclass(frozen=True)
class EndState:
    """How a run ended (SI): its outcome, who rejected, where its marker goes and the figures
    its words are made of."""

    outcome: str
    by: str  # who rejected ("" without a reject; see rejected_by)
    reason: str  # the simulation's own outcome reason (SI sentence)
    x_m: float  # the marker's point along the runway: the strike, the stop, the excursion
    h_m: float  # the marker's true height above the runway (the obstacle top for a strike)
    x_final_m: float  # where the aircraft was when the run ended
    stopped: bool  # it came to a stop (a reject's "stopped" event)
    cas_final_mps: float
    clearance_m: float | None  # above the obstacle top (negative: below)
    tora_m: float
    asda_m: float

    @property
    def severity(self) -> str:
        """ok (cleared), stopped (a reject that stopped in the ASDA), none (no outcome) or bad."""
        return SEVERITY.get(self.outcome, "bad")

    @property
    def word(self) -> str:
        """The annunciator's word ("OBSTACLE STRIKE", "REJECTED BY THE PILOT", ...)."""
        if self.outcome == "rejected_stopped":
            return reject_word(self.by)
        if self.outcome == "rejected_overrun":
            return f"{reject_word(self.by)}, OVERRUN"
        return WORD.get(self.outcome, self.outcome.replace("_", " ").upper())

    def phrase(self) -> str:
        """The debrief's words for the outcome ("rejected takeoff by the pilot", ...)."""
        text = PHRASE.get(self.outcome, self.outcome.replace("_", " "))
        if self.outcome.startswith("rejected_") and self.by:
            who = "by the pilot" if self.by == REJECTED_BY_PILOT else f"({self.by})"
            text = text.replace("rejected takeoff", f"rejected takeoff {who}", 1)
        return text

    def _where(self, x_m: float, length: Writer) -> str:
        """Where a point lies against the runway end (and the stopway's, when there is one)."""
        if x_m <= self.tora_m:
            return f"{length(self.tora_m - x_m)} before the runway end"
        text = f"{length(x_m - self.tora_m)} past the runway end"
        if self.asda_m > self.tora_m + 1.0:
            text += ", on the stopway" if x_m <= self.asda_m else ", past the stopway"
        return text

    def detail(self, speed: Writer, length: Writer) -> str:
        """What happened, in the given units ("26 m below the obstacle top", "stopped at
        1840 m, 260 m before the runway end", ...); "" when there is nothing to add."""
        o, c = self.outcome, self.clearance_m
        if o == "cleared":
            return "" if c is None else f"obstacle passed {length(c)} above"
        if o == "obstacle_strike":
            return "" if c is None else f"{length(-c)} below the obstacle top"
        if o.startswith("rejected_"):
            verb = "stopped at" if self.stopped else "still moving at"
            return f"{verb} {length(self.x_m)}, {self._where(self.x_m, length)}"
        if o == "runway_excursion":
            return f"left the runway side at {length(self.x_m)}"
        if o == "overrun":
            return f"on the ground at the runway end at {speed(max(self.cas_final_mps, 0.0))}"
        return self.reason

    def text(self, speed: Writer, length: Writer) -> str:
        """The annunciator's line: the word, then what happened ("OBSTACLE STRIKE — 26 m
        below the obstacle top")."""
        d = self.detail(speed, length)
        return f"{self.word} \u2014 {d}" if d else self.word

    def sentence(self, speed: Writer, length: Writer) -> str:
        """The debrief's outcome line ("Outcome: rejected takeoff by the pilot (stopped at
        ...)." )."""
        d = self.detail(speed, length)
        return f"Outcome: {self.phrase()}" + (f" ({d})." if d else ".")

    def label(self, length: Writer) -> str:
        """The marker's short label on the profile ("STRIKE 26 m below", "STOPPED 1840 m")."""
        o, c = self.outcome, self.clearance_m
        if o == "cleared":
            return "CLEARED" if c is None else f"CLEARED +{length(c)}"
        if o == "obstacle_strike":
            return "STRIKE" if c is None else f"STRIKE {length(-c)} below"
        if o == "rejected_stopped":
            return f"STOPPED {length(self.x_m)}"
        if o == "rejected_overrun":
            return f"OVERRUN {length(self.x_m)}"
        if o == "runway_excursion":
            return f"EXCURSION {length(self.x_m)}"
        return self.word


def end_state(
    summary: dict[str, Any],
    tora_m: float,
    asda_m: float,
    x_final_m: float,
    cas_final_mps: float = 0.0,
) -> EndState:
    """How a run ended, from its summary, its runway (TORA and ASDA ends, m from the brake
    release) and where the aircraft was at the end (x, m; CAS, m/s)."""
    events = list(summary.get("events") or [])
    names = [str(e["name"]) for e in events]
    outcome = str(summary.get("outcome") or "")
    clearance = summary.get("obstacle_clearance_m")
    clearance = None if clearance is None else float(clearance)
    x_obs = summary.get("x_obstacle_m")
    x_m, h_m = float(x_final_m), 0.0
    if outcome in ("cleared", "obstacle_strike") and x_obs is not None and clearance is not None:
        obstacle = next((e for e in events if e["name"] == "obstacle"), None)
        x_m = float(x_obs)
        h_m = float(obstacle["h_m"]) if obstacle is not None else 0.0
    stop = next((e for e in events if e["name"] == "stopped"), None)
    if outcome.startswith("rejected_") and stop is not None:
        x_m = float(stop["x_m"])
    return EndState(
        outcome=outcome,
        by=rejected_by(names),
        reason=str(summary.get("outcome_reason") or ""),
        x_m=x_m,
        h_m=h_m,
        x_final_m=float(x_final_m),
        stopped=stop is not None,
        cas_final_mps=float(cas_final_mps),
        clearance_m=clearance,
        tora_m=float(tora_m),
        asda_m=float(asda_m),
    )
