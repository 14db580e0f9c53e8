"""Chord geometry of every cable at every pose: the vertical cable planes.

For cable i at a pose, B_i = p + Q b_i.  The chord runs from the anchor A_i to
B_i; its horizontal length is the span B_ix >= 0, its signed rise B_iz, and its
length L_i.  The cable plane frame R_i has x_i = q_i1, the horizontal unit
vector from A_i towards B_i (the paper's gamma_i, Eq 6).

The per-pose kernels here are compiled with numba and shared by every batched
path (statics, tension distribution, wrench sets) so that the geometry is
written once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._jit import njit
from .parallel import run_batch
from .pose_core import pose_chords
from .poses import Poses, as_poses
from .robot import Robot

__all__ = ["ChordGeometry", "chord_geometry"]


@njit(nogil=True)
def _batch_chords(first, last, position, rpy, anchors, attachments, arm, chord) -> None:
    R = np.empty((3, 3))
    for p in range(first, last):
        pose_chords(position[p], rpy[p], anchors, attachments, R, arm[p], chord[p])


@dataclass(frozen=True, eq=False)
class ChordGeometry:
    """Chords of m cables at P poses.

    Attributes
    ----------
    arm : ndarray (P, m, 3)
        [m] Q b_i, from O_B to B_i in the fixed frame.
    chord : ndarray (P, m, 3)
        [m] B_i - A_i in the fixed frame.
    length : ndarray (P, m)
        [m] chord length L_i.
    span : ndarray (P, m)
        [m] horizontal span B_ix >= 0.
    rise : ndarray (P, m)
        [m] B_iz, height of B_i above A_i (negative when the platform hangs).
    direction : ndarray (P, m, 3)
        Horizontal unit vector q_i1 from A_i towards B_i; for a vertical
        cable (zero span), the fixed x axis.
    """

    arm: np.ndarray
    chord: np.ndarray
    length: np.ndarray
    span: np.ndarray
    rise: np.ndarray
    direction: np.ndarray

    @property
    def cos_beta(self) -> np.ndarray:
        """cos(beta_0) = B_ix / L_i, in [0, 1]."""
        return self.span / self.length

    @property
    def sin_beta(self) -> np.ndarray:
        """sin(beta_0) = B_iz / L_i."""
        return self.rise / self.length

    @property
    def unit_chord(self) -> np.ndarray:
        """(P, m, 3) unit vector from A_i to B_i."""
        return self.chord / self.length[..., None]


def chord_geometry(robot: Robot, poses: Poses | np.ndarray) -> ChordGeometry:
    """Chord geometry of every cable of ``robot`` at every pose, batched.

    ``poses`` is a :class:`~wrenchset.poses.Poses`, or one position (3,) or a
    batch (P, 3) [m] at zero orientation (see :func:`~wrenchset.poses.as_poses`).
    """
    poses = as_poses(poses)
    P, m = len(poses), robot.m
    arm, chord = np.empty((P, m, 3)), np.empty((P, m, 3))
    run_batch(_batch_chords, P, np.ascontiguousarray(poses.position), np.ascontiguousarray(poses.rpy), robot.anchors,
              robot.attachments, arm, chord)
    span = np.hypot(chord[..., 0], chord[..., 1])
    length = np.sqrt(span**2 + chord[..., 2] ** 2)
    direction = np.zeros_like(chord)
    flat = span > 0
    direction[..., 0] = np.where(flat, chord[..., 0] / np.where(flat, span, 1.0), 1.0)
    direction[..., 1] = np.where(flat, chord[..., 1] / np.where(flat, span, 1.0), 0.0)
    return ChordGeometry(arm, chord, length, span, chord[..., 2].copy(), direction)
