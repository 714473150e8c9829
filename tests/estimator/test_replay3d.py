"""The 3D replay's attitude sampling and the WND earth -> ENU viewer world conversion."""

from __future__ import annotations

import numpy as np
import pytest

from estimator.frames import exp_so3, from_euler_deg, quat_wxyz_to_matrix, rot_z
from estimator.replay3d import WORLD_FROM_EARTH, attitude_at, world_R, world_wxyz

NOSE, LEFT_WING, DOWN = np.array([0.0, 1, 0]), np.array([1.0, 0, 0]), np.array([0.0, 0, 1])
EAST, NORTH, UP = np.eye(3)


def test_world_is_a_proper_rotation_of_earth() -> None:
    assert np.linalg.det(WORLD_FROM_EARTH) == pytest.approx(1.0)
    np.testing.assert_allclose(WORLD_FROM_EARTH @ [1, 0, 0], -EAST)  # West
    np.testing.assert_allclose(WORLD_FROM_EARTH @ [0, 0, 1], -UP)  # Down


def test_level_nose_north_is_level_along_north() -> None:
    R = world_R(np.eye(3))
    np.testing.assert_allclose(R @ NOSE, NORTH)
    np.testing.assert_allclose(R @ LEFT_WING, -EAST)
    np.testing.assert_allclose(R @ DOWN, -UP)


def test_heading_90_points_the_nose_east() -> None:
    R = world_R(from_euler_deg(0.0, 0.0, 90.0))
    np.testing.assert_allclose(R @ NOSE, EAST, atol=1e-12)


def test_right_wing_down_roll_tilts_the_right_wing_down() -> None:
    R = world_R(from_euler_deg(30.0, 0.0, 0.0))
    right_wing = R @ -LEFT_WING
    assert right_wing[2] == pytest.approx(-np.sin(np.radians(30)))
    np.testing.assert_allclose(R @ NOSE, NORTH, atol=1e-12)


def test_nose_up_pitch_raises_the_nose() -> None:
    assert (world_R(from_euler_deg(0.0, 20.0, 0.0)) @ NOSE)[2] == pytest.approx(
        np.sin(np.radians(20))
    )


def test_quaternion_matches_the_world_matrix() -> None:
    # slightly short of orthonormal, as when spinning
    R = from_euler_deg(10.0, -20.0, 250.0) * 0.999
    np.testing.assert_allclose(quat_wxyz_to_matrix(world_wxyz(R)), world_R(R), atol=1e-12)


def test_attitude_at_interpolates_on_the_geodesic_and_holds_the_ends() -> None:
    t = np.array([0.0, 1.0, 2.0])
    rows = np.stack([rot_z(a).reshape(9) for a in (0.0, 0.4, 0.8)]) * 0.998
    np.testing.assert_allclose(attitude_at(t, rows, 0.5), rot_z(0.2), atol=1e-12)
    np.testing.assert_allclose(attitude_at(t, rows, 1.75), rot_z(0.7), atol=1e-12)
    np.testing.assert_allclose(attitude_at(t, rows, -3.0), rot_z(0.0), atol=1e-12)
    np.testing.assert_allclose(attitude_at(t, rows, 9.0), rot_z(0.8), atol=1e-12)
    many = attitude_at(t, rows, np.array([0.25, 1.5]))
    assert many.shape == (2, 3, 3)
    np.testing.assert_allclose(many[1], rot_z(0.6), atol=1e-12)


def test_attitude_at_is_nan_where_truth_is_unknown() -> None:
    t = np.array([0.0, 1.0, 2.0])
    rows = np.stack([exp_so3(np.array([0.1, 0.2, 0.3])).reshape(9)] * 3)
    rows[2] = np.nan
    assert np.isnan(attitude_at(t, rows, 1.5)).all()
    assert np.isfinite(attitude_at(t, rows, 0.5)).all()
    assert np.isfinite(attitude_at(t[:1], rows[:1], 4.0)).all()
