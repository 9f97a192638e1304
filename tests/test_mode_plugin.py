"""A mode of one's own (examples/custom_mode.py, low_fly) end to end through the real CLI: it flies, it
is in the config, the prompt, the overlay and the selector's menu, in eval and in the record; bad
plug-ins are one line and exit 2."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

PLUGIN = str(ROOT / "examples" / "custom_mode.py")


def vlmppi(*args, env=None, timeout=600):
    e = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=e, cwd=ROOT, timeout=timeout
    )


def last_json(out):
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_low_fly_reaches_the_goal_lower_than_shortest(tmp_path):
    env = {"VLMPPI_RECORD__DIR": str(tmp_path)}
    low = last_json(vlmppi("fly", "--mode-plugin", PLUGIN, "--mode", "low_fly", "--json", env=env))
    short = last_json(vlmppi("fly", "--mode", "shortest", "--json", env=env))
    assert low["reached_goal"] and not low["collided"] and low["mode"] == "low_fly"
    assert low["mean_altitude_m"] < short["mean_altitude_m"], (low, short)  # start and goal are shared
    from vlmppi.runtime.records import read_record

    def middle_altitude(summary) -> float:  # the median altitude of the flight's middle half
        z = np.array([m["position"][2] for _, m in read_record(summary["record"]).messages["/telemetry"]])
        return float(np.median(z[len(z) // 4 : 3 * len(z) // 4]))

    assert middle_altitude(low) < middle_altitude(short) - 0.3, (middle_altitude(low), middle_altitude(short))
    # by index too: the plug-in comes after the paper's six
    again = last_json(vlmppi("fly", "--mode-plugin", PLUGIN, "--mode", "6", "--json", "--no-record"))
    assert again["path_length_m"] == low["path_length_m"]
    # the record knows it: seven candidates in every plan, the mode in the telemetry and the outcome
    rec = read_record(low["record"])
    plans = [m for _, m in rec.messages["/plan"]]
    assert all(len(p["modes"]) == 7 and len(p["points"]) == 7 for p in plans)
    assert {m["mode"] for _, m in rec.messages["/telemetry"]} == {"low_fly"}
    assert rec.outcome["modes"] == ["low_fly"]


def test_the_plugin_in_the_config_and_its_parameters(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"modes:\n  plugins: [{PLUGIN}]\n  low_fly:\n    height_m: 0.7\n")
    out = vlmppi("config", env={"VLMPPI_CONFIG": str(cfg)})
    assert out.returncode == 0, out.stderr
    section = out.stdout.split("  low_fly:\n", 1)[1]
    assert "    height_m: 0.7\n" in section
    # an environment variable reaches a plug-in's parameter like any other, and beats the file
    out = vlmppi("config", env={"VLMPPI_CONFIG": str(cfg), "VLMPPI_MODES__LOW_FLY__HEIGHT_M": "0.5"})
    assert "    height_m: 0.5\n" in out.stdout.split("  low_fly:\n", 1)[1]
    # and its ranges hold: the plug-in declares height_m > 0.2
    out = vlmppi("config", env={"VLMPPI_CONFIG": str(cfg), "VLMPPI_MODES__LOW_FLY__HEIGHT_M": "0.1"})
    assert out.returncode == 2 and "height_m" in out.stderr and len(out.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "source,needle",
    [
        ("raise RuntimeError('boom')\n", "failed to load: RuntimeError: boom"),
        ("x = 1\n", "registered no mode"),
        (
            "from vlmppi.modes import Mode, register\n\n@register\nclass S(Mode):\n"
            "    key, name, colour, colour_name, description = 'shortest', 'S', '#000000', 'black', 'x'\n",
            "registered already",
        ),
        (
            "from vlmppi.modes import Mode, register\n\n@register\nclass S(Mode):\n"
            "    key, name, colour, colour_name, description = 'dim', 'D', 'grey', 'grey', 'x'\n",
            "colour must be '#rrggbb'",
        ),
        (None, "not found"),
    ],
)
def test_a_bad_plugin_is_one_line_and_exit_2(tmp_path, source, needle):
    path = tmp_path / "plugin.py"
    if source is not None:
        path.write_text(source)
    out = vlmppi("fly", "--mode-plugin", str(path), "--mode", "shortest", "--no-record")
    assert out.returncode == 2 and needle in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_a_config_section_for_a_mode_nobody_loaded_is_refused(tmp_path):
    out = vlmppi("fly", "--no-record", env={"VLMPPI_MODES__LOW_FLY__HEIGHT_M": "0.5"})
    assert out.returncode == 2 and "modes.low_fly: no such mode" in out.stderr


def test_the_selector_is_offered_the_plugin(tmp_path):
    """`ground` with the plug-in: the prompt lists seven modes, the overlay draws the orange line, and the
    offline selector picks low_fly from words it was not given."""
    out = vlmppi(
        "ground", "--mode-plugin", PLUGIN, "--prompt", "please stay down low", "--overlay", str(tmp_path / "o.png"),
        "--json",
    )  # fmt: skip
    res = last_json(out)
    assert res["key"] == "low_fly" and res["index"] == 6, res
    import numpy as np
    from PIL import Image

    img = np.asarray(Image.open(tmp_path / "o.png").convert("RGB")).astype(int)
    orange = (np.abs(img - np.array([0xFF, 0x99, 0x00])).sum(-1) < 40).sum()
    assert orange > 50  # the low_fly candidate is drawn in its colour
    from vlmppi.grounding.prompt import selection_prompt
    from vlmppi.modes import registered

    with registered(PLUGIN):
        prompt = selection_prompt("stay low", list(range(7)))
    assert "6: Low Fly, orange line - " in prompt and "<integer 0-6>" in prompt
