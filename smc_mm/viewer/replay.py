"""Live playback of a result in a meshcat viewer, in (scaled) real time.

The playback loop shows, at each display tick, the last sample at or before the simulated time
``t_0 + speed * (wall time since start)``, ticking at ``fps`` per second of wall time, so a slow
viewer drops samples instead of falling behind.  This loop is the only place in smc_mm that
sleeps.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..errors import ConfigError, ViewerError
from .scene import ReplayScene

__all__ = ["Replayer", "replay"]


MAX_PLAYBACK_S = 86400.0
"""Longest live playback [s of wall time] ``smc-mm replay`` accepts: one day (one pass)."""


def check_playback(duration: float, speed: float) -> None:
    """Refuse a ``--speed`` whose one pass over ``duration`` [s] would outlast a day.

    Raises:
        ConfigError: the playback would take longer than :data:`MAX_PLAYBACK_S` (the message
            gives the slowest valid speed).
    """
    if duration > 0 and duration / speed > MAX_PLAYBACK_S:
        slowest = duration / MAX_PLAYBACK_S
        raise ConfigError(
            f"--speed {speed:g} would play this {duration:g} s run for {duration / speed:.3g} s "
            f"of wall time; the longest playback is {MAX_PLAYBACK_S:g} s (one day): use "
            f"--speed >= {slowest:.3g}"
        )


def check_positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ConfigError(f"{name} must be a positive finite number, got {value!r}")
    return value


class Replayer:
    """Plays a :class:`smc_mm.result.SimulationResult` in a live ``meshcat.Visualizer``.

    Args:
        result: The result to show.
        viewer: A ``meshcat.Visualizer`` connected to a server
            (e.g. :meth:`smc_mm.viewer.server.MeshcatServer.visualizer`).
        robot: Its :class:`smc_mm.robot.RobotModel` (default: ``result.rebuild_robot()``).
        fps: Display ticks per second of wall time [1/s].

    Raises:
        ConfigError: fps is not positive.
        ResultFileError: the robot cannot be rebuilt, or the result does not fit it.
        ViewerError: a visual cannot be drawn, or the viewer stopped answering.
    """

    def __init__(self, result, viewer, robot=None, fps: float = 30.0) -> None:
        self.fps = check_positive("fps", fps)
        self.result = result
        self.t = np.asarray(result.t, dtype=float)
        self.scene = self._guard(lambda: ReplayScene(viewer, result, robot))
        self.current = 0

    @staticmethod
    def _guard(action: Callable):
        import zmq

        try:
            return action()
        except zmq.ZMQError as exc:
            raise ViewerError(f"the meshcat viewer stopped answering: {exc}") from None

    @property
    def duration(self) -> float:
        """Simulated time span t[-1] - t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def index_at(self, time_s: float) -> int:
        """Index of the last sample at or before simulated time ``time_s`` [s] (clamped)."""
        k = int(np.searchsorted(self.t, time_s + 1e-12, side="right")) - 1
        return min(max(k, 0), len(self.t) - 1)

    def show_frame(self, k: int) -> None:
        """Pose the viewer at sample k (0 <= k < N)."""
        if not 0 <= k < len(self.t):
            raise ConfigError(f"frame {k} out of range 0..{len(self.t) - 1}")
        self._guard(lambda: self.scene.show(k))
        self.current = k

    def show_time(self, time_s: float) -> int:
        """Pose the viewer at simulated time ``time_s`` [s]; returns the sample index shown."""
        k = self.index_at(time_s)
        self.show_frame(k)
        return k

    def play(
        self,
        speed: float = 1.0,
        loop: bool = False,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> int:
        """Play the result from its start, ``speed`` times real time.

        Args:
            speed: Simulated seconds per wall-clock second.
            loop: Start over after the last sample, until interrupted (Ctrl-C).
            clock: Wall clock [s] (injectable for tests).
            sleep: Sleep function [s] (injectable for tests).

        Returns:
            The number of display ticks shown (the last one shows the final sample).
        """
        speed = check_positive("speed", speed)
        ticks = 0
        while True:
            start = clock()
            n = 0
            while True:
                sim_t = self.t[0] + speed * (clock() - start)
                last = sim_t >= self.t[-1]
                self.show_frame(len(self.t) - 1 if last else self.index_at(sim_t))
                ticks += 1
                if last:
                    break
                n += 1
                sleep(max(0.0, start + n / self.fps - clock()))
            if not loop:
                return ticks


def replay(
    result, viewer, speed: float = 1.0, loop: bool = False, robot=None, fps: float = 30.0
) -> Replayer:
    """Play ``result`` in ``viewer`` once (or until Ctrl-C with ``loop``); return the player."""
    player = Replayer(result, viewer, robot=robot, fps=fps)
    player.play(speed=speed, loop=loop)
    return player
