"""The fused step (planning/fused) against the torch reference: each cost term on the same states, the
whole step on the same samples (every mode, random states and nominal sequences), and its noise."""

import numpy as np
import pytest
import torch
from scipy import stats

from vlmppi.modes import MODES
from vlmppi.planning import costs
from vlmppi.planning.dynamics import rollout
from vlmppi.planning.ensemble import MppiEnsemble
from vlmppi.planning.fused import kernel, noise, tables
from vlmppi.planning.fused.planner import FusedEnsemble
from vlmppi.world.scene import Mission


def _mission(goal_z: float) -> Mission:
    return Mission(start=np.array([0.0, 0.0, 1.0]), goal=np.array([7.0, 2.0, goal_z]))


def _reference_terms(ens: MppiEnsemble, x0: torch.Tensor, u: torch.Tensor, z_now: float):
    """What MppiEnsemble._score computes, term by term, with the states it rolls out."""
    nav, col = ens.cfg.nav, ens.cfg.collision
    p, v, yaw, steps = rollout(x0, u, ens.dt, with_steps=True)
    d = ens.esdf.query_planar(p)
    g = ens._goal - p
    dist_h = torch.hypot(g[0], g[1])
    r = costs.RolloutBatch(
        p=p,
        v=v,
        yaw=yaw,
        d=d,
        gap=d - ens.radius,
        e_lat=costs.lateral_offset(p, ens.m),
        speed=(v * v).sum(0).sqrt(),
        v_long=v[0] * ens.m.n_long[0] + v[1] * ens.m.n_long[1],
        dist_goal=torch.hypot(dist_h, g[2]),
        fade=(dist_h / nav.slow_radius_m).clamp(max=1.0),
        t=ens.t,
        to_goal=g,
        m=ens.m,
    )
    hit = costs.collisions(d, ens._d0, steps, ens.radius)
    out = {
        "nav": costs.nav_cost(
            r, nav.w_goal, nav.w_terminal, nav.w_speed, ens.v_max, nav.w_yaw, ens.yaw_goal, nav.w_arrive
        ),
        "collision": costs.collision_cost(r, hit, col.hit_cost, col.eps_nom_m, ens.w_margin),
        "control": costs.control_cost(u, ens.inv_sigma2, nav.w_ctrl),
        "guide": ens.guide(r, z_now, ens._z_goal, dist_h),
        "fade": r.fade,
        "e_lat": r.e_lat,
        "v_long": r.v_long,
    }
    per_mode = []
    for k, i in enumerate(ens.modes):
        key, mc = MODES[i].key, ens.mode_cfg(i)
        row = r.row(k)
        own = costs.guide_cost(key, mc, row, z_now, ens._z_goal, dist_h[k], ens.H * ens.dt)
        per_mode.append(own + costs.guide_offset(key, mc, mc.v_max_mps, ens.t))
    out["guide_per_mode"] = torch.stack(per_mode)
    return out, (p, v, yaw, steps, d, r)


@pytest.mark.parametrize(
    "modes,goal_z", [([0, 1, 2, 3, 4, 5], 1.0), ([5, 3, 1, 4, 0, 2], 1.6), ([4], 0.7), ([2, 3], 1.0)]
)
def test_each_term_matches_costs_py(settings, apartment_esdf, modes, goal_z):
    """terms.py on the reference's own states equals costs.py term by term: J_nav, J_coll (with the
    contact test), the control effort, and every mode's guide (eq. 6-10, lifted by its offset)."""
    m = _mission(goal_z)
    N, H = 24, 32
    ens = MppiEnsemble(settings.planning, settings.modes, apartment_esdf, m, 0.16, modes=modes, num_samples=N)
    fu = FusedEnsemble(settings.planning, settings.modes, apartment_esdf, m, 0.16, modes=modes, num_samples=N)
    g = torch.Generator().manual_seed(11 + len(modes))
    x0 = torch.tensor([0.5, 0.2, 1.1, 0.4, -0.2, 0.1, 0.3])
    ens._d0 = apartment_esdf.distance_at(x0[0:3].numpy())
    u = torch.randn(4, len(modes), N, H, generator=g) * 1.5  # wide: some samples reach walls and crash
    z_now = 1.1
    ref, (p, v, yaw, steps, d, r) = _reference_terms(ens, x0, u, z_now)
    out = np.zeros((13, len(modes), N, H), np.float32)
    f32 = np.float32
    kernel.score_terms(
        *(np.ascontiguousarray(a.numpy()) for a in (p, v, yaw, u, d, steps)),
        f32(ens._d0), f32(z_now), fu.coef, fu.per_step, fu.const, out,
    )  # fmt: skip
    assert r.d.min() < ens.radius < r.d.max(), "the batch should hold both free and crashed samples"
    close = lambda a, b, tol=1e-4: np.testing.assert_allclose(a, b.numpy(), rtol=tol, atol=tol)  # noqa: E731
    close(out[0], ref["nav"])
    close(out[1], ref["collision"])
    close(out[2], ref["control"])
    close(out[3], ref["guide"], 2e-4)
    close(out[3], ref["guide_per_mode"], 2e-4)
    close(out[10], ref["fade"])
    close(out[11], ref["e_lat"])
    close(out[12], ref["v_long"])
    # the guide's pieces, each against its own function in costs.py on the rows of the mode that uses it
    for k, i in enumerate(modes):
        key, mc, row = MODES[i].key, ens.mode_cfg(i), r.row(k)
        if key in ("shortest", "safe_center"):
            close(out[4, k], row.e_axis_sq)
        if key == "safe_center":
            close(out[6, k], costs.guide_cost_safe_center(row, 0.0, mc.w_clr, mc.d_max_m))
        if key in ("left_hug", "right_hug"):
            side = 1.0 if key == "left_hug" else -1.0
            close(out[5, k], costs.guide_cost_hug(row, side, mc.w_trk, mc.w_barr, mc.delta_ref_m))
        if key == "high_fly":
            z_ref = costs.high_fly_reference(
                z_now, mc.z_ref_m, m.goal[2], torch.hypot(*(ens._goal - p)[0:2])[k], ens.t, mc.z_ramp_s,
                mc.descend_radius_m,
            )  # fmt: skip
            close(out[7, k], mc.w_z * (p[2, k] - z_ref) ** 2)
        if key == "aggressive":
            close(out[8, k], row.v_goal)
            close(out[9, k], costs.guide_cost_aggressive(row, 0.0, mc.w_soft, mc.eps_loose_m))


def test_unknown_mode_has_no_fused_guide(settings):
    t = np.arange(1, 33) * 0.1
    assert tables.mode_coefficients("a_plugin_mode", settings.modes.shortest, 1.2, 400.0, t, 3.2) is None
    assert tables.mode_coefficients("shortest", settings.modes.shortest, 1.2, 400.0, t, 3.2) is not None


def _random_nominal(ens, fu, g):
    U = (torch.randn(4, ens.K, ens.H, generator=g) * 0.8).float()
    ens.U = U.clone()
    fu.U = U.numpy().copy()


@pytest.mark.parametrize(
    "modes,N,H,goal_z",
    [(None, 128, 32, 1.0), ([3, 0, 5], 64, 20, 1.4), ([4, 1], 48, 40, 0.8), ([2], 32, 16, 1.0)],
)
def test_fused_step_matches_the_reference_on_the_same_samples(settings, apartment_esdf, modes, N, H, goal_z):
    """Random states and nominal sequences, the same samples in both: the cost of each mode's mean,
    the updated nominal (eq. 3-4), the optimal trajectories and their feasibility agree."""
    m = _mission(goal_z)
    r = settings.vehicle.radius_m
    kw = dict(modes=modes, num_samples=N, horizon=H)
    ens = MppiEnsemble(settings.planning, settings.modes, apartment_esdf, m, r, **kw)
    fu = FusedEnsemble(settings.planning, settings.modes, apartment_esdf, m, r, **kw)
    g = torch.Generator().manual_seed(N + H)
    rng = np.random.default_rng(N)
    for _ in range(4):
        x = np.array([*rng.uniform([0.0, -0.8, 0.6], [5.0, 0.8, 1.8]), *rng.normal(0, 0.6, 3), rng.normal(0, 0.5)])
        _random_nominal(ens, fu, g)
        state = ens.gen.get_state()
        eps = torch.randn(4, ens.K, ens.N, ens.H, generator=ens.gen)
        ens.gen.set_state(state)  # the reference draws these same samples in its step
        a = ens.step(x)
        b = fu.step(x, eps=eps.numpy())
        np.testing.assert_allclose(b.cost, a.cost, rtol=1e-4, atol=1e-3)
        # where every sample of a mode crashed, its costs are ~2e5 and float32 resolves them to 0.016:
        # both implementations' rounding (~0.1 over the horizon) moves the weights by ~2 %
        crashed = fu._S.min(axis=1) >= settings.planning.collision.hit_cost
        tol = np.where(crashed, 2e-2, 2e-3)[None, :, None]
        assert (np.abs(fu.U - ens.U.numpy()) <= tol + 1e-3 * np.abs(ens.U.numpy())).all()
        np.testing.assert_allclose(b.states, a.states, atol=2e-3)
        np.testing.assert_allclose(b.min_gap, a.min_gap, atol=2e-3)
        assert (b.feasible == a.feasible).all()
        assert b.modes == a.modes and np.array_equal(b.times, a.times)


def test_fused_warm_start_shift_matches_the_reference(settings, apartment, apartment_esdf):
    m, r = apartment.mission, settings.vehicle.radius_m
    ens = MppiEnsemble(settings.planning, settings.modes, apartment_esdf, m, r)
    fu = FusedEnsemble(settings.planning, settings.modes, apartment_esdf, m, r)
    _random_nominal(ens, fu, torch.Generator().manual_seed(5))
    for dt in (0.05, 0.1, 0.137, 0.6):
        ens.shift(dt)
        fu.shift(dt)
        np.testing.assert_allclose(fu.U, ens.U.numpy(), atol=1e-5)


def test_fused_noise_is_standard_normal_and_independent():
    """Moments, the distribution (Kolmogorov-Smirnov), no correlation between the two normals of a
    pair, between neighbours, or between successive draws of a stream; streams differ by seed."""
    a = np.empty(400_000, np.float32)
    b = np.empty_like(a)
    noise.fill_standard_normal(a, np.uint64(noise.stream_key(0, 0)))
    noise.fill_standard_normal(b, np.uint64(noise.stream_key(0, 1)))
    for x in (a, b):
        assert abs(x.mean()) < 0.01 and abs(x.std() - 1.0) < 0.01
        assert abs(stats.skew(x)) < 0.02 and abs(stats.kurtosis(x)) < 0.04
        assert stats.kstest(x[:100_000].astype(np.float64), "norm").pvalue > 1e-3
    half = a.size // 2
    limit = 5 / np.sqrt(half)  # five standard errors of a correlation of independent samples
    assert abs(np.corrcoef(a[:half], a[half:])[0, 1]) < limit  # the two normals of each pair
    assert abs(np.corrcoef(a[:-1], a[1:])[0, 1]) < limit
    assert abs(np.corrcoef(a, b)[0, 1]) < limit
    c = np.empty_like(a)
    noise.fill_standard_normal(c, np.uint64(noise.stream_key(1, 0)))
    assert not np.array_equal(a, c)
    d = np.empty_like(a)
    noise.fill_standard_normal(d, np.uint64(noise.stream_key(0, 0)))
    assert np.array_equal(a, d)  # a pure function of (seed, draw)
    assert np.abs(a).max() < 6.0  # the transform's bound, sqrt(2 ln 2^25) = 5.9


def test_fused_planner_flies_each_seed_the_same(settings, apartment, apartment_esdf):
    """Its own noise stream: the same seed gives the same plans, another seed other plans."""
    m, r = apartment.mission, settings.vehicle.radius_m
    x = np.concatenate([m.start, [0.0, 0.0, 0.0, 0.0]])
    runs = []
    for seed in (3, 3, 4):
        fu = FusedEnsemble(settings.planning, settings.modes, apartment_esdf, m, r, seed=seed)
        for i in range(5):
            res = fu.step(x, now_s=0.05 * i)
        runs.append(res.states)
    assert np.array_equal(runs[0], runs[1]) and not np.allclose(runs[0], runs[2])


def test_backend_setting_chooses_the_planner(settings, apartment, apartment_esdf):
    from vlmppi.planning.backend import make_ensemble

    m, r = apartment.mission, settings.vehicle.radius_m
    for backend, cls in (("fused", FusedEnsemble), ("torch", MppiEnsemble)):
        cfg = settings.planning.model_copy(update={"backend": backend})
        assert type(make_ensemble(cfg, settings.modes, apartment_esdf, m, r)) is cls


def test_fused_step_on_two_threads_equals_one(settings, apartment, apartment_esdf):
    """planning.threads > 1 spreads the mode rows over numba's threads; each row is computed as on one."""
    m, r = apartment.mission, settings.vehicle.radius_m
    x = np.concatenate([m.start, [0.2, 0.0, 0.0, 0.0]])
    out = []
    for threads in (1, 2):
        cfg = settings.planning.model_copy(update={"threads": threads})
        fu = FusedEnsemble(cfg, settings.modes, apartment_esdf, m, r, seed=2)
        for i in range(3):
            res = fu.step(x, now_s=0.05 * i)
        out.append((res.states, fu.U.copy()))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
