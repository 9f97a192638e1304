"""The parallel behaviour-aware MPPI ensemble: K modes x N samples x H steps as one tensor batch.

One ``step`` is one MPPI iteration for every mode at once (eq. 2-4 and 11): sample around each mode's
nominal sequence plus its decaying bias, roll out, score with J_nav + J_coll + lambda J_guide^(k) and the
control effort, reweight (Boltzmann), update the nominal, roll out the nominal as that mode's optimal
trajectory and check it against the ESDF. Warm start: the nominal is shifted by the time elapsed
between calls.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from ..config import ModesConfig, PlanningConfig
from ..modes import MODES, GuideContext
from ..world.esdf import Esdf
from ..world.scene import Mission
from . import costs
from .dynamics import rollout, sum_components
from .guides import EnsembleGuide
from .memory import tune_allocator
from .result import PlanResult, heading_to_goal  # noqa: F401  (heading_to_goal: callers import it from here)
from .smoothing import control_smoother, raw_rows_back, smooth_nominal

tune_allocator()


def resolve_device(device: str) -> str:
    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    return device


class MppiEnsemble:
    backend = "torch"
    fallback_reason: str | None = None  # why the torch reference runs where the fused step was asked for

    def __init__(
        self,
        cfg: PlanningConfig,
        modes_cfg: ModesConfig,
        esdf: Esdf,
        mission: Mission,
        drone_radius_m: float,
        modes: list[int] | None = None,
        seed: int = 0,
        num_samples: int | None = None,
        horizon: int | None = None,
    ):
        self.cfg = cfg
        self.modes_cfg = modes_cfg
        self.esdf = esdf
        self.radius = float(drone_radius_m)
        self.modes = list(range(len(MODES))) if modes is None else list(modes)
        self.K = len(self.modes)
        self.N = int(num_samples or cfg.num_samples)
        self.H = int(horizon or cfg.horizon)
        self.dt = float(cfg.dt_s)
        self.device = resolve_device(cfg.device)
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        dev, f32 = self.device, torch.float32
        self.gen = torch.Generator(device=dev).manual_seed(int(seed))
        self.mission = mission
        tup = lambda a: tuple(float(x) for x in a)  # noqa: E731
        self.m = costs.MissionTensors(
            start=tup(mission.start), goal=tup(mission.goal), n_long=tup(mission.n_long), n_lat=tup(mission.n_lat)
        )
        self._goal = torch.tensor(self.m.goal, dtype=f32, device=dev).view(3, 1, 1, 1)
        # costs.lateral_offset and v . n_long as one matrix product each over the flattened batch
        n_lat, n_long = np.array([*self.m.n_lat[:2], 0.0]), np.array([*self.m.n_long[:2], 0.0])
        self._n_lat = torch.tensor(n_lat[None], dtype=f32, device=dev)
        lat0 = -float(n_lat @ np.asarray(mission.start, dtype=np.float64))
        self._lat0 = torch.tensor([[lat0]], dtype=f32, device=dev)
        self._n_long = torch.tensor(n_long[None], dtype=f32, device=dev)
        self.sigma = torch.tensor(cfg.sigma, dtype=f32, device=dev).view(4, 1, 1, 1)
        self.inv_sigma2 = 1.0 / self.sigma**2
        lim = [cfg.a_max_mps2] * 3 + [cfg.yaw_rate_max_rps]
        self.u_hi = torch.tensor(lim, dtype=f32, device=dev).view(4, 1, 1, 1)
        self._u_hi_np = np.array(lim, dtype=np.float64).reshape(4, 1, 1)
        self._times = np.arange(self.H + 1, dtype=np.float64) * self.dt
        self.u_lo = -self.u_hi
        self.t = torch.arange(1, self.H + 1, dtype=f32, device=dev) * self.dt
        self.U = torch.zeros(4, self.K, self.H, dtype=f32, device=dev)  # learned on top of the bias
        smoother = control_smoother(self.H, cfg.smoothing_window, cfg.smoothing_order)
        self._smooth_T = None if cfg.smoothing_window <= 1 else torch.tensor(smoother.T, dtype=f32, device=dev)
        self.yaw_goal = float(math.atan2(mission.n_long[1], mission.n_long[0]))
        self.route_tables = None  # planning/routes.py: each mode's cost-to-go and route frame (set below)
        self._last_time: float | None = None
        self._shift_s: float | None = None
        self.refresh_mode_params()

    # --- parameters --------------------------------------------------------------------------------

    def mode_cfg(self, index: int):
        return self.modes_cfg.params(MODES[index].key)

    def refresh_mode_params(self) -> None:
        """Re-read the per-mode settings (call after changing ``modes_cfg`` live)."""
        dev, f32 = self.device, torch.float32
        mcs = [self.mode_cfg(i) for i in self.modes]
        self.v_max = torch.tensor([mc.v_max_mps for mc in mcs], dtype=f32, device=dev)[:, None, None]
        col = self.cfg.collision
        self.w_margin = torch.tensor([col.w_margin if mc.nominal_margin else 0.0 for mc in mcs], dtype=f32, device=dev)[
            :, None, None
        ]
        # eq. 11: mu_bias^(k) given in the mission frame [a_long, a_lat, a_z, yaw_rate] -> world
        nl, nt = self.mission.n_long, self.mission.n_lat
        bias_w = []
        for mc in mcs:
            bl, bt, bz, br = mc.bias
            a = bl * nl + bt * nt + np.array([0.0, 0.0, bz])
            bias_w.append([a[0], a[1], a[2], br])
        decay = self.cfg.bias_gamma ** torch.arange(self.H, dtype=f32, device=dev)
        self.bias = torch.tensor(bias_w, dtype=f32, device=dev).T[:, :, None] * decay  # (4, K, H)
        self._bias_mission = np.array([mc.bias for mc in mcs], dtype=np.float64)  # (K, 4), rotated per step
        self._decay_np = decay.cpu().numpy().astype(np.float64)
        self._refresh_routes(mcs)
        ctx = GuideContext(
            t=self.t,
            horizon_s=self.H * self.dt,
            start=self.m.start,
            goal=self.m.goal,
            z_floor=self.esdf.ground_below(self.mission.start),
        )
        self.guide = EnsembleGuide([MODES[i] for i in self.modes], mcs, ctx)

    def _refresh_routes(self, mcs) -> None:
        """Each mode's route and cost-to-go (planning/routes.py, cached); hugs read e_lat + s_k delta_ref
        from their route so that eq. 8's target s_k delta_ref is the route itself."""
        if not self.cfg.routes.enabled:
            self.route_tables = None
            return
        from .route_tables import route_tables_for
        from .routes import mode_routes, side_of

        keys = [MODES[i].key for i in self.modes]
        routes = mode_routes(self.cfg, self.modes_cfg, self.esdf, self.mission, self.radius, keys)
        if self.route_tables is None or any(a is not b for a, b in zip(self.route_tables.routes, routes)):
            self.route_tables = route_tables_for(routes, self.esdf, self.device)
        shift = [side_of(k) * getattr(mc, "delta_ref_m", 0.0) for k, mc in zip(keys, mcs)]
        self._e_shift = torch.tensor(shift, dtype=torch.float32, device=self.device)[:, None, None]

    def _route_bias(self, p0: np.ndarray) -> None:
        """eq. 11's mu_bias in each mode's route frame at the drone: a_long along the route's tangent."""
        fr = self.route_tables.frames_np(p0)  # (K, C)
        n = np.maximum(np.hypot(fr[:, 2], fr[:, 3]), 1e-9)
        hx, hy = fr[:, 2] / n, fr[:, 3] / n
        b = self._bias_mission
        world = np.stack([b[:, 0] * hx - b[:, 1] * hy, b[:, 0] * hy + b[:, 1] * hx, b[:, 2], b[:, 3]])  # (4, K)
        self.bias = torch.from_numpy((world[:, :, None] * self._decay_np).astype(np.float32)).to(self.device)

    # --- one iteration -----------------------------------------------------------------------------

    def shift(self, elapsed_s: float) -> None:
        """Warm start: advance every nominal sequence by elapsed_s (linear interpolation); what the
        old sequence does not cover starts at zero (no acceleration beyond the bias)."""
        s = round(elapsed_s / self.dt, 9)  # time stamps carry float noise; keeps the matrix below cached
        if s <= 0:
            return
        if self._shift_s != s:  # U_new[..., j] = (1 - f) U[..., i] + f U[..., i + 1] at i + f = j + s, as U @ M
            j = np.arange(self.H)
            i = np.floor(j + s).astype(np.int64)
            f = (j + s) - i
            M = np.zeros((self.H + 2, self.H))  # rows H and beyond: past the old sequence, zero
            M[np.minimum(i, self.H), j] += 1.0 - f
            M[np.minimum(i + 1, self.H + 1), j] += f
            self._shift_s = s
            self._shift_M = torch.tensor(M[: self.H], dtype=torch.float32, device=self.device)
        self.U = self.U @ self._shift_M

    def reset(self) -> None:
        self.U.zero_()
        self._last_time = None

    @torch.inference_mode()
    def reset_mode(self, row: int) -> None:
        """Restart one mode's nominal sequence from its bias alone (after a stall)."""
        self.U[:, row] = 0.0

    def _score(self, x0: torch.Tensor, u: torch.Tensor, z_now: float) -> torch.Tensor:
        """Cost (K, S) of control sequences u (4, K, S, H) from state x0 (7,) at altitude z_now."""
        p, v, yaw, steps = rollout(x0, u, self.dt, with_steps=True)
        nav, col = self.cfg.nav, self.cfg.collision
        i0, f, cell = self.esdf.locate(p)
        d = self.esdf.lookup(i0, f, cell, p.shape[1:])
        g = self._goal - p
        dist_h = torch.hypot(g[0], g[1])
        speed = sum_components(v * v).sqrt_()
        fade = (dist_h * (1.0 / nav.slow_radius_m)).clamp_(max=1.0)
        if self.route_tables is not None:
            # route-relative: J_nav's distance is the mode's cost-to-go, e_lat / n_long / g its route's
            V, F = self.route_tables.lookup(i0, f, cell, d.shape)
            e_route, z_route, hx, hy, slope = F
            dz = p[2] - z_route
            v_long = v[0] * hx + v[1] * hy
            r = costs.RolloutBatch(
                p=p,
                v=v,
                yaw=yaw,
                d=d,
                gap=d - self.radius,
                e_lat=e_route + self._e_shift,
                speed=speed,
                v_long=v_long,
                dist_goal=V,
                fade=fade,
                t=self.t,
                e_axis_sq=torch.addcmul(dz * dz, e_route, e_route),
                v_goal=torch.addcmul(v_long, v[2], slope).mul_(torch.rsqrt(1.0 + slope * slope)),
                dist_goal_h=dist_h,
                m=self.m,
                z_route=z_route,
            )
        else:
            r = costs.RolloutBatch(
                p=p,
                v=v,
                yaw=yaw,
                d=d,
                gap=d - self.radius,
                e_lat=torch.addmm(self._lat0, self._n_lat, p.view(3, -1)).view(d.shape),
                speed=speed,
                v_long=torch.mm(self._n_long, v.view(3, -1)).view(d.shape),
                dist_goal=torch.hypot(dist_h, g[2]),
                fade=fade,
                t=self.t,
                to_goal=g,
                dist_goal_h=dist_h,
                m=self.m,
            )
        J = costs.nav_cost(
            r, nav.w_goal, nav.w_terminal, nav.w_speed, self.v_max, nav.w_yaw, self.yaw_goal, nav.w_arrive
        )
        hit = costs.collisions(d, self._d0, steps, costs.contact_radius(self.radius, r.speed, col.speed_margin_s))
        J += costs.collision_cost(r, hit, col.hit_cost, col.eps_nom_m, self.w_margin)
        J += costs.control_cost(u, self.inv_sigma2, nav.w_ctrl)
        J.addcmul_(r.fade, self.guide(r, z_now), value=self.cfg.guide_weight)
        return J.sum(-1)

    def _optimal(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each mode's optimal trajectory (the rollout of its updated mean), its smallest hull gap and
        its feasibility. Six sequences of H steps are too few for torch: the same dynamics, lookup and
        contact rule as the batch (``rollout``, ``Esdf.query_planar``, ``costs.collisions``) in numpy."""
        lim = self._u_hi_np
        u = np.clip((self.U + self.bias).cpu().numpy().astype(np.float64), -lim, lim)  # (4, K, H)
        dt, K = self.dt, self.K
        S = np.cumsum(u, axis=-1)
        states = np.empty((K, self.H + 1, 7))
        states[:, 0] = x0
        states[:, 1:, 3:7] = (x0[3:7, None, None] + dt * S).transpose(1, 2, 0)  # v and yaw
        dp = x0[3:6, None, None] * dt + dt * dt * (S[0:3] - 0.5 * u[0:3])  # as in ``rollout``
        p = x0[0:3, None, None] + np.cumsum(dp, axis=-1)
        states[:, 1:, 0:3] = p.transpose(1, 2, 0)
        d = self.esdf.query_planar_np(p)  # (K, H)
        min_gap = d.min(axis=-1) - self.radius
        d_prev = np.concatenate([np.full((K, 1), float(self._d0)), d[:, :-1]], axis=-1)
        crossing = ((d < self.radius) | (d_prev + d < np.sqrt((dp * dp).sum(0)))).any(axis=-1)
        feasible = (min_gap >= self.cfg.collision.feasible_clearance_m) & ~crossing
        return states, min_gap, feasible

    def _progress(self, states: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Each mode's cost-to-go at the planned-from state and its decrease along its optimal trajectory."""
        rt = self.route_tables
        if rt is None:
            dist = np.linalg.norm(states[:, [0, -1], 0:3] - self.mission.goal, axis=-1)
            return dist[:, 0], dist[:, 0] - dist[:, 1]
        v = rt.values_np(states[:, [0, -1], 0:3])
        return v[:, 0], v[:, 0] - v[:, 1]

    @torch.inference_mode()
    def step(self, state: np.ndarray, now_s: float | None = None) -> PlanResult:
        """One MPPI iteration for every mode from ``state`` = [p, v, yaw] at time ``now_s``."""
        import time as _time

        t0 = _time.perf_counter()
        if now_s is not None:
            if self._last_time is not None:
                self.shift(now_s - self._last_time)
            self._last_time = now_s
        dev = self.device
        x0 = torch.as_tensor(np.asarray(state, dtype=np.float32), device=dev)
        self._d0 = self.esdf.distance_at(state[0:3])
        if self.route_tables is not None:
            self._route_bias(np.asarray(state[0:3], dtype=np.float64))
        eps = torch.randn(4, self.K, self.N, self.H, generator=self.gen, device=dev)
        # eq. 11: samples ~ N(U + gamma^t mu_bias, Sigma); U is what MPPI learns on top of the bias
        mean = (self.U + self.bias)[:, :, None]
        u = torch.addcmul(mean, eps, self.sigma)
        u[:, :, 0] = mean[:, :, 0]  # sample 0 of each mode is its current mean
        # minimum/maximum, not clamp: clamp with tensor bounds is 5x slower on CPU here (82 us vs 15 us)
        u = torch.minimum(torch.maximum(u, self.u_lo), self.u_hi)
        S = self._score(x0, u, float(state[2]))  # (K, N)
        w = torch.softmax(S * (-1.0 / self.cfg.temperature), dim=1)  # eq. 4
        # eq. 3 on the effective perturbations (after clamping): sum_n w_n (u_n - mean) = (sum_n w_n u_n) - mean
        self.U = torch.add(self.U, torch.matmul(w[:, None], u)[:, :, 0] - mean[:, :, 0], alpha=self.cfg.step_size)
        # planning/smoothing.py: the update's own noise out of the sequence flown (U + bias), the bias kept
        # (this step's bias: in the route frame it was rotated at the drone before sampling)
        x64 = np.asarray(state, dtype=np.float64)
        if self._smooth_T is not None:
            raw = self.U
            raw_plan = self._optimal(x64)
            self.U = smooth_nominal(self.U, self.bias, self._smooth_T)
            states, min_gap, feasible = self._optimal(x64)
            back = raw_rows_back((states, min_gap, feasible), raw_plan, self.cfg.collision.eps_nom_m)
            if back.any():  # those rows fly the update's own sequence (keep_smoothed)
                rows = torch.as_tensor(np.flatnonzero(back), device=self.U.device)
                self.U[:, rows] = raw[:, rows]
        else:
            states, min_gap, feasible = self._optimal(x64)
        to_go, progress = self._progress(states)
        out = PlanResult(
            modes=list(self.modes),
            states=states,
            times=self._times,
            feasible=feasible,
            min_gap=min_gap,
            cost=S[:, 0].cpu().numpy().astype(np.float64),
            compute_ms=0.0,
            cost_to_go=to_go,
            progress=progress,
        )
        out.compute_ms = (_time.perf_counter() - t0) * 1e3
        return out
