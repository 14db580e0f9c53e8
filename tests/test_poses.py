"""Poses: rotation matrices, batches, and pose files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import wrenchset as ws

angle = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
angles = st.lists(st.tuples(angle, angle, angle), min_size=1, max_size=8)


@given(angles)
def test_rotations_are_proper_and_match_scipy_zyx(rpy):
    rpy = np.array(rpy)
    R = ws.rotation_matrices(rpy)
    assert R.shape == (len(rpy), 3, 3)
    np.testing.assert_allclose(R @ np.swapaxes(R, 1, 2), np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    # R = Rz(yaw) Ry(pitch) Rx(roll): intrinsic Z-Y'-X'' with the angles in reverse order
    expected = Rotation.from_euler("ZYX", rpy[:, ::-1]).as_matrix()
    np.testing.assert_allclose(R, expected, atol=1e-14)


def test_elementary_rotations():
    # yaw a quarter turn takes x to y; pitch takes x to -z; roll takes y to z
    R = ws.rotation_matrices([[0, 0, np.pi / 2], [0, np.pi / 2, 0], [np.pi / 2, 0, 0]])
    np.testing.assert_allclose(R[0] @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(R[1] @ [1, 0, 0], [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(R[2] @ [0, 1, 0], [0, 0, 1], atol=1e-15)


def test_rotation_composes_yaw_after_pitch_after_roll():
    roll, pitch, yaw = 0.3, -0.7, 1.1
    Rx, Ry, Rz = (ws.rotation_matrices([a])[0] for a in ([roll, 0, 0], [0, pitch, 0], [0, 0, yaw]))
    np.testing.assert_allclose(ws.rotation_matrices([roll, pitch, yaw])[0], Rz @ Ry @ Rx, atol=1e-15)


# --------------------------------------------------------------------------- as_poses
def test_one_pose_is_a_batch_of_one():
    p = ws.as_poses([1.0, 2.0, 3.0])
    assert len(p) == 1 and p.position.shape == (1, 3) and p.rpy.shape == (1, 3)
    np.testing.assert_array_equal(p.rpy, 0.0)
    np.testing.assert_array_equal(p.rotation, np.eye(3)[None])


def test_one_orientation_is_shared_by_every_position():
    p = ws.as_poses(np.arange(12.0).reshape(4, 3), [0.1, 0.2, 0.3])
    assert p.rpy.shape == (4, 3)
    np.testing.assert_array_equal(p.rpy, np.tile([0.1, 0.2, 0.3], (4, 1)))


def test_one_orientation_per_position():
    rpy = np.random.default_rng(1).normal(size=(5, 3))
    p = ws.as_poses(np.zeros((5, 3)), rpy)
    np.testing.assert_array_equal(p.rpy, rpy)
    assert p.rotation.shape == (5, 3, 3)


def test_poses_pass_through_and_index():
    p = ws.as_poses(np.arange(12.0).reshape(4, 3))
    assert ws.as_poses(p) is p
    np.testing.assert_array_equal(p[2].position, [[6.0, 7.0, 8.0]])
    np.testing.assert_array_equal(p[1:3].position[:, 0], [3.0, 6.0])
    np.testing.assert_array_equal(p[np.array([True, False, False, True])].position[:, 0], [0.0, 9.0])


@pytest.mark.parametrize("position, rpy, message", [
    ([1.0, 2.0], None, r"position: expected shape \(3,\) or \(P, 3\), got \(2,\)"),
    (np.zeros((2, 4)), None, r"position: expected shape \(3,\) or \(P, 3\), got \(2, 4\)"),
    (np.zeros((2, 3, 1)), None, r"position: expected shape \(3,\) or \(P, 3\), got \(2, 3, 1\)"),
    ("abc", None, "position: expected numbers, got 'abc'"),
    ([[0, 0, 0], [0, 0]], None, "position: expected numbers"),
    ([1 + 1j, 0, 0], None, "position: expected real numbers, got complex values"),
    (np.zeros((3, 3)), np.zeros((2, 3)), "rpy has 2 rows but position has 3: give one orientation, or one per"),
    (np.zeros(3), [0.1, 0.2], r"rpy: expected shape \(3,\) or \(P, 3\), got \(2,\)"),
])
def test_bad_poses_are_refused(position, rpy, message):
    with pytest.raises(ws.PoseError, match=message):
        ws.as_poses(position, rpy)


def test_non_finite_poses_are_kept_and_flagged():
    """A non-finite pose is not an error of the batch: every computation gives it its own status."""
    p = ws.as_poses([[0, 0, 0], [0, np.nan, 0], [1, 2, 3]], [[0, 0, np.inf], [0, 0, 0], [0, 0, 0]])
    assert p.finite.tolist() == [False, False, True]
    assert np.isnan(p.position[1, 1]) and np.isinf(p.rpy[0, 2])


def test_rpy_beside_a_poses_object_is_refused():
    with pytest.raises(ws.PoseError, match="rpy given together with a Poses object"):
        ws.as_poses(ws.as_poses([0, 0, 0]), [0, 0, 0])


# --------------------------------------------------------------------------- CSV
def _csv(tmp_path, text: str, name: str = "poses.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_csv_with_angles(tmp_path):
    p = ws.read_poses_csv(_csv(tmp_path, "x,y,z,roll,pitch,yaw\n1,2,3,0.1,0.2,0.3\n-1,-2,-3,0,0,-0.5\n"))
    np.testing.assert_array_equal(p.position, [[1, 2, 3], [-1, -2, -3]])
    np.testing.assert_array_equal(p.rpy, [[0.1, 0.2, 0.3], [0, 0, -0.5]])


def test_csv_without_angles_gives_null_orientation(tmp_path):
    p = ws.read_poses_csv(_csv(tmp_path, "x,y,z\n1,2,3\n4,5,6\n"))
    np.testing.assert_array_equal(p.position, [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(p.rpy, np.zeros((2, 3)))


def test_csv_columns_in_any_order_spaces_extra_columns_bom_and_blank_lines(tmp_path):
    text = "\ufeff yaw , label, z ,x,y,pitch,roll\n0.3,a, 3 ,1,2,0.2,0.1\n\n0,b,6,4,5,0,0\n"
    p = ws.read_poses_csv(_csv(tmp_path, text))
    np.testing.assert_array_equal(p.position, [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(p.rpy, [[0.1, 0.2, 0.3], [0, 0, 0]])


@pytest.mark.parametrize("text, message", [
    ("x,z\n1,2\n", "missing column(s) y in the header (found ['x', 'z'])"),
    ("a,b,c\n1,2,3\n", "missing column(s) x, y, z in the header"),
    ("x,y,z,roll,yaw\n1,2,3,0,0\n", "give all of roll, pitch, yaw or none of them (found ['roll', 'yaw'])"),
    ("x,y,z,x\n1,2,3,4\n", "column(s) x named twice in the header"),
    ("x,y,z\n1,2,3\n4,five,6\n", "line 3: column y: expected a number, got 'five'"),
    ("x,y,z\n\n1,2,3\n4,5,\n", "line 4: column z: missing value"),
    ("x,y,z\n1,2\n", "line 2: column z: missing value"),
    ("x,y,z,roll,pitch,yaw\n1,2,3,0,nan,0\n", "line 2: column pitch: expected a finite number, got nan"),
    ("x,y,z\n1,2,inf\n", "line 2: column z: expected a finite number, got inf"),
    ("", "the file is empty"),
    ("x,y,z\n", "no poses in the file, only a header"),
])
def test_bad_csv_files_name_the_file_line_and_column(tmp_path, text, message):
    path = _csv(tmp_path, text)
    with pytest.raises(ws.PoseError) as info:
        ws.read_poses_csv(path)
    assert str(info.value).startswith(f"{path}: {message}")


def test_unreadable_csv(tmp_path):
    with pytest.raises(ws.PoseError, match="absent.csv: cannot read the file: No such file"):
        ws.read_poses_csv(tmp_path / "absent.csv")
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"x,y,z\n\xff,1,2\n")
    with pytest.raises(ws.PoseError, match="binary.csv: not a UTF-8 text file"):
        ws.read_poses_csv(binary)


@given(angles)
def test_compiled_chords_use_the_same_rotation(rpy):
    """The per-pose kernels and ``rotation_matrices`` share one implementation of R."""
    from wrenchset.geometry import chord_geometry

    robot = ws.load_robot(Path(__file__).resolve().parents[1] / "configs" / "robocrane_6x6.yaml")
    rpy = np.array(rpy)
    position = np.arange(3.0 * len(rpy)).reshape(-1, 3)
    geom = chord_geometry(robot, ws.as_poses(position, rpy))
    arms = np.einsum("pij,mj->pmi", Rotation.from_euler("ZYX", rpy[:, ::-1]).as_matrix(), robot.attachments)
    np.testing.assert_allclose(geom.arm, arms, atol=1e-14)
    np.testing.assert_allclose(geom.chord, position[:, None, :] + arms - robot.anchors, atol=1e-13)


def test_rotation_matrices_refuse_a_wrong_shape():
    with pytest.raises(ws.PoseError, match=r"rpy: expected shape \(3,\) or \(P, 3\), got \(2,\)"):
        ws.rotation_matrices([0.1, 0.2])
