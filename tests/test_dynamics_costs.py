"""Dynamics against closed form; each guide cost's sign and minimum; the bias decay."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from vlmppi.modes import GuideContext
from vlmppi.modes.aggressive import guide_cost_aggressive
from vlmppi.modes.high_fly import altitude_reference, guide_cost_high_fly
from vlmppi.modes.hug import guide_cost_hug
from vlmppi.modes.safe_center import guide_cost_safe_center
from vlmppi.modes.shortest import guide_cost_shortest
from vlmppi.planning import costs
from vlmppi.planning.dynamics import rollout

CUSTOM_MODE = Path(__file__).resolve().parents[1] / "examples" / "custom_mode.py"


def test_rollout_matches_constant_acceleration_closed_form():
    H, dt = 20, 0.1
    x0 = torch.tensor([1.0, -2.0, 0.5, 0.3, 0.0, -0.1, 0.2])
    a = torch.tensor([0.5, -1.0, 0.25])
    r = 0.3
    u = torch.cat([a, torch.tensor([r])]).view(4, 1).expand(4, H).clone()
    p, v, yaw = rollout(x0, u, dt)
    t = torch.arange(1, H + 1) * dt
    p_exact = x0[0:3, None] + x0[3:6, None] * t + 0.5 * a[:, None] * t**2
    v_exact = x0[3:6, None] + a[:, None] * t
    assert torch.allclose(p, p_exact, atol=1e-5)
    assert torch.allclose(v, v_exact, atol=1e-5)
    assert torch.allclose(yaw, x0[6] + r * t, atol=1e-6)


def test_rollout_batches_any_leading_shape():
    u = torch.randn(4, 6, 128, 32)
    p, v, yaw = rollout(torch.zeros(7), u, 0.1)
    assert p.shape == (3, 6, 128, 32) and yaw.shape == (6, 128, 32)
    # each sample rolls out on its own: compare one against a loop of Euler-exact steps
    pp, vv = np.zeros(3), np.zeros(3)
    for h in range(32):
        a = u[0:3, 2, 7, h].numpy()
        pp = pp + vv * 0.1 + 0.5 * a * 0.01
        vv = vv + a * 0.1
    assert np.allclose(p[:, 2, 7, -1].numpy(), pp, atol=1e-4)
    # the step lengths are those between consecutive positions
    steps = rollout(torch.zeros(7), u, 0.1, with_steps=True)[3]
    prev = torch.cat([torch.zeros(3, 6, 128, 1), p[..., :-1]], dim=-1)
    assert torch.allclose(steps, (p - prev).norm(dim=0), atol=1e-5)


def batch(e_lat=0.0, z=1.0, v=(0.0, 0.0, 0.0), d=1.0, gap=None, H=4):
    """A RolloutBatch of one sample, every quantity given directly (shape (1, H))."""
    f = lambda x: torch.full((1, H), float(x))  # noqa: E731
    vx, vy, vz = v
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    return costs.RolloutBatch(
        p=torch.stack([f(0), f(e_lat), f(z)]),
        v=torch.stack([f(vx), f(vy), f(vz)]),
        yaw=f(0),
        d=f(d),
        gap=f(d - 0.16 if gap is None else gap),
        e_lat=f(e_lat),
        e_axis_sq=f(e_lat**2 + (z - 1.0) ** 2),
        speed=f(speed),
        v_long=f(vx),
        v_goal=f(vx),
        dist_goal=f(5.0),
        fade=f(1.0),
        t=torch.arange(1, H + 1) * 0.1,
    )


def scalar(c):
    return float(c.mean())


def test_shortest_minimum_on_axis_and_rewards_forward_speed():
    c = lambda **k: scalar(guide_cost_shortest(batch(**k), w_lat=2.0, alpha_fwd=3.0))  # noqa: E731
    assert c(e_lat=0.0) < c(e_lat=0.5) and c(e_lat=0.0) < c(e_lat=-0.5)
    assert c(e_lat=0.5) == pytest.approx(c(e_lat=-0.5))
    assert c(v=(1.0, 0, 0)) < c(v=(0.0, 0, 0)) < c(v=(-1.0, 0, 0))


def test_safe_center_rewards_clearance_up_to_its_saturation():
    c = lambda **k: scalar(guide_cost_safe_center(batch(**k), w_cen=0.5, w_clr=8.0, d_max_m=1.0))  # noqa
    assert c(d=0.3) > c(d=0.6) > c(d=1.0)
    assert c(d=1.0) == pytest.approx(c(d=2.0))  # saturated
    assert c(e_lat=0.0) < c(e_lat=0.4)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_hug_minimum_at_its_side_and_barrier_on_the_other(side):
    c = lambda e: scalar(guide_cost_hug(batch(e_lat=e), side, w_trk=6.0, w_barr=40.0, delta_ref_m=0.9))  # noqa
    grid = np.linspace(-2, 2, 401)
    best = grid[int(np.argmin([c(e) for e in grid]))]
    assert best == pytest.approx(side * 0.9, abs=0.011)
    # the one-sided barrier: crossing to the wrong side costs more than the same distance past delta_ref
    assert c(-side * 0.5) > c(side * 2.3)
    assert c(side * 0.9) == pytest.approx(0.0)


def test_high_fly_tracks_z_ref_and_rewards_progress_early():
    r = batch(z=2.0)
    z_ref = altitude_reference(1.0, 2.0, 1.0, torch.full((1, 4), 5.0), r.t, z_ramp_s=0.2, descend_radius_m=1.8)
    assert torch.allclose(z_ref[0, 1:], torch.tensor(2.0))  # reached the cruise altitude after the ramp
    assert z_ref[0, 0] == pytest.approx(1.5)  # halfway up the ramp at t = 0.1 of 0.2 s
    near_goal = altitude_reference(2.0, 2.4, 1.0, torch.full((1, 4), 0.0), r.t, 0.1, 1.8)
    assert torch.allclose(near_goal, torch.tensor(1.0))  # back to the goal's altitude at the goal
    kw = dict(w_z=8.0, alpha0=3.0, alpha_decay=0.95, eta_max=1.5, horizon_s=0.4)
    at = lambda z, v=(0, 0, 0): guide_cost_high_fly(batch(z=z, v=v), torch.full((1, 4), 2.0), **kw)  # noqa
    assert scalar(at(2.0)) < scalar(at(1.6)) and scalar(at(2.0)) < scalar(at(2.4))
    fwd = at(2.0, (1.0, 0, 0))[0]
    assert fwd[0] < 0  # early in the horizon forward speed pays (alpha large, eta small) ...
    assert fwd[-1] > fwd[0]  # ... and later the damping eta(t) grows while alpha(t) decays


def test_aggressive_rewards_speed_to_goal_and_allows_a_loose_margin():
    c = lambda **k: scalar(guide_cost_aggressive(batch(**k), beta=6.0, w_soft=300.0, eps_loose_m=0.06))  # noqa
    assert c(v=(2.0, 0, 0)) < c(v=(1.0, 0, 0)) < c(v=(0.0, 0, 0))
    assert c(gap=0.06) == pytest.approx(c(gap=0.5))  # nothing to pay beyond eps_loose
    assert c(gap=0.0) > c(gap=0.06)


@pytest.mark.parametrize("goal_z", [1.0, 2.0])
def test_axis_deviation_is_the_distance_to_the_start_goal_line(goal_z):
    m = costs.MissionTensors(
        start=(0.0, 0.0, 1.0), goal=(4.0, 0.0, goal_z), n_long=(1.0, 0.0, 0.0), n_lat=(0.0, 1.0, 0.0)
    )
    p = torch.tensor([[-1.0, 1.0, 2.0, 5.0], [0.5, -0.2, 0.0, 1.0], [1.0, 1.3, 2.0, 0.4]])
    line_z = 1.0 + (goal_z - 1.0) * torch.clamp(p[0] / 4.0, 0.0, 1.0)
    expected = p[1] ** 2 + (p[2] - line_z) ** 2
    assert torch.allclose(costs.axis_deviation_sq(p, costs.lateral_offset(p, m), m), expected)


def test_collisions_catch_thin_walls_and_stay_crashed():
    d = torch.tensor([[1.0, 0.5, 0.2, 0.2, 0.5]])
    step = torch.tensor([[0.1, 0.1, 0.1, 0.8, 0.1]])  # the 4th step jumps 0.8 m with 0.2 m free at both ends
    hit = costs.collisions(d, torch.tensor(1.0), step, radius=0.16)
    assert hit.tolist() == [[False, False, False, True, True]]
    hit = costs.collisions(torch.tensor([[1.0, 0.1, 1.0]]), torch.tensor(1.0), torch.full((1, 3), 0.1), 0.16)
    assert hit.tolist() == [[False, True, True]]


def test_the_contact_hull_grows_with_the_speed():
    """A state 0.18 m from an obstacle is free at rest (hull 0.16 m) and in contact at 1 m/s (0.16 + 0.03 m)."""
    d = torch.tensor([[1.0, 0.18, 1.0]])
    step = torch.full((1, 3), 0.05)
    for speed, crashed in ((0.0, False), (1.0, True)):
        hull = costs.contact_radius(0.16, torch.full((1, 3), speed), 0.03)
        assert bool(costs.collisions(d, torch.tensor(1.0), step, hull)[0, 1]) is crashed


def test_bias_decays_as_gamma_to_the_t(settings, apartment, apartment_esdf):
    from vlmppi.planning.ensemble import MppiEnsemble

    ens = MppiEnsemble(settings.planning, settings.modes, apartment_esdf, apartment.mission, settings.vehicle.radius_m)
    g = settings.planning.bias_gamma
    k = 2  # left_hug: mu_bias = (0, +a_lat, 0, 0) in the mission frame; the axis is +x, left is +y
    a_lat = settings.modes.left_hug.bias[1]
    expected = a_lat * g ** np.arange(ens.H)
    assert np.allclose(ens.bias[1, k].numpy(), expected, rtol=1e-5)
    assert np.allclose(ens.bias[0, k].numpy(), 0.0) and np.allclose(ens.bias[2, k].numpy(), 0.0)
    assert np.allclose(ens.bias[:, 0].numpy(), 0.0)  # shortest has none


def test_optimal_trajectory_path_matches_the_batched_one(settings, apartment, apartment_esdf):
    """The numpy path that rolls out each mode's updated mean agrees with the torch batch functions."""
    from vlmppi.planning.ensemble import MppiEnsemble

    ens = MppiEnsemble(settings.planning, settings.modes, apartment_esdf, apartment.mission, settings.vehicle.radius_m)
    x = np.array([0.0, 0.0, 1.0, 0.5, 0.1, 0.0, 0.2])
    for i in range(10):
        res = ens.step(x, now_s=0.05 * i)
    x0 = torch.tensor(x, dtype=torch.float32)
    u = torch.minimum(torch.maximum((ens.U + ens.bias)[:, :, None], ens.u_lo), ens.u_hi)
    p, v, yaw = rollout(x0, u, ens.dt)
    d = apartment_esdf.query_planar(p)[:, 0]
    assert np.allclose(res.states[:, 1:, 0:3], p[:, :, 0].permute(1, 2, 0).numpy(), atol=1e-4)
    assert np.allclose(res.states[:, 1:, 3:6], v[:, :, 0].permute(1, 2, 0).numpy(), atol=1e-4)
    assert np.allclose(res.states[:, 1:, 6], yaw[:, 0].numpy(), atol=1e-4)
    assert np.allclose(res.min_gap, (d - ens.radius).min(-1).values.numpy(), atol=1e-4)
    steps = rollout(x0, u, ens.dt, with_steps=True)[3]
    hit = costs.collisions(d, ens._d0, steps[:, 0], ens.radius).any(-1).numpy()
    assert np.array_equal(res.feasible, (res.min_gap >= 0) & ~hit)
    assert np.allclose(res.states[:, 0], x)


@pytest.mark.parametrize(
    "order", [[0, 1, 2, 3, 4, 5], [5, 3, 1, 4, 0, 2], [2], [4, 0], [0, 1, 2, 3, 4, 5, 6], [6, 4], [4, 6, 6]]
)
def test_batched_guide_equals_each_modes_own_function(settings, order, extra_mode=None):
    """guides.EnsembleGuide, all modes in one pass, against each mode's guide_cost + guide_offset row by row;
    index 6 is the example plug-in (low_fly), which shares high_fly's altitude term."""
    from vlmppi.modes import MODES, registered
    from vlmppi.planning.guides import EnsembleGuide

    K, N, H, dt = len(order), 16, 32, 0.1
    g = torch.Generator().manual_seed(3)
    m = costs.MissionTensors(
        start=(0.0, 0.0, 1.0), goal=(6.0, 2.0, 1.5), n_long=(0.948683, 0.316228, 0.0), n_lat=(-0.316228, 0.948683, 0.0)
    )
    p = torch.randn(3, K, N, H, generator=g) * 2.0 + torch.tensor([3.0, 1.0, 1.5]).view(3, 1, 1, 1)
    v = torch.randn(3, K, N, H, generator=g)
    d = torch.rand(K, N, H, generator=g) * 1.5 - 0.2
    to_goal = torch.tensor(m.goal).view(3, 1, 1, 1) - p
    dist = (to_goal * to_goal).sum(0).sqrt()
    t = torch.arange(1, H + 1) * dt
    r = costs.RolloutBatch(
        p=p,
        v=v,
        yaw=torch.zeros(K, N, H),
        d=d,
        gap=d - 0.16,
        e_lat=costs.lateral_offset(p, m),
        speed=(v * v).sum(0).sqrt(),
        v_long=v[0] * m.n_long[0] + v[1] * m.n_long[1],
        dist_goal=dist,
        fade=torch.ones(K, N, H),
        t=t,
        m=m,
    )
    ctx = GuideContext(t=t, horizon_s=H * dt, start=m.start, goal=m.goal, z_floor=0.1, z_now=1.2)
    with registered(CUSTOM_MODE):
        modes = [MODES[i] for i in order]
        params = [settings.modes.params(mode.key) for mode in modes]
        if order[-1] == 6:  # two low_fly rows side by side get different weights: the stacked path
            params[-1] = params[-1].model_copy(update={"height_m": 0.9, "w_z": 3.0})
        expected = torch.stack(
            [
                (mode.guide_cost(r.rows(slice(k, k + 1)), mc, ctx) + mode.guide_offset(mc, ctx))[0]
                for k, (mode, mc) in enumerate(zip(modes, params))
            ]
        )
        fused = EnsembleGuide(modes, params, ctx)
        assert torch.allclose(fused(r, 1.2), expected, rtol=1e-5, atol=1e-4)
        r.to_goal = to_goal  # the ensemble hands over goal - p; the same result
        assert torch.allclose(fused(r, 1.2), expected, rtol=1e-5, atol=1e-4)


class OnlyGuideCost:
    """A mode that writes only guide_cost (no guide_terms): the batched pass runs it on its own row."""

    from vlmppi.modes import Mode as _Mode

    class Mode(_Mode):
        key, name, colour, colour_name, description = "sideways", "Sideways", "#123456", "navy", "drifts"

        def guide_cost(self, r, p, ctx):
            return 2.0 * r.e_lat * r.e_lat - 0.5 * r.speed + ctx.z_now * r.d


def test_a_mode_with_only_a_guide_cost_joins_the_batched_pass(settings):
    from vlmppi.modes import MODES, ModeParams
    from vlmppi.planning.guides import EnsembleGuide

    K, N, H = 3, 8, 6
    g = torch.Generator().manual_seed(5)
    m = costs.MissionTensors(start=(0.0, 0.0, 1.0), goal=(5.0, 0.0, 1.0), n_long=(1.0, 0.0, 0.0), n_lat=(0.0, 1.0, 0.0))
    p = torch.randn(3, K, N, H, generator=g) + 1.0
    v = torch.randn(3, K, N, H, generator=g)
    d = torch.rand(K, N, H, generator=g)
    r = costs.RolloutBatch(
        p=p, v=v, yaw=torch.zeros(K, N, H), d=d, gap=d - 0.16, e_lat=p[1], speed=v.norm(dim=0), v_long=v[0],
        dist_goal=torch.full((K, N, H), 3.0), fade=torch.ones(K, N, H), t=torch.arange(1, H + 1) * 0.1, m=m,
    )  # fmt: skip
    ctx = GuideContext(t=r.t, horizon_s=H * 0.1, start=m.start, goal=m.goal, z_now=1.3)
    own = OnlyGuideCost.Mode()
    modes, params = [MODES[0], own, MODES[2]], [settings.modes.shortest, ModeParams(), settings.modes.left_hug]
    J = EnsembleGuide(modes, params, ctx)(r, 1.3)
    # row 1: 2 e_lat^2 - 0.5 |v| + z_now d, no offset (the default lift is 0)
    assert torch.allclose(J[1], 2.0 * p[1, 1] ** 2 - 0.5 * r.speed[1] + 1.3 * d[1], atol=1e-5)
    expected0 = modes[0].guide_cost(r.rows(slice(0, 1)), params[0], ctx)[0] + modes[0].guide_offset(params[0], ctx)
    assert torch.allclose(J[0], expected0, atol=1e-4)
