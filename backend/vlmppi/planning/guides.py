"""Every mode's guide cost in one pass over the ensemble's batch (eq. 6-10, batched over the modes).

``costs.guide_cost`` scores one mode on its own rows, term by term as the paper writes it. Called once
per mode it pays torch's fixed cost per operation (~4 us on CPU) six times over, so the ensemble uses
this instead: the terms linear in a quantity every row has (v_long, |v| and the lift
``costs.guide_offset``) are one weighted sum over the whole batch with per-mode weight tensors, and the
rest run once per run of adjacent rows that share a formula (the two hugs, the two ||e_lat||^2 modes),
on those rows only. The result equals ``costs.guide_cost(...) + costs.guide_offset(...)`` row by row
(tests/test_dynamics_costs.py pins it).
"""

from __future__ import annotations

import torch

from . import costs


def _runs(rows: list[int]) -> list[slice]:
    """Sorted row indices as slices of adjacent rows: [0, 1, 3] -> [0:2, 3:4]."""
    out: list[slice] = []
    for k in sorted(rows):
        if out and out[-1].stop == k:
            out[-1] = slice(out[-1].start, k + 1)
        else:
            out.append(slice(k, k + 1))
    return out


class EnsembleGuide:
    """J_guide (K, N, H) of K modes, row k of the batch being mode keys[k] with parameters params[k]."""

    def __init__(
        self,
        keys: list[str],
        params: list,
        v_max: list[float],
        t: torch.Tensor,
        horizon_s: float,
        m: costs.MissionTensors,
    ):
        K, H = len(keys), t.shape[0]
        per_step = lambda: torch.zeros(K, 1, H, dtype=t.dtype, device=t.device)  # noqa: E731
        per_row = lambda: torch.zeros(K, 1, 1, dtype=t.dtype, device=t.device)  # noqa: E731
        self.t, self.horizon_s, self.m = t, horizon_s, m
        self.w_vlong, self.w_speed, self.offset = per_step(), per_step(), per_step()
        self.w_axis, self.hug_ref, self.hug_side, self.w_trk, self.w_barr = (per_row() for _ in range(5))
        axis, hug = [], []
        self.safe_center = self.high_fly = self.aggressive = None  # (row, params) of the one-row modes
        for k, (key, mc, vm) in enumerate(zip(keys, params, v_max)):
            self.offset[k] = costs.guide_offset(key, mc, vm, t)
            if key == "shortest":  # eq. 6
                self.w_vlong[k] = -mc.alpha_fwd
                self.w_axis[k] = mc.w_lat
                axis.append(k)
            elif key == "safe_center":  # eq. 7
                self.w_axis[k] = mc.w_cen
                axis.append(k)
                self.safe_center = (k, mc)
            elif key in ("left_hug", "right_hug"):  # eq. 8
                side = 1.0 if key == "left_hug" else -1.0
                self.hug_side[k], self.hug_ref[k] = side, side * mc.delta_ref_m
                self.w_trk[k], self.w_barr[k] = mc.w_trk, mc.w_barr
                hug.append(k)
            elif key == "high_fly":  # eq. 9
                alpha, eta = costs.high_fly_weights(t, mc.alpha0, mc.alpha_decay, mc.eta_max, horizon_s)
                self.w_vlong[k], self.w_speed[k] = -alpha, eta
                self.high_fly = (k, mc)
            elif key == "aggressive":  # eq. 10
                self.aggressive = (k, mc)
            else:
                raise KeyError(key)
        # each run of adjacent rows with the slices of its weights, cut once here
        self.axis_runs = [(rows, self.w_axis[rows]) for rows in _runs(axis)]
        self.hug_runs = [
            (rows, self.hug_ref[rows], -self.hug_side[rows], self.w_trk[rows], self.w_barr[rows]) for rows in _runs(hug)
        ]
        self.any_speed = bool(self.w_speed.any())

    def __call__(self, r: costs.RolloutBatch, z_now: float, z_goal: float, dist_goal_h: torch.Tensor) -> torch.Tensor:
        """J_guide of every row; r.to_goal (goal - p) is used when given."""
        J = r.v_long * self.w_vlong
        if self.any_speed:
            J.addcmul_(r.speed, self.w_speed)
        J += self.offset
        for rows, w_axis in self.axis_runs:
            e_sq = (
                costs.axis_deviation_sq(r.p[:, rows], r.e_lat[rows], self.m)
                if r.e_axis_sq is None
                else r.e_axis_sq[rows]
            )
            J[rows].addcmul_(e_sq, w_axis)
        for rows, ref, wrong_way, w_trk, w_barr in self.hug_runs:
            e_lat = r.e_lat[rows]
            err = e_lat - ref
            wrong = (e_lat * wrong_way).clamp_(min=0.0)
            J[rows].addcmul_(err * w_trk, err).addcmul_(wrong * w_barr, wrong)
        if self.safe_center is not None:
            k, mc = self.safe_center
            J[k].add_(torch.clamp(r.d[k], max=mc.d_max_m), alpha=-mc.w_clr)
        if self.high_fly is not None:
            k, mc = self.high_fly
            z_cruise = mc.z_ref_m if r.z_route is None else r.z_route[k]  # the route's altitude, when routed
            z_ref = costs.high_fly_reference(
                z_now, z_cruise, z_goal, dist_goal_h[k], self.t, mc.z_ramp_s, mc.descend_radius_m
            )
            dz = r.p[2, k] - z_ref
            J[k].addcmul_(dz, dz, value=mc.w_z)
        if self.aggressive is not None:
            k, mc = self.aggressive
            if r.v_goal is not None:
                v_goal = r.v_goal[k]
            else:
                to_goal = None if r.to_goal is None else r.to_goal[:, k]
                v_goal = costs.goal_speed(r.p[:, k], r.v[:, k], r.dist_goal[k], self.m, to_goal)
            J[k].add_(v_goal, alpha=-mc.beta)
            short = (mc.eps_loose_m - r.gap[k]).clamp_(min=0.0)
            J[k].addcmul_(short, short, value=mc.w_soft)
        return J
