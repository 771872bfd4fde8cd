"""Live playback timing (with an injected clock: nothing sleeps) and the frames it shows."""

from __future__ import annotations

import numpy as np
import pytest
from test_viewer_scene import synthetic_result

from smc_mm.errors import ConfigError

pytest.importorskip("meshcat")


class FakeClock:
    """A wall clock that advances only when the player sleeps, plus a fixed cost per tick."""

    def __init__(self, tick_cost: float = 0.0) -> None:
        self.now = 100.0
        self.tick_cost = tick_cost
        self.sleeps: list[float] = []

    def clock(self) -> float:
        return self.now

    def sleep(self, dt: float) -> None:
        assert dt >= 0.0
        self.sleeps.append(dt)
        self.now += dt + self.tick_cost


class Recorder:
    """Wraps a Replayer's show_frame to log the frames shown."""

    def __init__(self, player) -> None:
        self.shown: list[int] = []
        show = player.show_frame

        def logged(k: int) -> None:
            self.shown.append(k)
            show(k)

        player.show_frame = logged


@pytest.fixture()
def player():
    from smc_mm.viewer import Replayer
    from smc_mm.viewer.recorder import recording_visualizer

    return Replayer(synthetic_result(), recording_visualizer(), fps=25.0)


@pytest.mark.parametrize("speed", [1.0, 2.0, 0.5])
def test_play_shows_the_sample_due_at_each_tick(player, speed):
    """Tick n shows the sample at simulated time n * speed / fps, ending on the final sample."""
    fake, log = FakeClock(), Recorder(player)
    ticks = player.play(speed=speed, clock=fake.clock, sleep=fake.sleep)
    span = player.duration  # 2 s at dt = 0.01
    n_ticks = int(np.floor(span / speed * 25.0 + 1e-9)) + 1
    expected = [min(int(round(n * speed / 25.0 / 0.01)), 200) for n in range(n_ticks)]
    if expected[-1] != 200:
        expected.append(200)
    assert log.shown == expected
    assert ticks == len(expected)
    assert player.current == 200


def test_slow_viewer_drops_samples_instead_of_lagging(player):
    """When a tick costs more than 1/fps, the player skips ahead to the sample now due."""
    fake, log = FakeClock(tick_cost=0.1), Recorder(player)
    player.play(speed=1.0, clock=fake.clock, sleep=fake.sleep)
    shown = np.array(log.shown)
    assert shown[-1] == 200 and np.all(np.diff(shown) > 0)
    assert len(shown) < 25  # 2 s at 0.14 s per tick, not 51 ticks


def test_loop_starts_over_until_interrupted(player):
    """With loop=True the result plays again from its start; Ctrl-C ends it."""
    fake, log = FakeClock(), Recorder(player)

    def sleep(dt: float) -> None:
        if log.shown.count(0) >= 3:
            raise KeyboardInterrupt
        fake.sleep(dt)

    with pytest.raises(KeyboardInterrupt):
        player.play(loop=True, clock=fake.clock, sleep=sleep)
    assert log.shown.count(200) == 2 and log.shown.count(0) == 3


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan")])
def test_bad_speed_is_rejected(player, speed):
    """Speed must be positive and finite."""
    with pytest.raises(ConfigError, match="speed must be a positive"):
        player.play(speed=speed, clock=FakeClock().clock, sleep=FakeClock().sleep)


def test_show_time_picks_the_sample_at_or_before(player):
    """show_time(t) shows the last sample with t_k <= t, clamped to the run."""
    assert player.show_time(0.505) == 50
    assert player.show_time(-3.0) == 0
    assert player.show_time(99.0) == 200
    with pytest.raises(ConfigError, match="frame 201 out of range 0..200"):
        player.show_frame(201)
