"""Pilot mode: a trainee's controls of the ground run, handed to the automation.

The throttle acts at once (the automation slews the lever at the procedure's rate); rotate
and reject are orders taken at the next control step, each logged as an event where it was
taken. Centreline keeping stays automatic, and after lift-off the automation flies.
"""

from __future__ import annotations

import math

from dynamics.model import State
from dynamics.pilot import MANUAL_RELEASE_LEVER, Phase, Pilot
from dynamics.recording import EventLog


class TraineeControls:
    """A trainee's throttle, rotate and reject, for the automation of one run."""

    def __init__(self, pilot: Pilot) -> None:
        self.pilot = pilot
        self.orders: list[str] = []  # for the next control step

    def throttle(self, fraction: float) -> None:
        """The throttle lever, fraction 0..1 of takeoff thrust (clipped)."""
        f = float(fraction)
        if not math.isfinite(f):
            raise ValueError(f"trainee_throttle: {fraction!r} is not a number in 0..1")
        self.pilot.manual_lever = min(1.0, max(0.0, f))

    def rotate(self, running: bool) -> bool:
        """Rotate at the next control step; True if taken (running, on the roll, no reject
        ordered, not yet rotating)."""
        p = self.pilot
        ok = (
            running
            and "rotate" not in self.orders
            and p.phase == Phase.ROLL
            and p.reject_at_s is None
            and p.rotate_at_s is None
        )
        if ok:
            self.orders.append("rotate")
        return ok

    def reject(self, running: bool, airborne_once: bool) -> bool:
        """Reject at the next control step; True if taken (running, still on the ground, no
        reject ordered)."""
        p = self.pilot
        ok = (
            running
            and "reject" not in self.orders
            and not airborne_once
            and p.phase in (Phase.HOLD, Phase.ROLL, Phase.ROTATE)
            and p.reject_at_s is None
        )
        if ok:
            self.orders.append("reject")
        return ok

    def hand_over(self, st: State, log: EventLog) -> None:
        """Hand the orders to the automation and log them at this state."""
        p = self.pilot
        if (
            p.manual
            and p.manual_lever >= MANUAL_RELEASE_LEVER
            and "trainee_throttle" not in log.seen
        ):
            log.log("trainee_throttle", st)
        for order in self.orders:
            if order == "rotate" and p.order_rotate(st.t_s):
                log.log("trainee_rotate", st)
            elif order == "reject" and p.order_reject(st.t_s):
                log.log("trainee_reject", st)
        self.orders.clear()
