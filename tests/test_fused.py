"""The fused step (planning/fused) against the torch reference: each cost term on the same states, the
whole step on the same samples (every mode, random states and nominal sequences), and its noise."""

import numpy as np
import pytest
import torch
from scipy import stats

from vlmppi.modes import MODES
from vlmppi.modes.aggressive import guide_cost_aggressive
from vlmppi.modes.hug import guide_cost_hug
from vlmppi.modes.safe_center import guide_cost_safe_center
from vlmppi.planning import costs
from vlmppi.planning.dynamics import rollout
from vlmppi.planning.ensemble import MppiEnsemble
from vlmppi.planning.fused import kernel, noise, tables
from vlmppi.planning.fused.planner import FusedEnsemble
from vlmppi.world.scene import Mission


def _mission(goal_z: float) -> Mission:
    return Mission(start=np.array([0.0, 0.0, 1.0]), goal=np.array([7.0, 2.0, goal_z]))


@pytest.fixture(scope="module")
def bent_room(tmp_path_factory):
    """A generated room with an obstacle on the start-goal axis (world/generate.py, seed 4): every mode's
    route bends around it, so the route frame, its tangent and the cost-to-go differ from the line's."""
    from vlmppi.config import Settings
    from vlmppi.runtime.flight import world_for
    from vlmppi.world.generate import generate_room
    from vlmppi.world.scene import load_scene

    room = generate_room(4)
    assert room.axis_obstacle
    folder = tmp_path_factory.mktemp("bent_room")
    (folder / "scene.xml").write_text(room.xml)
    s = Settings()
    s.planning.routes.cache_dir = folder / "routes"
    csv = lambda p: ",".join(str(v) for v in p)  # noqa: E731
    scene = load_scene(str(folder / "scene.xml"), s.world.scenes_dir, start=csv(room.start), goal=csv(room.goal))
    return s, scene, world_for(scene, s)


def _planning(settings, routed: bool, smoothing_window: int | None = None):
    update = {"routes": settings.planning.routes.model_copy(update={"enabled": routed})}
    if smoothing_window is not None:
        update["smoothing_window"] = smoothing_window
    return settings.planning.model_copy(update=update)


def _world(which, settings, apartment, apartment_esdf, bent_room, goal_z=1.0):
    """(settings, esdf, mission) of the apartment (with a goal off its axis) or the generated room."""
    if which == "apartment":
        return settings, apartment_esdf, _mission(goal_z)
    s, scene, esdf = bent_room
    return s, esdf, scene.mission


def _captured_batch(ens: MppiEnsemble, x0: torch.Tensor, u: torch.Tensor, z_now: float):
    """The RolloutBatch MppiEnsemble._score builds (routed or on the line), caught as it reaches the
    guide, and the total cost _score returns."""
    seen = {}
    guide = ens.guide

    def catch(r, z):
        seen["r"] = r
        return guide(r, z)

    ens.guide = catch
    try:
        with torch.inference_mode():
            S = ens._score(x0, u, z_now)
    finally:
        ens.guide = guide
    return seen["r"], S


@pytest.mark.parametrize(
    "where,routed,modes,goal_z",
    [
        ("apartment", False, [0, 1, 2, 3, 4, 5], 1.0),
        ("apartment", False, [5, 3, 1, 4, 0, 2], 1.6),
        ("apartment", True, [0, 1, 2, 3, 4, 5], 1.0),
        ("apartment", True, [4, 2], 0.7),
        ("bent_room", True, [0, 1, 2, 3, 4, 5], None),
        ("bent_room", True, [3, 5, 1], None),
        ("bent_room", False, [4, 0], None),
    ],
)
def test_each_term_matches_the_reference(settings, apartment, apartment_esdf, bent_room, where, routed, modes, goal_z):
    """terms.py on the reference's own states equals what MppiEnsemble._score computes, term by term: J_nav
    (its distance: the cost-to-go when routed), J_coll (with the contact test), the control effort, the
    route frame's (or the line's) e_lat, v_long, v_goal and ||e_lat||^2, and every mode's guide (eq. 6-10,
    lifted by its offset; high_fly at its route's altitude when routed), also against each mode's own
    guide_cost; and the sum, the cost of every sample."""
    s, esdf, m = _world(where, settings, apartment, apartment_esdf, bent_room, goal_z or 1.0)
    cfg = _planning(s, routed)
    N, H = 24, 32
    ens = MppiEnsemble(cfg, s.modes, esdf, m, 0.16, modes=modes, num_samples=N)
    fu = FusedEnsemble(cfg, s.modes, esdf, m, 0.16, modes=modes, num_samples=N)
    assert (ens.route_tables is None) == (fu.route_tables is None) == (not routed)
    g = torch.Generator().manual_seed(11 + len(modes))
    start = np.asarray(m.start, dtype=np.float32)
    x0 = torch.tensor([*(start + [0.5, 0.2, 0.1]), 0.4, -0.2, 0.1, 0.3], dtype=torch.float32)
    ens._d0 = esdf.distance_at(x0[0:3].numpy())
    u = torch.randn(4, len(modes), N, H, generator=g) * 1.5  # wide: some samples reach walls and crash
    z_now = float(x0[2])
    r, S = _captured_batch(ens, x0, u, z_now)
    p, v, yaw, steps = rollout(x0, u, ens.dt, with_steps=True)
    out = np.zeros((14, len(modes), N, H), np.float32)
    f32 = np.float32
    kernel.score_terms(
        *(np.ascontiguousarray(a.numpy()) for a in (p, v, yaw, u, r.d, steps)),
        f32(ens._d0), f32(z_now), fu.coef, fu.per_step, fu.const, fu._cells, fu._frame, routed, *fu._route_arrays, out,
    )  # fmt: skip
    assert r.d.min() < ens.radius < r.d.max(), "the batch should hold both free and crashed samples"
    close = lambda a, b, tol=1e-4: np.testing.assert_allclose(a, b.numpy(), rtol=tol, atol=tol)  # noqa: E731
    nav, col = ens.cfg.nav, ens.cfg.collision
    close(out[13], r.dist_goal)
    close(out[11], r.e_lat)
    close(out[12], r.v_long)
    close(out[10], r.fade)
    nav_ref = costs.nav_cost(
        r, nav.w_goal, nav.w_terminal, nav.w_speed, ens.v_max, nav.w_yaw, ens.yaw_goal, nav.w_arrive
    )
    close(out[0], nav_ref)
    hit = costs.collisions(r.d, ens._d0, steps, costs.contact_radius(ens.radius, r.speed, col.speed_margin_s))
    close(out[1], costs.collision_cost(r, hit, col.hit_cost, col.eps_nom_m, ens.w_margin))
    close(out[2], costs.control_cost(u, ens.inv_sigma2, nav.w_ctrl))
    close(out[3], ens.guide(r, z_now), 2e-4)
    ctx = ens.guide.ctx
    for k, i in enumerate(modes):
        mode, mc, row = MODES[i], ens.mode_cfg(i), r.rows(slice(k, k + 1))
        close(out[3, k], (mode.guide_cost(row, mc, ctx) + mode.guide_offset(mc, ctx))[0], 2e-4)
        close(out[4, k], row.e_axis_sq[0])
        close(out[8, k], row.v_goal[0])
        if mode.key == "safe_center":
            close(out[6, k], guide_cost_safe_center(row, 0.0, mc.w_clr, mc.d_max_m)[0])
        if mode.key in ("left_hug", "right_hug"):
            close(out[5, k], guide_cost_hug(row, mode.side, mc.w_trk, mc.w_barr, mc.delta_ref_m)[0])
        if mode.key == "aggressive":
            close(out[9, k], guide_cost_aggressive(row, 0.0, mc.w_soft, mc.eps_loose_m)[0])
    total = out[0] + out[1] + out[2] + ens.cfg.guide_weight * out[10] * out[3]
    np.testing.assert_allclose(total.sum(-1), S.numpy(), rtol=1e-4, atol=2e-2)
    if routed and where == "bent_room":  # the route frame is not the line's here
        e_line = costs.lateral_offset(p, ens.m)
        assert (e_line - r.e_lat).abs().max() > 0.3


def test_a_plugin_mode_runs_on_the_torch_reference_and_says_so_once(
    settings, apartment, apartment_esdf, caplog, tmp_path
):
    """examples/custom_mode.py's low_fly brings its own guide cost: the kernel has no row for it, so a
    planner with it runs the torch reference (every mode of it), logs why once, and says so in its
    ``fallback_reason`` (the flight's telemetry shows it); without it the fused step runs."""
    import logging

    from conftest import ROOT
    from vlmppi.modes import registered
    from vlmppi.planning import backend

    m, r = apartment.mission, settings.vehicle.radius_m
    t = np.arange(1, 33) * 0.1
    with registered(ROOT / "examples" / "custom_mode.py") as (low_fly,):
        assert not tables.knows(low_fly) and all(tables.knows(MODES[i]) for i in range(6))
        assert tables.mode_coefficients(low_fly, settings.modes.params("low_fly"), 1.2, 400.0, t, 3.2, True) is None
        backend._warned.clear()
        fused_cfg = settings.planning.model_copy(update={"backend": "fused"})
        with caplog.at_level(logging.WARNING, logger="vlmppi.planning.backend"):
            planners = [backend.make_ensemble(fused_cfg, settings.modes, apartment_esdf, m, r, seed=s) for s in (0, 1)]
        assert all(type(p) is MppiEnsemble and p.K == 7 for p in planners)
        assert "low_fly" in planners[0].fallback_reason
        said = [rec.message for rec in caplog.records if "fused backend unavailable" in rec.message]
        assert len(said) == 1 and "low_fly" in said[0], said
        paper_only = backend.make_ensemble(fused_cfg, settings.modes, apartment_esdf, m, r, modes=[0, 4])
        assert type(paper_only) is FusedEnsemble
        # a flight with the plug-in: its telemetry (here read back from its record) names the fallback
        from vlmppi.runtime.flight import fly_mode
        from vlmppi.runtime.records import read_record

        s = settings.model_copy(deep=True)
        s.mission.timeout_s = 0.3
        s.planning.backend = "fused"
        fly_mode(s, apartment, low_fly.index, esdf=apartment_esdf, record=tmp_path / "low_fly.mcap")
        tel = [msg for _, msg in read_record(tmp_path / "low_fly.mcap", {"/telemetry"}).messages["/telemetry"]]
        assert tel and all(t["planner_backend"] == "torch" and "low_fly" in t["planner_fallback"] for t in tel)
    fused = backend.make_ensemble(fused_cfg, settings.modes, apartment_esdf, m, r)
    assert type(fused) is FusedEnsemble and fused.backend == "fused"


def _random_nominal(ens, fu, g):
    U = (torch.randn(4, ens.K, ens.H, generator=g) * 0.8).float()
    ens.U = U.clone()
    fu.U = U.numpy().copy()


@pytest.mark.parametrize(
    "where,routed,modes,N,H,goal_z,smoothing",
    [
        ("apartment", False, None, 128, 32, 1.0, None),
        ("apartment", False, [3, 0, 5], 64, 20, 1.4, None),
        ("apartment", True, None, 128, 32, 1.0, None),
        ("apartment", True, [4, 1], 48, 40, 0.8, None),
        ("bent_room", True, None, 128, 32, None, None),
        ("bent_room", True, [2], 32, 16, None, None),
        ("apartment", True, None, 128, 32, 1.0, 9),  # planning/smoothing.py after the update
        ("bent_room", True, [5, 3], 64, 32, None, 9),
        ("apartment", False, [0], 32, 20, 1.2, 5),
        ("apartment", True, [1, 4], 200, 24, 1.0, 9),  # two blocks of stage 1 (kernel.BLOCK), the second partial
    ],
)
def test_fused_step_matches_the_reference_on_the_same_samples(
    settings, apartment, apartment_esdf, bent_room, where, routed, modes, N, H, goal_z, smoothing
):
    """Random states and nominal sequences, the same samples in both, routed or on the line, with the
    nominal's smoothing or without: the cost of each mode's mean, the updated (and smoothed) nominal
    (eq. 3-4, with the bias in the route's frame when routed), the optimal trajectories and their
    feasibility, and the progress watch's inputs (each mode's cost-to-go and its gain over the
    horizon) agree."""
    s, esdf, m = _world(where, settings, apartment, apartment_esdf, bent_room, goal_z or 1.0)
    cfg = _planning(s, routed, smoothing)
    if smoothing:  # the case would prove nothing if the smoother were the identity
        assert FusedEnsemble(cfg, s.modes, esdf, m, 0.16, modes=modes, num_samples=N, horizon=H)._smooth_T.shape[0] > 0
    r = s.vehicle.radius_m
    kw = dict(modes=modes, num_samples=N, horizon=H)
    ens = MppiEnsemble(cfg, s.modes, esdf, m, r, **kw)
    fu = FusedEnsemble(cfg, s.modes, esdf, m, r, **kw)
    g = torch.Generator().manual_seed(N + H)
    rng = np.random.default_rng(N)
    lo, hi = np.minimum(m.start, m.goal), np.maximum(m.start, m.goal)
    for _ in range(4):
        p0 = rng.uniform(lo + [0.0, -0.8, -0.3], hi + [0.0, 0.8, 0.6])
        x = np.array([*p0, *rng.normal(0, 0.6, 3), rng.normal(0, 0.5)])
        _random_nominal(ens, fu, g)
        state = ens.gen.get_state()
        eps = torch.randn(4, ens.K, ens.N, ens.H, generator=ens.gen)
        ens.gen.set_state(state)  # the reference draws these same samples in its step
        a = ens.step(x)
        b = fu.step(x, eps=eps.numpy())
        np.testing.assert_allclose(fu.bias, ens.bias.numpy(), atol=1e-6)
        np.testing.assert_allclose(b.cost, a.cost, rtol=1e-4, atol=1e-3)
        # where every sample of a mode crashed, its costs are ~2e5 and float32 resolves them to 0.016:
        # both implementations' rounding (~0.1 over the horizon) moves the weights by ~2 %
        crashed = fu._S.min(axis=1) >= s.planning.collision.hit_cost
        tol = np.where(crashed, 2e-2, 2e-3)[None, :, None]
        assert (np.abs(fu.U - ens.U.numpy()) <= tol + 1e-3 * np.abs(ens.U.numpy())).all()
        np.testing.assert_allclose(b.states, a.states, atol=2e-3)
        np.testing.assert_allclose(b.min_gap, a.min_gap, atol=2e-3)
        assert (b.feasible == a.feasible).all()
        np.testing.assert_allclose(b.cost_to_go, a.cost_to_go, atol=2e-3)
        np.testing.assert_allclose(b.progress, a.progress, atol=2e-3)
        assert b.modes == a.modes and np.array_equal(b.times, a.times)
    fu.reset_mode(0)
    ens.reset_mode(0)
    assert not fu.U[:, 0].any() and np.allclose(fu.U, ens.U.numpy(), atol=2e-2)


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
    """planning.threads > 1 spreads the mode rows over numba's threads; each row is computed as on one,
    bit for bit, also when the steps run on another thread than the one that made the planner (the
    console's loop thread; numba's thread count is per calling thread)."""
    import threading

    m, r = apartment.mission, settings.vehicle.radius_m
    x = np.concatenate([m.start, [0.2, 0.0, 0.0, 0.0]])

    def fly(threads, out):
        cfg = settings.planning.model_copy(update={"threads": threads})
        fu = FusedEnsemble(cfg, settings.modes, apartment_esdf, m, r, seed=2)
        for i in range(3):
            res = fu.step(x, now_s=0.05 * i)
        out.append((threads, res.states, fu.U.copy(), fu._S.copy()))

    out = []
    for threads in (1, 2):
        fly(threads, out)
        worker = threading.Thread(target=fly, args=(3 - threads, out))  # the other count, on a thread
        worker.start()
        worker.join()
    assert [o[0] for o in out] == [1, 2, 2, 1]
    for o in out[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(out[0][1:], o[1:])), o[0]


def test_each_modes_candidate_keeps_its_side_on_every_seed(settings, apartment, apartment_esdf):
    """Why a language flight once failed with the fused step (trial 2, "keep to the right"): planned on the
    straight line, aggressive (eq. 10 has no lateral term) passes the apartment's first obstacle left or
    right as its samples fall, and with the fused noise of the query planner's seed 7921 it went right,
    further right than right_hug's own candidate, so the selector judged right_hug not the best at
    keeping right. Not a difference of the two steps (the step is pinned to the reference above), a
    homotopy chosen by the noise; each mode's route (planning/routes.py) fixes its side once, and the
    fused step follows it: the candidates the selector sees, over many seeds, keep every mode's side."""
    from vlmppi.grounding.selectors.base import Candidates
    from vlmppi.grounding.selectors.geometry import aspect_features, falls_short

    m, r = apartment.mission, settings.vehicle.radius_m
    assert settings.planning.routes.enabled  # the default
    x = np.concatenate([m.start, [0.0, 0.0, 0.0, np.arctan2(m.n_long[1], m.n_long[0])]])
    sides = []
    for seed in range(7919, 7919 + 16):
        qp = FusedEnsemble(settings.planning, settings.modes, apartment_esdf, m, r, seed=seed)
        for _ in range(settings.grounding.query_iterations):  # as MissionLoop._query
            c = qp.step(x)
        cand = Candidates(
            states=c.states, feasible=c.feasible, min_gap=c.min_gap, mission_start=m.start, n_lat=m.n_lat,
            n_long=m.n_long, notes={},
        )  # fmt: skip
        side = aspect_features(cand)["side"]  # + = left
        for sign, row in ((-1.0, 3), (1.0, 2)):  # the selector's own rule: near enough the best that way
            assert not falls_short("side", sign * side[row], (sign * side).max()), (seed, row, side)
        sides.append(np.sign(side[[0, 5]]))  # shortest and aggressive: the side their routes take
    assert (np.array(sides) == sides[0]).all(), sides


def test_kernels_compile_for_512_bit_vectors_where_the_cpu_has_avx512_unless_the_user_chose():
    """planning/fused/__init__: the host's features plus -prefer-256-bit on an AVX-512 CPU (set before
    numba's first compilation, and passed on to the processes this one starts), numba's default
    elsewhere, and a NUMBA_CPU_FEATURES of the user's own left alone. In fresh processes: the choice
    is made once per process, at import."""
    import os
    import subprocess
    import sys

    from vlmppi.planning.fused import host_features

    probe = (
        "import os, numba, vlmppi.planning.fused; "
        "print(numba.config.CPU_FEATURES); print(os.environ.get('NUMBA_CPU_FEATURES'))"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CPU_FEATURES", "NUMBA_CPU_NAME")}

    def run(**extra):
        done = subprocess.run([sys.executable, "-c", probe], env={**env, **extra}, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout.split("\n")[:2]

    in_numba, in_env = run()
    host = host_features()
    if "+avx512f" in host.split(","):
        assert in_numba == in_env == host + ",-prefer-256-bit"
    else:
        assert in_numba == in_env == "None"
    mine = host.replace("+avx2", "-avx2") if "+avx2" in host else host + ",-avx2"  # any string of the user's
    assert run(NUMBA_CPU_FEATURES=mine) == [mine, mine]


def test_the_kernel_cache_is_keyed_by_every_file_the_kernels_import():
    """planning/fused/__init__: numba keys a cached kernel by its own file only, so the cache folder is
    named by a hash of the kernels' sources; a file they import from the package (kernel.finish compiles
    smoothing.keep_smoothed) must be hashed too, or a change to it would run stale machine code. The
    modes are read by tables.py at import, in Python, and compiled into nothing."""
    import ast
    from pathlib import Path

    from vlmppi.planning import fused

    def module_file(base: Path, dotted: str) -> Path:
        p = base.joinpath(*dotted.split("."))
        return (p / "__init__.py" if p.is_dir() else p.with_suffix(".py")).resolve()

    here = Path(fused.__file__).parent
    hashed = {(here / name).resolve() for name in fused._SOURCES}
    not_compiled = {module_file(here.parent.parent, "modes")}
    for source in [p for p in hashed if p.parent == here]:  # the kernels' files (the others' imports are Python)
        for node in ast.walk(ast.parse(source.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = source.parents[node.level - 1]
                dotted = [node.module] if node.module else [a.name for a in node.names]
                for path in (module_file(base, d) for d in dotted):
                    if path.exists() and path not in not_compiled:
                        assert path in hashed, f"{source.name} imports {path}: add it to _SOURCES"
