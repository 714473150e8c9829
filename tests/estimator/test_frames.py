"""Rotation helpers: invariants (hypothesis) and known rotations in our frame convention."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from estimator.attitude_init import attitude_from_sensors
from estimator.frames import (
    C_UDB_FLU,
    C_UDB_FRD,
    C_WND_ENU,
    C_WND_NED,
    euler_deg,
    exp_so3,
    from_euler_deg,
    heading_error_deg,
    log_so3,
    matrix_to_quat_wxyz,
    orthonormalize,
    quat_wxyz_to_matrix,
    rot_z,
    tilt_error_deg,
)

vec3 = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3).map(np.array)


@settings(max_examples=200, deadline=None)
@given(vec3)
def test_exp_log_inverse(theta: np.ndarray) -> None:
    if np.linalg.norm(theta) > np.pi - 1e-3:
        theta = theta / np.linalg.norm(theta) * (np.pi - 1e-3)
    np.testing.assert_allclose(log_so3(exp_so3(theta)), theta, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(vec3, st.lists(st.floats(-0.2, 0.2), min_size=9, max_size=9))
def test_orthonormalize_gives_a_rotation(theta: np.ndarray, noise: list[float]) -> None:
    R = orthonormalize(exp_so3(theta) + np.reshape(noise, (3, 3)) * 0.1)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0


@settings(max_examples=200, deadline=None)
@given(st.floats(-179, 179), st.floats(-85, 85), st.floats(0, 359.9))
def test_euler_round_trip(roll: float, pitch: float, heading: float) -> None:
    got = euler_deg(from_euler_deg(roll, pitch, heading))
    np.testing.assert_allclose(got[:2], [roll, pitch], atol=1e-8)
    assert 0.0 <= got[2] < 360.0
    assert abs((got[2] - heading + 180.0) % 360.0 - 180.0) < 1e-8


@settings(max_examples=100, deadline=None)
@given(vec3)
def test_quaternion_round_trip(theta: np.ndarray) -> None:
    R = exp_so3(theta)
    np.testing.assert_allclose(quat_wxyz_to_matrix(matrix_to_quat_wxyz(R)), R, atol=1e-9)


def test_known_attitudes_in_our_convention() -> None:
    # Nose east: heading 90°, the nose (body y) points West-negative = East in earth axes.
    R = rot_z(np.pi / 2)
    np.testing.assert_allclose(R @ [0, 1, 0], [-1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(euler_deg(R), [0, 0, 90], atol=1e-12)
    # Nose up 30°: the nose has an upward (negative Down) component; pitch reads +30.
    R = from_euler_deg(0, 30, 0)
    assert (R @ [0, 1, 0])[2] < 0
    # Right wing down 20° (roll +20): the left wing (body x) rises.
    R = from_euler_deg(20, 0, 0)
    assert (R @ [1, 0, 0])[2] < 0


def test_constant_frame_changes_are_proper_rotations() -> None:
    for C in (C_WND_ENU, C_WND_NED, C_UDB_FLU, C_UDB_FRD):
        np.testing.assert_allclose(C @ C.T, np.eye(3), atol=0)
        assert np.linalg.det(C) == 1.0
    np.testing.assert_array_equal(C_WND_NED @ [1, 0, 0], [0, 1, 0])  # north
    np.testing.assert_array_equal(C_WND_ENU @ [1, 0, 0], [-1, 0, 0])  # east = -west
    np.testing.assert_array_equal(C_UDB_FRD @ [1, 0, 0], [0, 1, 0])  # forward = nose
    np.testing.assert_array_equal(C_UDB_FRD @ [0, 1, 0], [-1, 0, 0])  # right = -left
    np.testing.assert_array_equal(C_UDB_FLU @ [0, 0, 1], [0, 0, -1])  # up = -down


def test_tilt_and_heading_errors() -> None:
    R_true = from_euler_deg(10, 0, 40)
    np.testing.assert_allclose(
        heading_error_deg(rot_z(np.radians(7)) @ R_true, R_true), 7, atol=1e-9
    )
    np.testing.assert_allclose(tilt_error_deg(rot_z(np.radians(7)) @ R_true, R_true), 0, atol=1e-6)
    R_est = from_euler_deg(13, 0, 40)
    np.testing.assert_allclose(tilt_error_deg(R_est, R_true), 3, atol=1e-6)
    # A scaled (not yet normalized) estimate reads the same: angles normalize R first.
    np.testing.assert_allclose(
        heading_error_deg(0.999 * rot_z(np.radians(7)) @ R_true, R_true), 7, atol=1e-9
    )


def test_attitude_from_sensors() -> None:
    R_true = from_euler_deg(12, -20, 250)
    accel = -R_true[2]  # specific force at rest, body axes
    mag = R_true.T @ np.array([0.0, 0.4, 0.9])  # field to the north, dipping down
    np.testing.assert_allclose(attitude_from_sensors(accel, mag), R_true, atol=1e-12)
    level = attitude_from_sensors(np.array([0.0, 0.0, -1.0]))
    np.testing.assert_allclose(level, np.eye(3), atol=1e-12)
