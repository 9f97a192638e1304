"""One Clock drives the loop: SimClock runs as fast as the CPU allows, WallClock paces to real time."""

from __future__ import annotations

import time


class SimClock:
    """Sim time only: the loop never waits."""

    def pace(self, sim_t: float) -> None:
        pass

    def reanchor(self) -> None:
        pass


class WallClock:
    """Sleeps so sim time advances at ``time_scale`` x real time (0 = as fast as possible)."""

    def __init__(self, time_scale: float = 1.0):
        self.time_scale = time_scale
        self._wall0: float | None = None
        self._sim0 = 0.0

    def reanchor(self) -> None:
        """Forget the wall/sim pairing (after a pause), so the loop does not sprint to catch up."""
        self._wall0 = None

    def pace(self, sim_t: float) -> None:
        if self.time_scale <= 0:
            return
        now = time.monotonic()
        if self._wall0 is None:
            self._wall0, self._sim0 = now, sim_t
            return
        target = self._wall0 + (sim_t - self._sim0) / self.time_scale
        if target > now:
            time.sleep(target - now)
        elif now - target > 0.5:  # fell far behind (a slow step): re-anchor instead of sprinting
            self._wall0, self._sim0 = now, sim_t
