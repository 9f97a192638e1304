"""How often does the Betaflight SITL boot stalled (its PID loop never runs)?

    python benchmarks/sitl_boot_stalls.py [--count 40] [--binary PATH] [--settle 1.0] [--json]

Starts the SITL binary (the build of `make setup`, or --binary) --count times on its own, in a fresh folder
each time (the firmware's defaults), waits until its main loop answers MSP, lets it run --settle seconds of
wall time, and reads MSP_STATUS_EX: a cycle time of 0 is a stalled boot (the gyro and PID tasks do not run;
only BOOTGRACE among the arming flags). No physics is attached: the stall this counts happens on the wall
clock, before the first FDM packet. Prints each boot and the count; one SITL runs per machine (fixed ports),
so nothing else may run one meanwhile.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time

from vlmppi.sim.betaflight_sitl import connect_msp, wait_for_main_loop
from vlmppi.vehicle.betaflight import fc, msp
from vlmppi.vehicle.betaflight.firmware import find_binary


def boot_once(binary: str, settle_s: float, timeout_s: float = 15.0) -> fc.FcStatus:
    folder = tempfile.mkdtemp(prefix="vlmppi-stall-")
    proc = subprocess.Popen(
        [binary], cwd=folder, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, start_new_session=True
    )
    client = None
    try:
        client = connect_msp(proc, timeout_s)  # the rig's own boot steps (sim/betaflight_sitl.py)
        wait_for_main_loop(client, timeout_s)
        time.sleep(settle_s)
        return fc.decode_status_ex(client.request(msp.MSP_STATUS_EX, timeout_s=1.0))
    finally:
        if client is not None:
            client.close()
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        shutil.rmtree(folder, ignore_errors=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--binary", default=None, help="a SITL executable (default: the one `make setup` built)")
    ap.add_argument("--settle", type=float, default=1.0, help="wall seconds after the first MSP answer")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    binary = os.path.abspath(args.binary) if args.binary else str(find_binary())
    stalls = 0
    for i in range(args.count):
        st = boot_once(binary, args.settle)
        stalled = st.cycle_time_us == 0
        stalls += stalled
        if not args.json:
            print(
                f"boot {i + 1}: cycle time {st.cycle_time_us} us, flags {' '.join(st.flags())}"
                + ("  STALLED" if stalled else ""),
                flush=True,
            )
    result = {"binary": binary, "boots": args.count, "stalled": stalls, "settle_s": args.settle}
    print(json.dumps(result) if args.json else f"{stalls} of {args.count} boots stalled ({binary})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
