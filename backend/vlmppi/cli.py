"""vlmppi command line: fly | bench | table (more commands join as their rooms land).

Every bad input ends in one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys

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
    settings = Settings()
    scene = load_scene(args.scene, settings.world.scenes_dir, start=args.start, goal=args.goal)
    return settings, scene


def cmd_fly(args) -> int:
    from .modes import resolve_mode
    from .runtime.flight import fly_mode, world_for, write_track_csv
    try:
        mode = resolve_mode(args.mode)
    except ValueError as e:
        raise UsageError(str(e)) from None
    settings, scene = _load(args)
    if args.timeout is not None:
        settings.mission.timeout_s = args.timeout
    esdf = world_for(scene, settings)
    flight = fly_mode(settings, scene, mode.index, seed=args.seed, esdf=esdf)
    if args.out:
        write_track_csv(flight.result, args.out)
    out = {"scene": scene.name, "mode": mode.key, "seed": args.seed, **flight.summary}
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:>24}: {v}")
    return 0


def cmd_bench(args) -> int:
    from .bench import run_bench
    res = run_bench(iterations=args.iterations, scene_name=args.scene, flight=not args.no_flight)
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
    table = modes_table(settings, scene, trials=args.trials, workers=args.workers, modes=modes,
                        progress=not args.json)
    if args.json:
        print(json.dumps(table))
    else:
        from .eval.modes_table import format_table
        print(format_table(table))
    return 0 if table["all_reached"] else 1


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="vlmppi", description=__doc__.splitlines()[0])
    ap.add_argument("-v", "--verbose", action="store_true")
    sub = ap.add_subparsers(dest="cmd", required=True)

    f = sub.add_parser("fly", help="fly one mode headless (MuJoCo, SimClock)")
    _scene_args(f)
    f.add_argument("--mode", default="shortest", help="mode key or index 0-5")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--timeout", type=float, help="sim seconds before the flight is called a timeout")
    f.add_argument("--out", help="write the flown track as CSV")
    f.add_argument("--json", action="store_true", help="last stdout line is one JSON object")
    f.set_defaults(fn=cmd_fly)

    b = sub.add_parser("bench", help="planner and flight benchmarks")
    b.add_argument("--iterations", type=int, default=200)
    b.add_argument("--scene", default="apartment")
    b.add_argument("--no-flight", action="store_true", help="skip the 15 s headless flight timing")
    b.add_argument("--json", action="store_true")
    b.set_defaults(fn=cmd_bench)

    t = sub.add_parser("table", help="all six modes x N seeds, MPPI alone: the flight-core signature table")
    _scene_args(t)
    t.add_argument("--trials", type=int, default=5)
    t.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    t.add_argument("--modes", help="comma-separated subset of modes (keys or indices); default all six")
    t.add_argument("--json", action="store_true")
    t.set_defaults(fn=cmd_table)
    return ap


def main(argv: list[str] | None = None) -> int:
    from .world.scene import SceneError
    ap = build_parser()
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(message)s")
    try:
        return args.fn(args)
    except (UsageError, SceneError) as e:
        print(f"vlmppi {args.cmd}: error: {e}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
