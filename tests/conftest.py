import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))
os.environ.setdefault("MUJOCO_GL", "egl")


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
