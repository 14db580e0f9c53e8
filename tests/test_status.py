"""One numbering of the outcomes (wrenchset.status): every status enum is built from its codes, one
outcome has one number in every enum, the enums print as their labels, and the one-pose solvers
return the same numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

import wrenchset as ws
from wrenchset import status as codes
from wrenchset.aws import MarginStatus
from wrenchset.bounds import BoundCode, cable_bound
from wrenchset.cables import StaticsStatus
from wrenchset.distribution import DistributionStatus, TensionSolver
from wrenchset.distribution.backends.native_backend import STATUS_OF_NATIVE
from wrenchset.distribution.native import NativeStatus, PoseSolver
from wrenchset.status import labels_of

POSE_ENUMS = (DistributionStatus, NativeStatus, StaticsStatus, MarginStatus)


@pytest.mark.parametrize("enum", POSE_ENUMS)
def test_every_pose_status_takes_its_value_from_the_codes(enum):
    for member in enum:
        assert member.value == codes.POSE_CODES[member.name] == getattr(codes, member.name), member


def test_the_bound_codes_come_from_the_codes():
    assert BoundCode.OK == codes.OK == 0
    for member in BoundCode:
        if member is not BoundCode.OK:
            assert member.value == getattr(codes, f"BOUND_{member.name}"), member


def test_one_outcome_has_one_number_and_one_number_one_outcome():
    seen: dict[str, int] = {}
    for enum in POSE_ENUMS:
        for member in enum:
            assert seen.setdefault(member.name, member.value) == member.value, (enum.__name__, member.name)
    assert {n: seen[n] for n in ("OK", "OPTIMAL", "INFEASIBLE", "SINGULAR", "SOLVER_ERROR", "INVALID")} == {
        "OK": 0, "OPTIMAL": 0, "INFEASIBLE": 1, "SINGULAR": 2, "SOLVER_ERROR": 3, "INVALID": 4}
    # the distribution's numbers are those it always had
    assert [int(s) for s in DistributionStatus] == [0, 1, 2, 3, 4, 5]
    # apart from OK / OPTIMAL (success), every code names one outcome
    values = [v for name, v in codes.POSE_CODES.items() if name != "OPTIMAL"]
    assert len(values) == len(set(values))
    assert set(codes.POSE_CODES) == {m.name for enum in POSE_ENUMS for m in enum}


def test_the_native_numbers_are_the_distributions():
    for member in DistributionStatus:
        assert NativeStatus[member.name] == member
        assert STATUS_OF_NATIVE[NativeStatus[member.name]] == member
    assert STATUS_OF_NATIVE[NativeStatus.INFEASIBLE_BOUNDS] == DistributionStatus.INFEASIBLE


def test_a_status_prints_as_its_label():
    assert str(DistributionStatus.INFEASIBLE) == "infeasible"
    assert str(DistributionStatus(1)) == "infeasible"
    assert f"{DistributionStatus.SOLVER_ERROR}" == "solver-error"
    assert f"[{DistributionStatus.OPTIMAL:>9}]" == "[  optimal]"
    assert "%s" % StaticsStatus.NOT_CONVERGED == "not-converged"  # noqa: UP031 - the %-format is what is checked
    assert str(NativeStatus.INFEASIBLE_BOUNDS) == str(NativeStatus.INFEASIBLE) == "infeasible"
    assert str(MarginStatus.FLAT) == "flat" and str(BoundCode.ZERO_CHORD) == "zero-chord"
    # a numeric format still writes the number, and the value is the int
    assert f"{DistributionStatus.SAG_LIMIT:d}" == "5" and f"{StaticsStatus.SLACK:03d}" == "007"
    assert DistributionStatus.INVALID == 4 and int(MarginStatus.INVALID) == 4
    for enum in POSE_ENUMS:
        for member in enum:
            assert str(member) == format(member) == member.label


def test_labels_of_an_array_of_codes():
    status = np.array([0, 7, 8, 2, 4, 7], dtype=np.int8)
    assert labels_of(StaticsStatus, status).tolist() == ["ok", "slack", "not-converged", "singular", "invalid",
                                                         "slack"]
    two_d = labels_of(DistributionStatus, np.array([[0, 5], [1, 3]]))
    assert two_d.shape == (2, 2) and two_d.tolist() == [["optimal", "sag-limit"], ["infeasible", "solver-error"]]
    assert labels_of(MarginStatus, np.array([], dtype=np.int8)).shape == (0,)


@pytest.mark.parametrize("bad", [1, 99, -1])
def test_labels_of_refuses_a_code_of_another_enum(bad):
    # 1 is the distribution's infeasible, not a statics status
    with pytest.raises(ValueError, match=f"^{bad} is not a StaticsStatus code$"):
        labels_of(StaticsStatus, np.array([0, bad, 2]))


def test_the_bound_kernel_returns_the_named_codes():
    """cable_bound's verdicts, one case each (a horizontal chord of 10 m, 1 N/m)."""
    L, c, s, w = 10.0, 1.0, 0.0, 1.0
    assert cable_bound(0.0, c, s, w, 10.0, 1e4, 0.0, 0.0)[2] == codes.BOUND_ZERO_CHORD == BoundCode.ZERO_CHORD
    assert cable_bound(L, c, s, w, 10.0, 1e4, 0.0, 0.0)[2] == codes.OK
    assert cable_bound(L, c, s, w, 10.0, 1.0, 0.0, 0.0)[2] == codes.BOUND_WEIGHT
    assert cable_bound(L, c, s, w, 5e3, 1e3, 0.0, 0.0)[2] == codes.BOUND_CROSSING
    assert cable_bound(L, c, s, w, 10.0, 20.0, 100.0, 0.0)[2] == codes.BOUND_VALIDITY
    assert cable_bound(L, c, s, w, 10.0, 20.0, 0.0, 100.0)[2] == codes.BOUND_SAG


def test_the_pose_solver_and_the_tension_solver_give_the_same_numbers(suspended):
    """The native one-pose kernel and the planning API on the same poses: the same code, where the
    kernel does not tell an infeasible pose's reason apart (INFEASIBLE_BOUNDS, printed ``infeasible``).
    """
    pose_solver, tension_solver = PoseSolver(suspended, payload=150.0), TensionSolver(suspended, payload=150.0)
    cases = {
        "optimal": (np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]), np.zeros(6)),
        "outside the AWS": (np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1e7])),
        "far outside": (np.array([60.0, 0.0, 10.0, 0.0, 0.0, 0.0]), np.zeros(6)),
    }
    got = {}
    for name, (pose, wrench) in cases.items():
        native = pose_solver.solve(pose, wrench)
        planned = tension_solver.solve(pose, wrench=wrench)
        assert native == planned and str(NativeStatus(native)) == str(DistributionStatus(planned)), name
        got[name] = int(native)
    assert got == {"optimal": codes.OPTIMAL, "outside the AWS": codes.INFEASIBLE, "far outside": codes.INFEASIBLE}
    # a cable whose tension.max cannot carry its weight: the kernel says why, with the same label
    weak = suspended.with_changes(tension_min=np.r_[1.0, np.full(7, 100.0)],
                                  tension_max=np.r_[20.0, np.full(7, 18000.0)])
    pose = cases["optimal"][0]
    native = PoseSolver(weak, payload=150.0).solve(pose)
    planned = TensionSolver(weak, payload=150.0).solve(pose)
    assert (native, planned) == (codes.INFEASIBLE_BOUNDS, codes.INFEASIBLE)
    assert str(NativeStatus(native)) == str(DistributionStatus(planned)) == "infeasible"


def test_the_square_statics_kernel_writes_the_statics_codes(robocrane):
    """OK and SLACK from the compiled Eq 26 solve (the massless model): the statics' own numbers."""
    ok = ws.solve_statics(robocrane, [[0.0, 0.0, 1.0]], model="massless")
    assert ok.status.tolist() == [codes.OK]
    pushed = ws.solve_statics(robocrane, [[0.0, 0.0, 1.0]], model="massless", wrench=[[0, 0, 1e6, 0, 0, 0]])
    assert pushed.status.tolist() == [codes.SLACK] and pushed.status_labels() == ["slack"]
