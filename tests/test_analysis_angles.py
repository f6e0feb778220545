"""Grain angles about the container axis (eq. 3.1b) and Θ_c from frames (eqs. 3.1-3.2)."""
from __future__ import annotations

import numpy as np
import pytest

from granrust.analysis import (
    angular_positions,
    angular_velocities,
    collective_angle_from_frames,
    collective_angle_from_velocities,
    collective_angular_velocity,
)


def _rigid_rotation(n_frames: int = 400, n_grains: int = 7, omega: float = 3.0, origin=(0.02, -0.01)):
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 10.0, n_frames)
    r = 0.01 + 0.03 * rng.random(n_grains)
    phi0 = rng.uniform(-np.pi, np.pi, n_grains)
    phi = phi0 + omega * t[:, None]
    pos = np.stack([origin[0] + r * np.cos(phi), origin[1] + r * np.sin(phi), rng.random((n_frames, n_grains))], -1)
    vel = np.stack([-r * omega * np.sin(phi), r * omega * np.cos(phi), np.zeros_like(phi)], -1)
    return t, pos, vel, phi


def test_unwrapped_angles_count_whole_turns_about_the_offset_axis() -> None:
    t, pos, _, phi = _rigid_rotation()
    theta = angular_positions(pos, (0.02, -0.01))
    # 30 rad ≈ 4.8 turns: unwrapped angles follow φ(t) up to a multiple of 2π at the start
    shift = np.round((theta[0] - phi[0]) / (2 * np.pi)) * 2 * np.pi
    np.testing.assert_allclose(theta, phi + shift, atol=1e-12)
    import granrust.analysis.angles as angles

    old = angles.DEFAULT_BLOCK_VALUES
    angles.DEFAULT_BLOCK_VALUES = 7 * 3 * 5  # five frames per block: the unwrap crosses blocks
    try:
        np.testing.assert_allclose(angular_positions(pos, (0.02, -0.01)), theta, atol=1e-12)
    finally:
        angles.DEFAULT_BLOCK_VALUES = old


def test_angular_velocity_is_r_cross_v_over_horizontal_r2() -> None:
    t, pos, vel, _ = _rigid_rotation(omega=-1.7)
    w = angular_velocities(pos, vel, (0.02, -0.01))
    np.testing.assert_allclose(w, -1.7, rtol=1e-12)
    np.testing.assert_allclose(collective_angular_velocity(pos, vel, (0.02, -0.01)), -1.7, rtol=1e-12)
    # and it is the time derivative of the unwrapped angle for arbitrary motion
    tt = np.linspace(0, 1, 20001)
    x = 0.03 + 0.01 * np.sin(7 * tt)
    y = 0.02 * np.cos(3 * tt)
    p = np.stack([x, y, 0 * tt], -1)
    v = np.stack([0.07 * np.cos(7 * tt), -0.06 * np.sin(3 * tt), 0 * tt], -1)
    dtheta = np.gradient(angular_positions(p), tt)
    np.testing.assert_allclose(angular_velocities(p, v)[1:-1], dtheta[1:-1], rtol=1e-5, atol=1e-6)


def test_collective_angle_from_frames_is_the_integral_of_omega_c() -> None:
    rng = np.random.default_rng(3)
    n_frames, n_grains = 2001, 5
    t = np.linspace(0, 20, n_frames)
    rates = rng.normal(size=n_grains)
    phi = rng.uniform(0, 2 * np.pi, n_grains) + rates * t[:, None] + 0.3 * np.sin(t)[:, None]
    r = 0.02
    pos = np.stack([r * np.cos(phi), r * np.sin(phi), 0 * phi], -1)
    dphi = rates + 0.3 * np.cos(t)[:, None]
    vel = np.stack([-r * dphi * np.sin(phi), r * dphi * np.cos(phi), 0 * phi], -1)
    want = rates.mean() * t + 0.3 * np.sin(t)  # Θ_c(t) - Θ_c(0) from eq. 3.2
    np.testing.assert_allclose(collective_angle_from_frames(pos), want, atol=1e-10)
    # trapezoidal integration of Ω_c over frames: second order, error ~ dt² Ω''T/12 ≈ 5e-5
    np.testing.assert_allclose(collective_angle_from_velocities(t, pos, vel), want, atol=1e-4)


def test_bad_angle_input_names_the_argument() -> None:
    with pytest.raises(ValueError, match="axis_origin"):
        angular_positions(np.zeros((3, 2, 3)) + 1, axis_origin=(0.0,))
    with pytest.raises(ValueError, match="positions"):
        angular_velocities(np.zeros((3, 2, 3)), np.zeros((3, 2, 3)))
    with pytest.raises(ValueError, match="velocities"):
        angular_velocities(np.ones((3, 2, 3)), np.ones((3, 3, 3)))
    with pytest.raises(ValueError, match="time"):
        collective_angle_from_velocities(np.zeros(3), np.ones((3, 2, 3)), np.ones((3, 2, 3)))
