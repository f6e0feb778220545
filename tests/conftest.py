"""Fixtures shared across test files."""
from __future__ import annotations

import pytest

from test_scenes_common import poured_cylinder


@pytest.fixture
def thesis_pour() -> tuple:
    """The thesis packing: 2600 grains poured into the cone-based cylinder (seed 11), as
    (positions, velocities, omegas, radii, pour record). The pour is the costliest set-up of
    the suite (about 10 s): it runs once per session (poured_cylinder's cache), for the
    pouring checks and the lid on top of it; each test gets its own copies."""
    return poured_cylinder(2600, 11)
