"""vlmppi command line: fly | ground | vlm-bench | serve | replay | runs | eval | table | bench | schema | config.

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


def _scene_args(p: argparse.ArgumentParser, default: str | None = "apartment") -> None:
    p.add_argument("--scene", default=default, help="bundled scene name or a path to an MJCF file")
    p.add_argument("--start", help="x,y,z in metres (required for an MJCF without a mission)")
    p.add_argument("--goal", help="x,y,z in metres")


def _load(args):
    from .config import Settings
    from .world.scene import load_scene

    settings = _apply_args(Settings(), args)
    scene = load_scene(args.scene, settings.world.scenes_dir, start=args.start, goal=args.goal)
    return settings, scene


def _plugin_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--mode-plugin",
        action="append",
        default=[],
        metavar="FILE",
        help="a Python file that registers extra modes (repeatable; see examples/custom_mode.py)",
    )


def _apply_args(settings, args):
    plugins = [Path(p).resolve() for p in getattr(args, "mode_plugin", [])]
    settings.modes.plugins += [p for p in plugins if p not in settings.modes.plugins]  # eval's workers load them too
    if getattr(args, "map", None):
        if not Path(args.map).is_file():
            raise UsageError(f"--map {args.map}: no such file")
        settings.world.map_file = Path(args.map).resolve()
    if getattr(args, "no_record", False):
        settings.record.enabled = False
    if getattr(args, "selector", None):
        settings.grounding.selector = args.selector
    if getattr(args, "latency", None) is not None:
        settings.grounding.offline.latency_s = args.latency
    return settings


def _report_flight(args, flight, out: dict) -> int:
    """A flight's summary (``out``) with its record, as JSON or one line per key; --out writes its track."""
    from .runtime.flight import write_track_csv

    out["record"] = str(flight.record) if flight.record else None
    if args.out:
        write_track_csv(flight.result, args.out)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:>24}: {v}")
    return 0


def cmd_fly(args) -> int:
    from .modes import resolve_mode
    from .runtime.flight import fly_language, fly_mode, world_for

    language = args.prompt is not None or bool(args.at)
    if language and args.mode is not None:
        raise UsageError("give either --mode (MPPI alone) or --prompt/--at (language-conditioned), not both")
    try:
        mode = resolve_mode(args.mode if args.mode is not None else "shortest")
    except ValueError as e:
        raise UsageError(str(e)) from None
    from .runtime.vehicles import is_real

    if is_real(args.vehicle):
        return _fly_real(args, mode, language)
    for flag in ("connect", "camera", "takeoff"):
        if getattr(args, flag):
            raise UsageError(f"--{flag} is for a real vehicle (--vehicle mavlink); the sim flies in this process")
    args.scene = args.scene or "apartment"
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
    return _report_flight(args, flight, out)


def _fly_real(args, mode, language: bool) -> int:
    from .config import Settings
    from .grounding.scheduler import InstructionError
    from .grounding.selectors import SelectorError, make_selector
    from .grounding.stream import CalibrationError
    from .runtime.real_flight import fly_real
    from .runtime.vehicles import map_scene
    from .vehicle.base import VehicleError
    from .world.scan import MapError
    from .world.scene import load_scene, parse_point

    if args.time_scale not in (0.0, 1.0):
        raise UsageError("--time-scale is for the sim: a real vehicle flies in real time")
    settings = _apply_args(Settings(), args)
    if args.timeout is not None:
        settings.mission.timeout_s = args.timeout
    sitl = args.vehicle == "betaflight-sitl"
    if sitl:  # lockstep (as fast as firmware, physics and planner go) unless paced to real time
        settings.betaflight.sitl_realtime = args.time_scale == 1.0
    try:
        if args.map and args.scene is None:
            if not args.goal:
                raise UsageError("--goal x,y,z is needed: a map from a scan has no mission")
            goal = parse_point(args.goal, "--goal")
            scene = map_scene(settings.world.map_file, settings, goal, goal)  # the start: where the drone is
        else:
            scene = load_scene(args.scene or "apartment", settings.world.scenes_dir, start=args.start, goal=args.goal)
        instructions = None
        selector = None
        if language:
            instructions = ([(0.0, args.prompt)] if args.prompt is not None else []) + [
                (float(t), x) for t, x in args.at
            ]
            selector = make_selector(settings)
        flight = fly_real(
            settings,
            scene,
            args.vehicle,
            args.connect,
            mode=None if language else mode.index,
            instructions=instructions,
            selector=selector,
            camera_source=args.camera,
            calibration=Path(args.camera_calibration) if args.camera_calibration else None,
            takeoff=args.takeoff or sitl,  # the SITL's drone starts on the floor below the start
            land=not args.no_land,
            seed=args.seed,
        )
    except (InstructionError, SelectorError, VehicleError, MapError, CalibrationError) as e:
        raise UsageError(str(e)) from None
    out = {"scene": scene.name, "seed": args.seed}
    out.update({"selector": selector.name} if language else {"mode": mode.key})
    out.update(flight.summary)
    return _report_flight(args, flight, out)


def cmd_ground(args) -> int:
    from .grounding.scheduler import InstructionError
    from .grounding.selectors import SelectorError
    from .runtime.ground import ground

    if args.dataset:
        return _ground_dataset(args)
    if not args.prompt:
        raise UsageError("give --prompt TEXT (repeatable), or --dataset DIR to render a benchmark set")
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


def _ground_dataset(args) -> int:
    from .config import Settings
    from .eval.vlm_dataset import build_dataset
    from .world.scene import list_scenes

    settings = _apply_args(Settings(), args)
    if args.generated < 0 or args.frames < 1 or args.per_frame < 1:
        raise UsageError("--generated must be >= 0, --frames and --per-frame >= 1")
    out = Path(args.dataset)
    if out.exists() and any(out.iterdir()):
        raise UsageError(f"{out} exists and is not empty: give a new folder")
    res = build_dataset(
        settings,
        out,
        list_scenes(settings.world.scenes_dir),
        generated=args.generated,
        frames_per_room=args.frames,
        per_frame=args.per_frame,
        part=args.part,
        seed=args.seed,
    )
    print(json.dumps(res) if args.json else f"wrote {res['items']} items ({res['frames']} frames) to {out}")
    return 0


def cmd_vlm_bench(args) -> int:
    from .config import Settings
    from .eval.vlm_bench import DatasetError, format_bench, load_manifest, run_bench
    from .grounding.selectors import SelectorError, make_selector

    settings = Settings()
    g = settings.grounding
    if args.base_url:
        g.openai.base_url = args.base_url
        g.gemini.base_url = args.base_url
    if args.model:
        g.openai.model = args.model
        g.gemini.model = args.model
    if args.timeout is not None:
        if args.timeout <= 0:
            raise UsageError(f"--timeout must be > 0, got {args.timeout}")
        g.timeout_s = args.timeout
    if args.limit is not None and args.limit < 1:
        raise UsageError(f"--limit must be >= 1, got {args.limit}")
    try:
        load_manifest(Path(args.dir))
        selector = make_selector(settings, args.selector)
    except (DatasetError, SelectorError) as e:
        raise UsageError(str(e)) from None

    def progress(done, total):
        if not args.json and sys.stderr.isatty():
            print(f"\r{done}/{total} items", end="\n" if done == total else "", file=sys.stderr, flush=True)

    res = run_bench(selector, Path(args.dir), limit=args.limit, progress=progress)
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1))
    print(json.dumps(res) if args.json else format_bench(res))
    return 0


def cmd_serve(args) -> int:
    from .config import Settings
    from .grounding.selectors import SelectorError
    from .grounding.stream import CalibrationError
    from .runtime.service import MissionService
    from .runtime.vehicles import is_real
    from .server.app import create_app, is_loopback
    from .vehicle.base import VehicleError

    settings = Settings()
    _apply_args(settings, args)
    if not is_real(args.vehicle) and (args.connect or args.camera):
        raise UsageError("--connect and --camera are for a real vehicle (--vehicle mavlink)")
    if args.scene is None and not (is_real(args.vehicle) and args.map):
        args.scene = "apartment"
    if args.vehicle == "betaflight-sitl":
        settings.betaflight.sitl_realtime = True  # the console lives in real time
    try:
        service = MissionService(
            settings,
            scene=args.scene,
            start=args.start,
            goal=args.goal,
            selector=args.selector,
            time_scale=args.time_scale,
            vehicle=args.vehicle,
            connect=args.connect,
            camera=args.camera,
            calibration=Path(args.camera_calibration) if args.camera_calibration else None,
        )
    except (SelectorError, VehicleError, CalibrationError) as e:
        raise UsageError(str(e)) from None
    viser_port = None
    bridge = None
    if args.viser_port:
        from .server.viser_bridge import ViserBridge

        bridge = ViserBridge(service, host=args.host, port=args.viser_port)
        viser_port = args.viser_port
    app = create_app(service, host=args.host, viser_port=viser_port, view3d=bridge)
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
        service = ReplayService(_apply_args(Settings(), args), Path(args.record), speed=args.speed)
    except RecordError as e:
        raise UsageError(str(e)) from None
    bridge = None
    if args.viser_port:
        from .server.viser_bridge import ViserBridge

        bridge = ViserBridge(service, host=args.host, port=args.viser_port)
    app = create_app(service, host=args.host, viser_port=args.viser_port or None, view3d=bridge)
    service.start_thread()
    if bridge:
        bridge.start()
    print(f"vlmppi replay of {args.record} ({service.duration_s:.1f} s): http://{args.host}:{args.port}/", flush=True)
    return _run_console(app, args, service, bridge)


def cmd_sim_vehicle(args) -> int:
    import signal

    from .config import Settings
    from .sim.autopilot import PERSONALITIES
    from .sim.mavlink_server import SimVehicleServer
    from .world.scene import load_scene

    settings = Settings()
    scene = load_scene(args.scene, settings.world.scenes_dir, start=args.start, goal=args.goal)
    params = {}
    known = PERSONALITIES[args.autopilot]
    for item in args.param:
        name, _, value = item.partition("=")
        if name not in known:
            raise UsageError(f"unknown {args.autopilot} parameter {name!r}; known: {', '.join(known)}")
        try:
            params[name] = float(value)
        except ValueError:
            raise UsageError(f"--param {item}: the value must be a number") from None
    try:
        server = SimVehicleServer(
            settings,
            scene,
            args.mavlink,
            args.camera_port,
            fps=args.fps,
            params=params,
            refuse_offboard=args.refuse_offboard,
            autopilot=args.autopilot,
        )
    except OSError as e:
        raise UsageError(f"cannot open {args.mavlink} or the camera port {args.camera_port}: {e}") from None
    signal.signal(signal.SIGTERM, lambda *_: server.stop())
    signal.signal(signal.SIGINT, lambda *_: server.stop())
    cam = f"http://127.0.0.1:{args.camera_port}/fpv.mjpg" if args.camera_port else "off"
    print(f"vlmppi sim-vehicle: {scene.name}, {args.autopilot}, MAVLink {args.mavlink}, camera {cam}", flush=True)
    server.run()
    return 0


def cmd_scenes(args) -> int:
    from .config import Settings
    from .world.scan import MapError, sample_scene_surfaces, write_cloud
    from .world.scene import list_scenes, load_scene

    if args.action == "generate":
        return _scenes_generate(args)
    settings = Settings()
    if args.action == "list":
        for name in list_scenes(settings.world.scenes_dir):
            sc = load_scene(name, settings.world.scenes_dir)
            print(f"{name:<12} start {tuple(sc.mission.start)}  goal {tuple(sc.mission.goal)}")
        return 0
    if not args.scene or not args.out_file:
        raise UsageError("scenes export-cloud needs a scene and an output file: export-cloud apartment out.ply")
    if args.spacing <= 0 or args.noise < 0:
        raise UsageError("--spacing must be > 0 and --noise >= 0 (metres)")
    scene = load_scene(args.scene, settings.world.scenes_dir)
    pts = sample_scene_surfaces(scene, spacing_m=args.spacing, noise_m=args.noise, seed=args.seed)
    try:
        write_cloud(Path(args.out_file), pts)
    except (MapError, OSError) as e:
        raise UsageError(str(e)) from None
    print(
        f"wrote {len(pts)} points of {scene.name} to {args.out_file} (spacing {args.spacing} m, noise {args.noise} m)"
    )
    return 0


def cmd_schema(args) -> int:
    from .messages import api_schema_text

    text = api_schema_text()
    if args.out:
        Path(args.out).write_text(text)
    else:
        print(text, end="")
    return 0


def cmd_eval(args) -> int:
    from .eval.suite import run_eval

    if args.scenes:
        if args.executor != "local":
            raise UsageError("--scenes campaigns run on local --workers; --executor ray flies one scene's suites")
        return _eval_campaign(args)
    if args.only or args.partial:
        raise UsageError("--only and --partial work on the rooms of --scenes DIR")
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


def _eval_campaign(args) -> int:
    """eval --suite modes --scenes DIR: every mode in every room of DIR (eval/campaign.py)."""
    from .config import Settings
    from .eval.campaign import run_campaign
    from .modes import resolve_mode

    if args.suite != "modes":
        raise UsageError("--scenes DIR flies the modes suite only: give --suite modes")
    if args.trials < 1:
        raise UsageError("--trials must be at least 1")
    folder = Path(args.scenes)
    if not folder.is_dir():
        raise UsageError(f"--scenes {folder}: not a folder (make rooms with `vlmppi scenes generate`)")
    try:
        modes = [resolve_mode(m).key for m in args.modes.split(",")] if args.modes else None
    except ValueError as e:
        raise UsageError(str(e)) from None
    settings = _apply_args(Settings(), args)
    try:
        res = run_campaign(
            settings,
            folder,
            args.trials,
            args.workers,
            Path(args.out),
            modes,
            args.only,
            progress=not args.json,
            partial=args.partial,
        )
    except ValueError as e:
        raise UsageError(str(e)) from None
    summary = {"out": str(Path(args.out).resolve()), "wall_s": res["wall_s"], "rooms": res["rooms"], **res["overall"]}
    print(json.dumps(summary) if args.json else f"wrote {Path(args.out) / 'report.md'} ({json.dumps(summary)})")
    return 0


def _scenes_generate(args) -> int:
    from .config import Settings
    from .eval.contact_sheet import room_picture
    from .world.generate import write_rooms
    from .world.scene import load_scene

    if args.count < 1 or args.count > 10000:
        raise UsageError(f"--count must be in 1..10000, got {args.count}")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    settings = Settings()
    out = Path(args.out)
    rows = write_rooms(args.count, args.seed, out, settings)
    for r in rows:
        scene = load_scene(str(out / r["room"]), settings.world.scenes_dir)
        room_picture(scene, out / r["room"] / "picture.png", title=f"{r['room']}: " + ", ".join(r["features"]))
    summary = {
        "out": str(out.resolve()),
        "rooms": len(rows),
        "with_route": sum(r["route_exists"] for r in rows),
        "axis_obstacle": sum(r["axis_obstacle"] for r in rows),
    }
    print(json.dumps(summary) if args.json else f"wrote {len(rows)} rooms to {out} ({json.dumps(summary)})")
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
    from .modes import MODES

    skip = frozenset() if args.machine_paths else MACHINE_PATHS
    settings = _apply_args(Settings(), args)
    for m in MODES:
        settings.modes.set_params(m.key, settings.modes.params(m.key))  # a plug-in's section, with its defaults
    print("# vlmppi settings (generated by `vlmppi config`). Override any value with VLMPPI_<SECTION>__<NAME>.")
    print(settings_yaml(settings, skip))
    return 0


def _vehicle_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--vehicle",
        default="sim",
        help="sim (default) | mavlink (PX4 offboard, ArduPilot guided) | betaflight (MSP, odometry over MAVLink) | "
        "betaflight-sitl (the Betaflight 4.6 firmware flying MuJoCo's quadrotor)",
    )
    p.add_argument(
        "--connect", help="a real vehicle's link: udpin:0.0.0.0:14540, udpout:HOST:PORT, tcp:HOST:PORT, /dev/ttyX:BAUD"
    )
    p.add_argument("--camera", help="the FPV stream: rtsp://..., udp://..., http://.../fpv.mjpg, /dev/videoN")
    p.add_argument("--camera-calibration", help="its intrinsics and camera-to-body extrinsics (YAML)")
    p.add_argument("--map", help="fly on a scan: a point cloud (.ply, .pcd) or a mesh (.obj, .stl, .ply)")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vlmppi", description=__doc__.splitlines()[0])
    ap.add_argument("-v", "--verbose", action="store_true")
    sub = ap.add_subparsers(dest="cmd", required=True)

    f = sub.add_parser("fly", help="fly one mode headless (MuJoCo, SimClock), or a real vehicle (--vehicle mavlink)")
    _scene_args(f, default=None)
    f.add_argument("--mode", help="mode key or index (0-5 the paper's; default shortest), flown by MPPI alone")
    _plugin_arg(f)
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
    _vehicle_args(f)
    f.add_argument("--takeoff", action="store_true", help="a real vehicle: arm and climb to the goal's altitude first")
    f.add_argument("--no-land", action="store_true", help="a real vehicle: leave it holding at the end, not landing")
    f.set_defaults(fn=cmd_fly)

    g = sub.add_parser("ground", help="plan the candidates at the start, draw the overlay, ask the selector")
    _scene_args(g)
    g.add_argument("--prompt", action="append", help="an instruction (repeatable)")
    g.add_argument("--selector", choices=["offline", "openai", "gemini"])
    g.add_argument("--overlay", help="save the overlay image (PNG)")
    _plugin_arg(g)
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--json", action="store_true", help="last stdout line: one JSON object, or a list for many prompts")
    g.add_argument(
        "--dataset", metavar="DIR", help="render a VLM benchmark set into DIR (every bundled scene + generated rooms)"
    )
    g.add_argument("--generated", type=int, default=2, help="--dataset: generated rooms besides the bundled ones")
    g.add_argument("--frames", type=int, default=3, help="--dataset: frames per room, 2.5 s apart along a flight")
    g.add_argument("--per-frame", type=int, default=6, help="--dataset: instructions per frame")
    g.add_argument("--part", choices=["heldout", "learn"], default="heldout", help="--dataset: instruction set part")
    g.set_defaults(fn=cmd_ground)

    vb = sub.add_parser(
        "vlm-bench", help="ask a selector every item of a dataset (ground --dataset): accuracy, latency"
    )
    vb.add_argument("dir", help="a folder made by `vlmppi ground --dataset DIR`")
    vb.add_argument("--selector", choices=["openai", "gemini", "offline"], required=True)
    vb.add_argument("--base-url", help="the endpoint (Ollama: http://127.0.0.1:11434/v1, vLLM, llama.cpp)")
    vb.add_argument("--model", help="the model name the endpoint serves")
    vb.add_argument("--timeout", type=float, help="seconds per answer (default grounding.timeout_s)")
    vb.add_argument("--limit", type=int, help="only the first N items")
    vb.add_argument("--out", help="also write the result as JSON to this file")
    vb.add_argument("--json", action="store_true", help="print the result as one JSON line instead of the table")
    vb.set_defaults(fn=cmd_vlm_bench)

    sv = sub.add_parser("serve", help="the operator console: mission loop, API, page and 3D view")
    _scene_args(sv, default=None)
    sv.add_argument("--selector", choices=["offline", "openai", "gemini"])
    sv.add_argument("--host", default="127.0.0.1")
    sv.add_argument("--port", type=int, default=8000)
    sv.add_argument("--viser-port", type=int, default=8080, help="0 turns the 3D view off")
    sv.add_argument("--time-scale", type=float, default=1.0, help="sim speed x real time; 0 = as fast as possible")
    sv.add_argument("--latency", type=float, help="the offline selector's synthetic latency, seconds")
    sv.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    _plugin_arg(sv)
    _vehicle_args(sv)
    sv.set_defaults(fn=cmd_serve)

    rp = sub.add_parser("replay", help="the console showing a recorded flight (MCAP) on a timeline")
    rp.add_argument("record", help="a flight record, e.g. runs/<time>-<scene>/flight.mcap")
    rp.add_argument("--speed", type=float, default=1.0, help="replay speed x real time")
    rp.add_argument("--host", default="127.0.0.1")
    rp.add_argument("--port", type=int, default=8000)
    rp.add_argument("--viser-port", type=int, default=8080, help="0 turns the 3D view off")
    _plugin_arg(rp)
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

    t = sub.add_parser("table", help="every mode x N seeds, MPPI alone: the flight-core signature table")
    _plugin_arg(t)
    _scene_args(t)
    t.add_argument("--trials", type=int, default=5)
    t.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    t.add_argument("--modes", help="comma-separated subset of modes (keys or indices); default all")
    t.add_argument("--json", action="store_true")
    t.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    t.add_argument("--map", help="plan on a scan (.ply, .pcd, .obj, .stl) instead of the scene's geoms")
    t.set_defaults(fn=cmd_table)
    e = sub.add_parser("eval", help="the paper's tables and figures, headless, into --out")
    _scene_args(e)
    e.add_argument("--suite", choices=["modes", "language", "all"], default="all")
    e.add_argument("--trials", type=int, default=5)
    e.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    e.add_argument("--out", default="results")
    e.add_argument("--modes", help="comma-separated subset of modes; default all")
    _plugin_arg(e)
    e.add_argument("--selector", choices=["offline", "openai", "gemini"])
    e.add_argument("--json", action="store_true")
    e.add_argument("--no-record", action="store_true", help="do not write flight records (MCAP)")
    e.add_argument("--map", help="plan on a scan (.ply, .pcd, .obj, .stl) instead of the scene's geoms")
    e.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help="local: --workers processes here; ray: one task per flight on Ray (pip install '.[ray]')",
    )
    e.add_argument("--address", help="with --executor ray: join the cluster at this address (default: a local Ray)")

    sv2 = sub.add_parser(
        "sim-vehicle",
        help="the MuJoCo quadrotor as a PX4- or ArduCopter-like MAVLink vehicle with an MJPEG FPV camera (real time)",
    )
    _scene_args(sv2)
    sv2.add_argument(
        "--mavlink",
        default="udpout:127.0.0.1:14540",
        help="where to speak MAVLink: udpout:HOST:PORT sends to a companion as PX4 SITL does; udpin:, tcpin: listen",
    )
    sv2.add_argument("--camera-port", type=int, default=8090, help="HTTP port of /fpv.mjpg and /status; 0: off")
    sv2.add_argument("--fps", type=float, default=15.0, help="camera frames per second while someone watches")
    sv2.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="an autopilot parameter, e.g. COM_OF_LOSS_T=0.5 (px4) or FS_GCS_TIMEOUT=3 (ardupilot)",
    )
    sv2.add_argument(
        "--autopilot",
        choices=["px4", "ardupilot"],
        default="px4",
        help="speak as PX4 (OFFBOARD, offboard-loss failsafe) or as ArduCopter (GUIDED, GCS failsafe)",
    )
    sv2.add_argument("--refuse-offboard", action="store_true", help="fault: refuse every switch to OFFBOARD (GUIDED)")
    sv2.set_defaults(fn=cmd_sim_vehicle)

    e.add_argument(
        "--scenes", help="a folder of rooms (vlmppi scenes generate): fly every mode in each (--suite modes)"
    )
    e.add_argument("--only", help="with --scenes: only rooms whose mission.yaml has this key true (axis_obstacle)")
    e.add_argument("--partial", action="store_true", help="with --scenes: report the flights done so far, fly none")
    e.set_defaults(fn=cmd_eval)

    scn = sub.add_parser(
        "scenes",
        help="scenes: list the bundled ones, export one as a scanned point cloud, or generate seeded rooms",
    )
    scn.add_argument("action", choices=["list", "export-cloud", "generate"])
    scn.add_argument("scene", nargs="?", help="export-cloud: a bundled scene name or an MJCF path")
    scn.add_argument("out_file", nargs="?", metavar="out", help="export-cloud: the cloud to write (.ply or .pcd)")
    scn.add_argument("--spacing", type=float, default=0.03, help="about one point per spacing^2 of surface, metres")
    scn.add_argument("--noise", type=float, default=0.01, help="Gaussian noise on every point, metres (std)")
    scn.add_argument("--seed", type=int, default=0, help="export-cloud: the noise's seed; generate: rooms seed ..")
    scn.add_argument("--count", type=int, default=20, help="generate: how many rooms")
    scn.add_argument("--out", default="rooms", help="generate: the folder of rooms")
    scn.add_argument("--json", action="store_true")
    scn.set_defaults(fn=cmd_scenes)

    sc = sub.add_parser("schema", help="the JSON schema of the API messages (shared/api.schema.json)")
    sc.add_argument("--out")
    sc.set_defaults(fn=cmd_schema)

    c = sub.add_parser("config", help="print the effective settings as commented YAML")
    c.add_argument("--machine-paths", action="store_true", help="include cache and scene folders")
    _plugin_arg(c)
    c.set_defaults(fn=cmd_config)
    return ap


def _is_scene_error(e: Exception) -> bool:
    """A SceneError, checked without importing world.scene (it imports MuJoCo): if that module was
    never imported, nothing raised one."""
    scene = sys.modules.get("vlmppi.world.scene")
    return scene is not None and isinstance(e, scene.SceneError)


def main(argv: list[str] | None = None) -> int:
    from pydantic import ValidationError

    from .modes import ModeError, load_plugin

    # one BLAS/OpenMP thread per process unless the user chose: concurrent vlmppi processes then share
    # the cores instead of spinning against each other (planning.threads sets the planner's own)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    ap = build_parser()
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(message)s")
    try:
        for path in getattr(args, "mode_plugin", []):
            load_plugin(path)  # before any setting is read: the plug-in's section validates like the others
        return args.fn(args)
    except (UsageError, ModeError) as e:
        print(f"vlmppi {args.cmd}: error: {e}", file=sys.stderr)
        return USAGE_ERROR
    except ValidationError as e:  # a bad setting (config file or VLMPPI_* variable)
        first = e.errors()[0]
        where = ".".join(str(x) for x in first["loc"])
        print(f"vlmppi {args.cmd}: error: setting {where}: {first['msg']}", file=sys.stderr)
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
