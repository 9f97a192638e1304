"""Smoothing of each mode's nominal control sequence after its MPPI update.

Why: the update (eq. 3) is a Boltzmann-weighted mean of white-noise perturbations; with N = 128 its
effective sample size is small, so every iteration adds noise of its own to the nominal sequence. Where
the costs barely tell samples apart (the late horizon, whose controls move only the last few states,
and the hover once a plan has reached the goal) nothing pulls that noise back out: it random-walks,
and the optimal trajectories wobble and curl at their ends (a loop of a few centimetres at 3 m is a
knot of pixels on the FPV image). A cost term cannot fix this (measured: a jerk penalty, a late-horizon
control penalty and a terminal velocity-to-go change the curl by < 15 % and a strong one breaks goal
reaching, because any cost the samples differ in also lowers the effective sample size). A local
polynomial fit over a few steps removes the noise and keeps the slow part the costs asked for; Nav2's
MPPI controller smooths its control sequence the same way (Savitzky-Golay) after each update.
"""

from __future__ import annotations

import numpy as np

from ..lazy import torch  # the fused planner uses control_smoother with no torch


def control_smoother(horizon: int, window: int, order: int) -> np.ndarray:
    """(H, H) matrix S: row t evaluates at t the least-squares polynomial of degree ``order`` fitted to
    the sequence over the ``window`` steps centred on t (shrunk at both ends, so the first and last
    steps are fitted on one side only and no step is padded with invented values). U_smooth = U S^T.
    window <= 1 gives the identity."""
    S = np.zeros((horizon, horizon))
    if window <= 1:
        return np.eye(horizon)
    half = window // 2
    for t in range(horizon):
        lo, hi = max(0, t - half), min(horizon, t + half + 1)
        x = np.arange(lo, hi) - t
        A = np.vander(x, min(order, hi - lo - 1) + 1, increasing=True)
        S[t, lo:hi] = np.linalg.pinv(A)[0]  # the fitted polynomial's value at x = 0
    return S


def smooth_nominal(U: torch.Tensor, bias: torch.Tensor, S_T: torch.Tensor) -> torch.Tensor:
    """The one step after the eq. 3 update: the sequence flown, U + bias (4, K, H), smoothed along the
    horizon by S (given transposed, (H, H)), and returned as what MPPI learns on top of the same bias:
    U' = (U + bias) S^T - bias. The bias is not smoothed away, only the update's noise. Any planner
    (the batched torch step, a fused kernel) applies exactly this after its update."""
    return torch.sub(torch.matmul(U + bias, S_T), bias)


def keep_smoothed(
    gap_smooth: np.ndarray, feasible_smooth: np.ndarray, gap_raw: np.ndarray, feasible_raw: np.ndarray, margin_m: float
) -> np.ndarray:
    """Per mode row, whether the smoothed sequence is kept (else the row goes back to the update's own):
    smoothing straightens a plan, and a straighter line can cut a corner the samples kept clear. It may
    lower the plan's smallest hull gap only while that stays at or above the nominal margin (eps_nom), and
    never turn a feasible plan infeasible; both planners apply this after rolling out both sequences."""
    floor = np.minimum(gap_raw, margin_m)
    return (gap_smooth >= floor) & (feasible_smooth | ~feasible_raw)


def raw_rows_back(plan: tuple, raw_plan: tuple, margin_m: float) -> np.ndarray:
    """The rows keep_smoothed refuses: their raw plan (states, min_gap, feasible) copied into ``plan`` in
    place; returns those rows' mask, for the planner to put their raw sequence back into U."""
    back = ~keep_smoothed(plan[1], plan[2], raw_plan[1], raw_plan[2], margin_m)
    for smoothed, raw in zip(plan, raw_plan, strict=True):
        smoothed[back] = raw[back]
    return back
