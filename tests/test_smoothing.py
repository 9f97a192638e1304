"""The smoothing of each mode's nominal sequence after its MPPI update (planning/smoothing.py)."""

import numpy as np
import pytest

from vlmppi.grounding.legibility import turning
from vlmppi.planning.smoothing import control_smoother


def test_a_local_linear_fit_keeps_lines_and_removes_alternating_noise():
    S = control_smoother(32, 9, 1)
    t = np.arange(32.0)
    ramp = 0.3 - 0.02 * t  # a linear sequence is its own least-squares line: unchanged, ends included
    assert S @ ramp == pytest.approx(ramp, abs=1e-9)
    assert S.sum(axis=1) == pytest.approx(np.ones(32))  # a constant stays that constant
    zigzag = (-1.0) ** t
    # inside, a 9-point mean of +-1 leaves 1/9; at the one-sided ends the fit leaves more, still < 1/2
    assert np.abs(S @ zigzag)[4:-4].max() == pytest.approx(1 / 9, abs=1e-9)
    assert np.abs(S @ zigzag).max() < 0.5


def test_window_one_or_zero_is_the_identity():
    assert control_smoother(16, 0, 1) == pytest.approx(np.eye(16))
    assert control_smoother(16, 1, 2) == pytest.approx(np.eye(16))


def _turning_per_metre(settings, scene, esdf, window: int) -> float:
    from vlmppi.planning.ensemble import MppiEnsemble

    settings = settings.model_copy(deep=True)
    settings.planning.smoothing_window = window
    planner = MppiEnsemble(settings.planning, settings.modes, esdf, scene.mission, settings.vehicle.radius_m, seed=3)
    x = np.array([2.0, 0.8, 1.1, 1.0, 0.0, 0.0, 0.0])  # cruising past the boxes
    turn = length = 0.0
    for i in range(80):
        plan = planner.step(x, now_s=0.05 * i)
        if i >= 30:
            for k in range(6):
                a, b = turning(plan.states[k, :, 0:3])
                turn, length = turn + a, length + b
    return turn / length


def test_smoothing_straightens_the_candidates(settings, apartment, apartment_esdf):
    """Same state, same seeds: the smoothed ensemble's optimal trajectories turn much less per metre
    (measured here: about 30 -> 9 deg/m)."""
    raw = _turning_per_metre(settings, apartment, apartment_esdf, 0)
    smooth = _turning_per_metre(settings, apartment, apartment_esdf, settings.planning.smoothing_window)
    assert smooth < 0.6 * raw, (raw, smooth)
