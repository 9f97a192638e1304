"""vlmppi command line: fly | bench | table (more commands join as their rooms land).

Every bad input ends in one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from pathlib import Path

USAGE_ERROR = 2


class UsageError(Exception):
    pass


def _scene_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", default="apartment", help="bundled scene name or a path to an MJCF file")
    p.add_argument("--start", help="x,y,z in metres (required for an MJCF without a mission)")
    p.add_argument("--goal", help="x,y,z in metres")


def _load(args):
    from .config import Settings
    from .world.scene import load_scene

    settings = _apply_args(Settings(), args)
    scene = load_scene(args.scene, settings.world.scenes_dir, start=args.start, goal=args.goal)
    return settings, scene


def _apply_args(settings, args):
    if getattr(args, "no_record", False):
        settings.record.enabled = False
    if getattr(args, "selector", None):
        settings.grounding.selector = args.selector
    if getattr(args, "latency", None) is not None:
        settings.grounding.offline.latency_s = args.latency
    return settings


def cmd_fly(args) -> int:
    from .modes import resolve_mode
    from .runtime.flight import fly_language, fly_mode, world_for, write_track_csv

    language = args.prompt is not None or bool(args.at)
    if language and args.mode is not None:
        raise UsageError("give either --mode (MPPI alone) or --prompt/--at (language-conditioned), not both")
    try:
        mode = resolve_mode(args.mode if args.mode is not None else "shortest")
    except ValueError as e:
        raise UsageError(str(e)) from None
    settings, scene = _load(args)
    if args.timeout is not None:
        settings.mission.timeout_s = args.timeout
    if args.time_scale < 0:
        raise UsageError(f"--time-scale must be >= 0, got {args.time_scale}")
    if language:
        from .grounding.scheduler import InstructionError
        from .grounding.selectors import SelectorError, make_selector

        instructions = ([(0.0, args.prompt)] if args.prompt is not None else []) + [(float(t), x) for t, x in args.at]
        try:
            selector = make_selector(settings)
            esdf = world_for(scene, settings)
            flight = fly_language(
                settings, scene, instructions, selector=selector, seed=args.seed, esdf=esdf, time_scale=args.time_scale
            )
        except (InstructionError, SelectorError) as e:
            raise UsageError(str(e)) from None
        out = {"scene": scene.name, "selector": selector.name, "seed": args.seed, **flight.summary}
    else:
        esdf = world_for(scene, settings)
        flight = fly_mode(settings, scene, mode.index, seed=args.seed, esdf=esdf, time_scale=args.time_scale)
        out = {"scene": scene.name, "mode": mode.key, "seed": args.seed, **flight.summary}
    out["record"] = str(flight.record) if flight.record else None
    if args.out:
        write_track_csv(flight.result, args.out)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:>24}: {v}")
    return 0


def cmd_ground(args) -> int:
    from .grounding.scheduler import InstructionError
    from .grounding.selectors import SelectorError
    from .runtime.ground import ground

    settings, scene = _load(args)
    try:
        res = ground(settings, scene, args.prompt, overlay_path=args.overlay, seed=args.seed)
    except (InstructionError, SelectorError) as e:
        raise UsageError(str(e)) from None
    payload = res[0] if len(res) == 1 else res
    if args.json:
        print(json.dumps(payload))
    else:
        for r in res:
            print(f"{r['prompt']!r} -> {r['index']} {r['key']} ({r['outcome']}, {r['latency_s']:.3f} s): {r['reason']}")
    return 0


def cmd_serve(args) -> int:
    from .config import Settings
    from .grounding.selectors import SelectorError
    from .runtime.service import MissionService
    from .server.app import create_app, is_loopback

    settings = Settings()
    _apply_args(settings, args)
    try:
        service = MissionService(
            settings,
            scene=args.scene,
            start=args.start,
            goal=args.goal,
            selector=args.selector,
            time_scale=args.time_scale,
        )
    except SelectorError as e:
        raise UsageError(str(e)) from None
    viser_port = None
    bridge = None
    if args.viser_port:
        from .server.viser_bridge import ViserBridge

        bridge = ViserBridge(service, host=args.host, port=args.viser_port)
        viser_port = args.viser_port
    app = create_app(service, host=args.host, viser_port=viser_port)
    service.start_thread()
    if bridge:
        bridge.start()
    if not is_loopback(args.host) and not os.environ.get("VLMPPI_TOKEN"):
        print(
            "vlmppi serve: warning: bound to a non-loopback address without VLMPPI_TOKEN: control is disabled, "
            "clients can only watch",
            file=sys.stderr,
        )
    print(
        f"vlmppi console: http://{args.host}:{args.port}/  (3D view: "
        f"{f'http://{args.host}:{viser_port}/' if viser_port else 'off'}; API docs: /docs)",
        flush=True,
    )
    return _run_console(app, args, service, bridge)


def _run_console(app, args, service, bridge) -> int:
    """uvicorn until Ctrl-C or SIGTERM, then the 3D view and the service stop (the flight record is closed)."""
    import signal

    import uvicorn

    # uvicorn re-raises SIGTERM once it has shut down; as SystemExit it ends through the `finally` below
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))

    class Server(uvicorn.Server):
        def handle_exit(self, sig, frame):
            app.state.stopping.set()  # the open streams (MJPEG, telemetry) end, so the shutdown is quick
            super().handle_exit(sig, frame)

    config = uvicorn.Config(app, host=args.host, port=args.port, log_level="warning", timeout_graceful_shutdown=3)
    try:
        Server(config).run()
    finally:
        if bridge:
            bridge.stop()
        service.stop()
    return 0


def cmd_runs(args) -> int:
    from .config import Settings
    from .runtime.records import list_runs

    root = Path(args.dir) if args.dir else Settings().record.dir
    runs = list_runs(root)
    if args.json:
        print(json.dumps(runs))
        return 0
    if not runs:
        print(f"no flight records under {root}")
        return 0
    print(f"{'record':<58} {'scene':<10} {'started':<19} {'duration':>8}  {'outcome':<12} modes")
    for r in runs:
        print(
            f"{r['path']:<58} {r['scene']:<10} {r['started']:<19} {r['duration_s']:>7.1f}s  {r['outcome']:<12} "
            f"{', '.join(r['modes'])}"
        )
    return 0


def cmd_replay(args) -> int:
    from .config import Settings
    from .runtime.records import RecordError
    from .runtime.replay import ReplayService
    from .server.app import create_app

    if args.speed <= 0 or args.speed > 64:
        raise UsageError(f"--speed must be in (0, 64], got {args.speed}")
    try:
        service = ReplayService(Settings(), Path(args.record), speed=args.speed)
    except RecordError as e:
        raise UsageError(str(e)) from None
    bridge = None
    if args.viser_port:
        from .server.viser_bridge import ViserBridge

        bridge = ViserBridge(service, host=args.host, port=args.viser_port)
    app = create_app(service, host=args.host, viser_port=args.viser_port or None)
    service.start_thread()
    if bridge:
        bridge.start()
    print(f"vlmppi replay of {args.record} ({service.duration_s:.1f} s): http://{args.host}:{args.port}/", flush=True)
    return _run_console(app, args, service, bridge)


def cmd_schema(args) -> int:
    from .server.models import api_schema_text

    text = api_schema_text()
    if args.out:
        Path(args.out).write_text(text)
    else:
        print(text, end="")
    return 0


def cmd_eval(args) -> int:
    from .eval.suite import run_eval

    settings, scene = _load(args)
    if args.trials < 1:
        raise UsageError("--trials must be at least 1")
    from .modes import resolve_mode

    try:
        modes = [resolve_mode(m).key for m in args.modes.split(",")] if args.modes else None
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.address and args.executor != "ray":
        raise UsageError("--address goes with --executor ray")
    from .eval.trials import FlightsFailed

    try:
        res = run_eval(
            settings,
            scene,
            args.suite,
            args.trials,
            args.workers,
            Path(args.out),
            progress=not args.json,
            modes=modes,
            executor=args.executor,
            address=args.address,
        )
    except FlightsFailed as e:
        print(f"vlmppi eval: {e}; the finished flights are kept in {Path(args.out) / 'flights'}", file=sys.stderr)
        print("vlmppi eval: run the same command again to fly only the missing ones", file=sys.stderr)
        return 1
    summary = {
        "out": str(Path(args.out).resolve()),
        "wall_s": res["wall_s"],
        **{s: {k: v for k, v in d.items() if k != "rows"} for s, d in res["suites"].items()},
    }
    print(json.dumps(summary) if args.json else f"wrote {Path(args.out) / 'report.md'} ({json.dumps(summary)})")
    return 0


def cmd_bench(args) -> int:
    from .bench import run_bench

    res = run_bench(
        iterations=args.iterations, scene_name=args.scene, flight=not args.no_flight, startup=not args.no_startup
    )
    if args.json:
        print(json.dumps(res))
    else:
        print(json.dumps(res, indent=2))
    return 0


def cmd_table(args) -> int:
    from .eval.modes_table import modes_table

    settings, scene = _load(args)
    from .modes import resolve_mode

    try:
        modes = [resolve_mode(m).index for m in args.modes.split(",")] if args.modes else None
    except ValueError as e:
        raise UsageError(str(e)) from None
    table = modes_table(settings, scene, trials=args.trials, workers=args.workers, modes=modes, progress=not args.json)
    if args.json:
        print(json.dumps(table))
    else:
        from .eval.modes_table import format_table

        print(format_table(table))
    return 0 if table["all_reached"] else 1


def cmd_config(args) -> int:
    from .config import MACHINE_PATHS, Settings, settings_yaml

    skip = frozenset() if args.machine_paths else MACHINE_PATHS
    print("# vlmppi settings (generated by `vlmppi config`). Override any value with VLMPPI_<SECTION>__<NAME>.")
    print(settings_yaml(Settings(), skip))
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vlmppi", description=__doc__.splitlines()[0])
    ap.add_argument("-v", "--verbose", action="store_true")
    sub = ap.add_subparsers(dest="cmd", required=True)

    f = sub.add_parser("fly", help="fly one mode headless (MuJoCo, SimClock)")
    _scene_args(f)
    f.add_argument("--mode", help="mode key or index 0-5 (default shortest), flown by MPPI alone")
    f.add_argument("--prompt", help="fly language-conditioned from this instruction")
    f.add_argument(
        "--at",
        nargs=2,
        action="append",
        default=[],
        metavar=("T", "TEXT"),
        help="at sim time T seconds, give the selector a new instruction (repeatable)",
    )
    f.add_argument("--selector", choices=["offline", "openai", "gemini"])
    f.add_argument("--latency", type=float, help="the offline selector's synthetic latency, seconds")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--timeout", type=float, help="sim seconds before the flight is called a timeout")
    f.add_argument("--out", help="write the flown track as CSV")
    f.add_argument("--json", action="store_true", help="last stdout line is one JSON object")
    f.add_argument("--no-record", action="store_true", help="do not write the flight record (MCAP)")
    f.add_argument(
        "--time-scale",
        type=float,
        default=0.0,
        help="pace to this multiple of real time; 0 (default) flies as fast as the CPU allows",
    )
    f.set_defaults(fn=cmd_fly)

    g = sub.add_parser("ground", help="plan the candidates at the start, draw the overlay, ask the selector")
    _scene_args(g)
    g.add_argument("--prompt", action="append", required=True, help="an instruction (repeatable)")
    g.add_argument("--selector", choices=["offline", "openai", "gemini"])
    g.add_argument("--overlay", help="save the overlay image (PNG)")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--json", action="store_true", help="last stdout line: one JSON object, or a list for many prompts")
    g.set_defaults(fn=cmd_ground)

    sv = sub.add_parser("serve", help="the operator console: mission loop, API, page and 3D view")
    _scene_args(sv)
    sv.add_argument("--selector", choices=["offline", "openai", "gemini"])
    sv.add_argument("--host", default="127.0.0.1")
    sv.add_argument("--port", type=int, default=8000)
    sv.add_argument("--viser-port", type=int, default=8080, help="0 turns the 3D view off")
    sv.add_argument("--time-scale", type=float, default=1.0, help="sim speed x real time; 0 = as fast as possible")
    sv.add_argument("--latency", type=float, help="the offline selector's synthetic latency, seconds")
    sv.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    sv.set_defaults(fn=cmd_serve)

    rp = sub.add_parser("replay", help="the console showing a recorded flight (MCAP) on a timeline")
    rp.add_argument("record", help="a flight record, e.g. runs/<time>-<scene>/flight.mcap")
    rp.add_argument("--speed", type=float, default=1.0, help="replay speed x real time")
    rp.add_argument("--host", default="127.0.0.1")
    rp.add_argument("--port", type=int, default=8000)
    rp.add_argument("--viser-port", type=int, default=8080, help="0 turns the 3D view off")
    rp.set_defaults(fn=cmd_replay)

    rn = sub.add_parser("runs", help="list recorded flights: scene, duration, modes, outcome")
    rn.add_argument("--dir", help="where the run folders are (default: record.dir, ./runs)")
    rn.add_argument("--json", action="store_true")
    rn.set_defaults(fn=cmd_runs)

    b = sub.add_parser("bench", help="planner and flight benchmarks")
    b.add_argument("--iterations", type=int, default=200)
    b.add_argument("--scene", default="apartment")
    b.add_argument("--no-flight", action="store_true", help="skip the 15 s headless flight timing")
    b.add_argument("--no-startup", action="store_true", help="skip startup_s (a `fly` in a new process)")
    b.add_argument("--json", action="store_true")
    b.set_defaults(fn=cmd_bench)

    t = sub.add_parser("table", help="all six modes x N seeds, MPPI alone: the flight-core signature table")
    _scene_args(t)
    t.add_argument("--trials", type=int, default=5)
    t.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    t.add_argument("--modes", help="comma-separated subset of modes (keys or indices); default all six")
    t.add_argument("--json", action="store_true")
    t.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    t.set_defaults(fn=cmd_table)
    e = sub.add_parser("eval", help="the paper's tables and figures, headless, into --out")
    _scene_args(e)
    e.add_argument("--suite", choices=["modes", "language", "all"], default="all")
    e.add_argument("--trials", type=int, default=5)
    e.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    e.add_argument("--out", default="results")
    e.add_argument("--modes", help="comma-separated subset of modes; default all six")
    e.add_argument("--selector", choices=["offline", "openai", "gemini"])
    e.add_argument("--json", action="store_true")
    e.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    e.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help="local: --workers processes here; ray: one task per flight on Ray (pip install '.[ray]')",
    )
    e.add_argument("--address", help="with --executor ray: join the cluster at this address (default: a local Ray)")
    e.set_defaults(fn=cmd_eval)

    sc = sub.add_parser("schema", help="the JSON schema of the API messages (shared/api.schema.json)")
    sc.add_argument("--out")
    sc.set_defaults(fn=cmd_schema)

    c = sub.add_parser("config", help="print the effective settings as commented YAML")
    c.add_argument("--machine-paths", action="store_true", help="include cache and scene folders")
    c.set_defaults(fn=cmd_config)
    return ap


def _is_scene_error(e: Exception) -> bool:
    """A SceneError, checked without importing world.scene (it imports MuJoCo): if that module was
    never imported, nothing raised one."""
    scene = sys.modules.get("vlmppi.world.scene")
    return scene is not None and isinstance(e, scene.SceneError)


def main(argv: list[str] | None = None) -> int:
    # one BLAS/OpenMP thread per process unless the user chose: concurrent vlmppi processes then share
    # the cores instead of spinning against each other (planning.threads sets the planner's own)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    ap = build_parser()
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(message)s")
    try:
        return args.fn(args)
    except UsageError as e:
        print(f"vlmppi {args.cmd}: error: {e}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `vlmppi runs | head`: the reader left; not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as e:  # a bug, not bad input: one line, the traceback with --verbose
        if _is_scene_error(e):
            print(f"vlmppi {args.cmd}: error: {e}", file=sys.stderr)
            return USAGE_ERROR
        if args.verbose:
            raise
        print(
            f"vlmppi {args.cmd}: internal error: {type(e).__name__}: {e} (run with -v for the traceback)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
