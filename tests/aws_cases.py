"""Robots and independent oracles shared by the available-wrench-set tests."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import wrenchset as ws
from wrenchset.bounds import tension_bounds


def robot(anchors, attachments=None, *, motion="spatial", rho=0.343, tmin=10.0, tmax=20000.0, mass=50.0,
          com=(0.0, 0.0, 0.0), payload=(0.0, 100.0), required=None) -> ws.Robot:
    data = {"name": "test", "motion": motion,
            "platform": {"mass": mass, "center_of_mass": list(com),
                         "payload": {"min": payload[0], "max": payload[1]}},
            "cable": {"linear_density": rho, "tension": {"min": tmin, "max": tmax}},
            "anchors": np.asarray(anchors, dtype=float).tolist()}
    if attachments is not None:
        data["attachments"] = np.asarray(attachments, dtype=float).tolist()
    if required is not None:
        data["required"] = required
    return ws.robot_from_mapping(data)


def singular_cube_robot(**kw) -> ws.Robot:
    """8 cables from the corners of a 6 m cube to the corners of a 0.6 m platform turned
    half a turn about z: every cable line meets the same linear complex, W_u has rank 5
    at every pose (a flat available wrench set).
    """
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    return robot(3.0 * corners + [0, 0, 3.0], 0.3 * corners * [-1, -1, 1], tmin=10.0, tmax=5000.0, rho=0.1, **kw)


def twelve_robot(**kw) -> ws.Robot:
    """12 cables from six masts (two winches each) 20 m from the centre at 25 m, to a 0.8 m platform."""
    mast = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    ang = np.repeat(mast, 2) + np.tile([-0.02, 0.02], 6)
    turn = np.repeat(mast, 2) + np.tile([-0.9, 0.9], 6)
    anchors = np.c_[20 * np.cos(ang), 20 * np.sin(ang), np.full(12, 25.0)]
    att = np.c_[0.8 * np.cos(turn), 0.8 * np.sin(turn), np.full(12, 0.5)]
    return robot(anchors, att, tmin=100.0, tmax=18000.0, rho=0.58, mass=300.0, payload=(0.0, 500.0), **kw)


def point_robot(anchors, **kw) -> ws.Robot:
    return robot(anchors, None, motion="point", **kw)


def statics(rob: ws.Robot, position, rpy=(0.0, 0.0, 0.0)):
    """W_x (n, m), f_cab (n,), tau_x bounds (m,) from the numpy statics and the bounds module."""
    poses = ws.as_poses(position, rpy)
    g = ws.chord_geometry(rob, poses)
    b = tension_bounds(rob, g)
    return (ws.wrench_matrix(rob, geometry=g, basis="tau_x")[0], ws.cable_weight_wrench(rob, geometry=g)[0],
            b.tau_x_min[0], b.tau_x_max[0])


def lp_feasible(Wx, fcab, lo, hi, wrench) -> bool:
    """Is ``Wx tau_x + f_cab = wrench`` solvable with lo <= tau_x <= hi (scipy's HiGHS)?"""
    res = linprog(np.zeros(Wx.shape[1]), A_eq=Wx, b_eq=np.asarray(wrench) - fcab,
                  bounds=list(zip(lo, hi, strict=True)), method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


def corners(Wx, fcab, lo, hi) -> np.ndarray:
    """All 2^m wrenches with every tau_x at a bound."""
    signs = np.array(list(itertools.product((0.0, 1.0), repeat=Wx.shape[1])))
    return fcab + (lo + signs * (hi - lo)) @ Wx.T


def hull_facets(points: np.ndarray, scale=None):
    """Distinct unit facet normals and offsets of the hull of points (qhull), optionally in scaled coordinates."""
    pts = points if scale is None else points * scale
    h = ConvexHull(pts, qhull_options="Qx")
    normals, offsets = h.equations[:, :-1], -h.equations[:, -1]
    key = np.round(np.c_[normals, offsets / np.abs(offsets).max()], 7)
    _, first = np.unique(key, axis=0, return_index=True)
    return normals[first], offsets[first], pts[h.vertices]


def same_rows(A: np.ndarray, B: np.ndarray, atol: float, count: bool = True) -> bool:
    """Every row of A is within atol of a row of B and vice versa (and, with
    ``count``, as many rows).
    """
    if A.shape[1:] != B.shape[1:] or (count and A.shape != B.shape):
        return False
    D = np.abs(A[:, None, :] - B[None, :, :]).max(axis=-1)
    return bool(D.min(axis=1).max() <= atol and D.min(axis=0).max() <= atol)
