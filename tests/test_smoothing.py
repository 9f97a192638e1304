"""The smoothing of each mode's nominal sequence after its MPPI update (planning/smoothing.py)."""

import numpy as np
import pytest

from vlmppi.grounding.legibility import turning
from vlmppi.planning.smoothing import control_smoother, smooth_nominal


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


def test_the_default_fit_near_the_start_pinned():
    """Window 9, order 1 (the defaults), at the one-sided start. Row 0 fits a line to steps 0..4 and reads it
    at 0: x = 0..4, mean 2, Sxx = 10, w_i = 1/5 - 2 (x_i - 2) / 10 = [0.6, 0.4, 0.2, 0, -0.2]. Row 1: x = -1..4
    (the window reaches 4 steps on), mean 1.5, Sxx = 17.5, w_i = 1/6 - 1.5 (x_i - 1.5) / 17.5
    = [80, 62, 44, 26, 8, -10] / 210. Row 2: x = -2..4, mean 1, Sxx = 28,
    w_i = 1/7 - (x_i - 1) / 28 = [7, 6, 5, 4, 3, 2, 1] / 28. Row 16 (inside): the plain 9-step mean."""
    S = control_smoother(32, 9, 1)
    assert S[0, :6] == pytest.approx([0.6, 0.4, 0.2, 0.0, -0.2, 0.0], abs=1e-12)
    assert S[1, :7] == pytest.approx(np.array([80, 62, 44, 26, 8, -10, 0]) / 210, abs=1e-12)
    assert S[2, :8] == pytest.approx(np.array([7, 6, 5, 4, 3, 2, 1, 0]) / 28, abs=1e-12)
    assert S[16, 12:21] == pytest.approx(np.full(9, 1 / 9), abs=1e-12) and S[16, :12].sum() == 0
    assert S[31, 27:] == pytest.approx([-0.2, 0.0, 0.2, 0.4, 0.6], abs=1e-12)  # the mirror of row 0


def test_smooth_nominal_smooths_the_sequence_flown_and_keeps_the_bias():
    """H = 5, window 3, order 1: the ends fit a line through two points (themselves), inside a 3-step mean.
    U + bias = [0, 3, 0, 3, 0] -> [0, (0+3+0)/3, (3+0+3)/3, 1, 0] = [0, 1, 2, 1, 0]; minus the bias of 1:
    U' = [-1, 0, 1, 0, -1]. Every mode row and control channel alike (shape (4, K, H))."""
    import torch

    S_T = torch.tensor(control_smoother(5, 3, 1).T, dtype=torch.float32)
    U = torch.tensor([-1.0, 2.0, -1.0, 2.0, -1.0]).expand(4, 2, 5).clone()
    bias = torch.ones(4, 2, 5)
    out = smooth_nominal(U, bias, S_T)
    assert out.shape == (4, 2, 5)
    assert out[3, 1].tolist() == pytest.approx([-1.0, 0.0, 1.0, 0.0, -1.0], abs=1e-6)
    # a bias that is itself smooth (a line) is kept exactly: U = 0 stays 0
    ramp = torch.linspace(0.0, 2.0, 5).expand(4, 2, 5).clone()
    assert smooth_nominal(torch.zeros(4, 2, 5), ramp, S_T).abs().max() < 1e-6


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
    """Same state, same seeds: the smoothed ensemble's optimal trajectories (the default: window 9, a
    local line) turn less per metre than without (window 0). Over the language suite's frames the default
    draws 3-5 % self-intersecting candidates against 26-28 % without (README,
    benchmarks/candidate_legibility.py)."""
    raw = _turning_per_metre(settings, apartment, apartment_esdf, 0)
    smooth = _turning_per_metre(settings, apartment, apartment_esdf, 9)
    assert smooth < 0.8 * raw, (raw, smooth)


def test_smoothing_never_cuts_into_the_margin_or_makes_a_plan_infeasible():
    """keep_smoothed: a smoothed row is kept while its smallest hull gap stays at or above the nominal
    margin (or at or above the raw row's, where that was already below it), and never when it turns a
    feasible plan infeasible."""
    from vlmppi.planning.smoothing import keep_smoothed

    gap_smooth = np.array([0.40, 0.10, 0.05, 0.12, 0.30])
    gap_raw = np.array([0.50, 0.30, 0.05, 0.10, 0.35])
    feas_smooth = np.array([True, True, True, True, False])
    feas_raw = np.array([True, True, True, True, True])
    keep = keep_smoothed(gap_smooth, feas_smooth, gap_raw, feas_raw, margin_m=0.15)
    # lower but above the margin | into the margin | no lower than raw | raises a low raw | infeasible
    assert keep.tolist() == [True, False, True, True, False]
    assert keep_smoothed(np.array([0.0]), np.array([False]), np.array([0.0]), np.array([False]), 0.15).tolist() == [
        True
    ]  # both infeasible, no lower: nothing to go back to


def test_the_refused_rows_get_their_raw_plan_back():
    """raw_rows_back: the rows keep_smoothed refuses take the raw plan's states, gap and feasibility in
    place; the kept rows keep the smoothed ones; the mask names the refused rows."""
    from vlmppi.planning.smoothing import raw_rows_back

    states, raw_states = np.zeros((3, 4, 7)), np.ones((3, 4, 7))
    plan = (states, np.array([0.40, 0.05, 0.30]), np.array([True, True, False]))
    raw_plan = (raw_states, np.array([0.50, 0.30, 0.35]), np.array([True, True, True]))
    back = raw_rows_back(plan, raw_plan, margin_m=0.15)
    assert back.tolist() == [False, True, True]
    assert (states[0] == 0).all() and (states[1:] == 1).all()
    assert plan[1].tolist() == [0.40, 0.30, 0.35] and plan[2].tolist() == [True, True, True]
