import os
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))
os.environ.setdefault("MUJOCO_GL", "egl")
# every flight the tests fly is recorded (the recorder is exercised everywhere), into a folder of this session
RECORD_DIR = Path(os.environ.setdefault("VLMPPI_RECORD__DIR", tempfile.mkdtemp(prefix="vlmppi-runs-")))


@pytest.fixture(scope="session")
def settings():
    from vlmppi.config import Settings

    return Settings()


@pytest.fixture(scope="session")
def apartment(settings):
    from vlmppi.world import load_scene

    return load_scene("apartment", settings.world.scenes_dir)


@pytest.fixture(scope="session")
def apartment_esdf(settings, apartment):
    from vlmppi.runtime.flight import world_for

    return world_for(apartment, settings)
