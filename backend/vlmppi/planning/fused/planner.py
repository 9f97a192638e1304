"""FusedEnsemble: the ensemble's step as three compiled kernels (numba), numpy state, no torch.

The same planner as ensemble.MppiEnsemble (same settings, same interface, same PlanResult), computed
differently: one pass over all K x N samples per stage instead of ~60 torch ops, and its own noise
stream (noise.py) keyed by the seed. The torch reference stays the definition: tests/test_fused.py
pins this step to MppiEnsemble given the same samples, every mode, and each term to costs.py.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from ...modes import MODES
from ..result import PlanResult, heading_to_goal
from ..smoothing import control_smoother
from . import kernel, noise, tables

_SHARED: list = []  # the kernel's route tables last built: the planner and the query planner of a flight share them


def kernel_route_tables(routes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """tables.route_tables of these routes, shared with any planner that already built them."""
    for rs, tabs in _SHARED:
        if len(rs) == len(routes) and all(a is b for a, b in zip(rs, routes)):
            return tabs
    tabs = tables.route_tables(routes)
    _SHARED.insert(0, (list(routes), tabs))
    del _SHARED[2:]
    return tabs


f32 = np.float32


class FusedUnsupported(Exception):
    """A mode the kernel has no coefficients for (a plug-in): use the torch reference."""


class FusedEnsemble:
    backend = "fused"

    def __init__(
        self,
        cfg,
        modes_cfg,
        esdf,
        mission,
        drone_radius_m: float,
        modes: list[int] | None = None,
        seed: int = 0,
        num_samples: int | None = None,
        horizon: int | None = None,
    ):
        self.cfg, self.modes_cfg, self.esdf, self.mission = cfg, modes_cfg, esdf, mission
        self.radius = float(drone_radius_m)
        self.modes = list(range(len(MODES))) if modes is None else list(modes)
        self.K = len(self.modes)
        self.N = int(num_samples or cfg.num_samples)
        self.H = int(horizon or cfg.horizon)
        if self.N * 4 % 2:
            raise ValueError("the fused step needs an even number of noise samples")  # 4 N is always even
        self.dt = float(cfg.dt_s)
        self.device = "cpu"
        self.seed = int(seed)
        self._draws = 0
        self.threads = int(cfg.threads)  # 0: numba's own choice, a thread per core
        cap = numba.config.NUMBA_NUM_THREADS
        self._numba_threads = cap if self.threads <= 0 else min(self.threads, cap)
        K, N, H = self.K, self.N, self.H
        self.sigma = np.asarray(cfg.sigma, dtype=f32)
        self.u_hi = np.array([cfg.a_max_mps2] * 3 + [cfg.yaw_rate_max_rps], dtype=f32)
        self._u_hi64 = self.u_hi.astype(np.float64)
        self.t = (np.arange(1, H + 1) * self.dt).astype(f32)
        self._times = np.arange(H + 1, dtype=np.float64) * self.dt
        self.yaw_goal = heading_to_goal(mission)
        self.const = tables.shared_constants(cfg, mission, self.radius, self.yaw_goal)
        self._cells, self._frame = tables.esdf_tables(esdf)
        self._grid = np.asarray(esdf.grid, dtype=np.float32)
        self._origin = np.asarray(esdf.origin, dtype=np.float64)
        self._hi = np.asarray(esdf.shape - 1 - 1e-4, dtype=np.float64)
        self._inv_voxel = 1.0 / float(esdf.voxel)
        self._goal = np.asarray(mission.goal, dtype=np.float64)
        self._grid_shape = np.asarray(esdf.grid.shape, dtype=np.int64)
        self.U = np.zeros((4, K, H), dtype=f32)  # learned on top of the bias
        smoother = control_smoother(H, cfg.smoothing_window, cfg.smoothing_order)
        self._smooth_T = np.zeros((0, 0), f32) if cfg.smoothing_window <= 1 else np.ascontiguousarray(smoother.T, f32)
        self._mean = np.empty((4, K, H), dtype=f32)
        self._eps = np.empty((4, K, H, N), dtype=f32)
        self._S = np.empty((K, N), dtype=f32)
        self._w = np.empty((K, N), dtype=f32)
        self._last_time: float | None = None
        self._shift_s: float | None = None
        self.route_tables = None  # route_tables.RouteFields: each mode's route and cost-to-go (planning/routes.py)
        self._no_routes = tuple(np.zeros((1, 1), f32) for _ in range(3))  # the kernel's arguments when not routed
        self._route_arrays = self._no_routes
        self.refresh_mode_params()
        self._warm_up()

    def _warm_up(self) -> None:
        """One step from the start, undone: the kernels load (or compile) now, not in the first step of
        the flight. The noise stream and the nominal are as if it never ran."""
        self.step(np.concatenate([np.asarray(self.mission.start, dtype=np.float64), np.zeros(4)]))
        self.reset()
        self._draws = 0

    # --- parameters --------------------------------------------------------------------------------

    def mode_cfg(self, index: int):
        return self.modes_cfg.params(MODES[index].key)

    def refresh_mode_params(self) -> None:
        """Re-read the per-mode settings into the kernel's tables (call after changing ``modes_cfg``)."""
        K, H = self.K, self.H
        unknown = [MODES[i].key for i in self.modes if not tables.knows(MODES[i])]
        if unknown:
            raise FusedUnsupported(f"mode {unknown[0]!r} has its own guide cost (a plug-in)")
        mcs = [self.mode_cfg(i) for i in self.modes]
        self._refresh_routes()
        routed = self.route_tables is not None
        coef = np.zeros((K, tables.N_COEF))
        per_step = np.zeros((K, tables.N_STEP, H))
        bias = np.zeros((4, K))
        w_margin = self.cfg.collision.w_margin
        nl, nt = np.asarray(self.mission.n_long, float), np.asarray(self.mission.n_lat, float)
        t64 = self.t.astype(np.float64)
        for k, (i, mc) in enumerate(zip(self.modes, mcs)):
            margin = w_margin if mc.nominal_margin else 0.0
            rows = tables.mode_coefficients(MODES[i], mc, mc.v_max_mps, margin, t64, H * self.dt, routed)
            coef[k], per_step[k] = rows
            bl, bt, bz, br = mc.bias  # eq. 11: mu_bias in the mission frame -> world
            a = bl * nl + bt * nt + np.array([0.0, 0.0, bz])
            bias[:, k] = [a[0], a[1], a[2], br]
        self.coef, self.per_step = coef.astype(f32), per_step.astype(f32)
        self._decay = self.cfg.bias_gamma ** np.arange(H, dtype=np.float64)
        self.bias = np.ascontiguousarray(bias[:, :, None] * self._decay, dtype=f32)  # (4, K, H)
        self._bias_mission = np.array([mc.bias for mc in mcs], dtype=np.float64)  # (K, 4), rotated per step

    def _refresh_routes(self) -> None:
        """Each mode's route and cost-to-go (planning/routes.py, cached), as MppiEnsemble._refresh_routes."""
        if not self.cfg.routes.enabled:
            self.route_tables, self._route_arrays = None, self._no_routes
            return
        from ..route_tables import RouteFields
        from ..routes import mode_routes

        keys = [MODES[i].key for i in self.modes]
        routes = mode_routes(self.cfg, self.modes_cfg, self.esdf, self.mission, self.radius, keys)
        if self.route_tables is None or any(a is not b for a, b in zip(self.route_tables.routes, routes)):
            self.route_tables = RouteFields(routes, self.esdf)
            self._route_arrays = kernel_route_tables(routes)
            self._frames = np.ascontiguousarray(np.stack([r.frame for r in routes]), dtype=f32)

    def _route_bias(self, p0: np.ndarray) -> None:
        """eq. 11's mu_bias in each mode's route frame at the drone (MppiEnsemble._route_bias), compiled:
        in numpy it cost a tenth of the step."""
        kernel.route_bias(self._frames, self.esdf.origin, float(self.esdf.voxel), p0, self._bias_mission, self._decay,
                          self.bias)  # fmt: skip

    # --- one iteration -----------------------------------------------------------------------------

    def shift(self, elapsed_s: float) -> None:
        """Warm start: advance every nominal sequence by elapsed_s (as MppiEnsemble.shift)."""
        s = round(elapsed_s / self.dt, 9)
        if s <= 0:
            return
        if self._shift_s != s:
            j = np.arange(self.H)
            i = np.floor(j + s).astype(np.int64)
            f = (j + s) - i
            M = np.zeros((self.H + 2, self.H))
            M[np.minimum(i, self.H), j] += 1.0 - f
            M[np.minimum(i + 1, self.H + 1), j] += f
            self._shift_s = s
            self._shift_M = M[: self.H].astype(f32)
        self.U = self.U @ self._shift_M

    def reset(self) -> None:
        self.U[:] = 0.0
        self._last_time = None

    def reset_mode(self, row: int) -> None:
        """Restart one mode's nominal sequence from its bias alone (after a stall)."""
        self.U[:, row] = 0.0

    def draw_noise(self) -> np.ndarray:
        """The next (4, K, H, N) standard normals of this planner's stream (sample 0 of each mode, its
        mean, ignores them)."""
        noise.fill_standard_normal(self._eps, np.uint64(noise.stream_key(self.seed, self._draws)))
        self._draws += 1
        return self._eps

    def step(self, state: np.ndarray, now_s: float | None = None, eps: np.ndarray | None = None) -> PlanResult:
        """One MPPI iteration for every mode from ``state`` = [p, v, yaw] at time ``now_s``; ``eps`` in the
        reference's layout (4, K, N, H) replaces the drawn noise (tests pin the step to the reference
        with it; its sample 0 is ignored, as the reference's)."""
        t0 = time.perf_counter()
        numba.set_num_threads(self._numba_threads)  # per calling thread: the loop's, the selector's query
        if now_s is not None:
            if self._last_time is not None:
                self.shift(now_s - self._last_time)
            self._last_time = now_s
        x64 = np.asarray(state, dtype=np.float64)
        d0 = kernel.esdf_distance64(x64[0], x64[1], x64[2], self._grid, self._origin, self._inv_voxel, self._hi)
        routed = self.route_tables is not None
        if routed:
            self._route_bias(x64[0:3])
        eps = self.draw_noise() if eps is None else np.ascontiguousarray(np.swapaxes(eps, 2, 3), dtype=f32)
        mean = np.add(self.U, self.bias, out=self._mean)
        S = self._S
        inv_temperature, eta = f32(1.0 / self.cfg.temperature), f32(self.cfg.step_size)
        kernel.score_update(
            x64.astype(f32), mean, eps, self.sigma, self.u_hi, self.coef, self.per_step, self.const,
            self._cells, self._frame, f32(d0), f32(x64[2]), routed, *self._route_arrays, S,
            self.U, inv_temperature, eta, self._w,
        )  # fmt: skip
        cost = S[:, 0].astype(np.float64)
        K = self.K
        states, min_gap, feasible = np.empty((K, self.H + 1, 7)), np.empty(K), np.empty(K, dtype=np.bool_)
        to_go, progress = np.empty(K), np.empty(K)
        kernel.finish(
            self.U, self.bias, self._smooth_T, self._u_hi64, x64, self.dt, self._grid, self._origin,
            self._inv_voxel, self._hi, self.radius, d0, self.cfg.collision.feasible_clearance_m,
            self.cfg.collision.eps_nom_m, routed, self._route_arrays[0], self._grid_shape, float(self.esdf.voxel),
            self._goal, states, min_gap, feasible, to_go, progress,
        )  # fmt: skip
        out = PlanResult(
            modes=list(self.modes),
            states=states,
            times=self._times,
            feasible=feasible,
            min_gap=min_gap,
            cost=cost,
            compute_ms=0.0,
            cost_to_go=to_go,
            progress=progress,
        )
        out.compute_ms = (time.perf_counter() - t0) * 1e3
        return out
