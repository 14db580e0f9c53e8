"""``wrenchset distribute``: JSON against the library, CSV poses, --check, error paths."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import wrenchset as ws
from conftest import CONFIGS, ROOT
from wrenchset.cli import main

CONFIG = str(CONFIGS / "suspended_8x6.yaml")


def run_json(capsys, *args: str) -> dict:
    assert main(["distribute", CONFIG, *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def run_error(capsys, *args: str) -> str:
    assert main(["distribute", *args]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("wrenchset: error:")
    return err


def test_json_matches_the_library(capsys, suspended):
    doc = run_json(capsys, "--position", "1", "2", "10", "--rpy", "0", "0", "0.05", "--payload", "200",
                   "--wrench", "100", "0", "0", "0", "0", "10")
    ref = ws.distribute(suspended, [[1, 2, 10]], [[0, 0, 0.05]], payload=200, wrench=[100, 0, 0, 0, 0, 10])
    (pose,) = doc["poses"]
    assert doc["objective"] == "min-norm" and doc["solver"] == "native" and doc["payload"] == 200
    assert pose["status"] == "optimal" and "reason" not in pose
    for key in ("tau_x", "tau_z", "tension_max", "length", "unstrained_length"):
        np.testing.assert_allclose(pose[key], getattr(ref, key)[0], rtol=1e-12)
    assert pose["residual"] < 1e-12 and pose["position"] == [1, 2, 10]


def test_csv_poses_objective_solver_and_infeasible(capsys, tmp_path, suspended):
    csv = tmp_path / "poses.csv"
    csv.write_text("x,y,z\n0,0,10\n60,0,10\n3,3,14\n")
    doc = run_json(capsys, "--poses", str(csv), "--objective", "min-max", "--solver", "cvxpy", "--validity")
    status = [p["status"] for p in doc["poses"]]
    assert status == ["optimal", "infeasible", "optimal"]
    assert doc["poses"][1]["reason"] == "wrench outside the available set"
    assert doc["poses"][1]["tau_x"] == [None] * suspended.m
    ref = ws.distribute(suspended, [[0, 0, 10]], objective="min-max", solver="cvxpy", validity=True)
    np.testing.assert_allclose(doc["poses"][0]["tension_max"], ref.tension_max[0], rtol=1e-9)


def test_solver_banners_stay_off_the_json(tmp_path):
    """HiGHS prints a banner from C; the JSON on standard output must still parse."""
    proc = subprocess.run([sys.executable, "-m", "wrenchset", "distribute", CONFIG, "--position", "0", "0", "10",
                           "--solver", "qpsolvers:highs", "--objective", "min-sum", "--json"],
                          capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["poses"][0]["status"] == "optimal"


def test_check_figures(capsys, suspended):
    doc = run_json(capsys, "--position", "0", "0", "10", "--check")
    ck = doc["poses"][0]["check"]
    assert ck["model"] == "elastic-catenary" and ck["converged"]
    assert 0 < ck["max_tension_error"] < 0.01 and 0 < ck["residual"] < 0.01
    assert len(ck["residual_wrench"]) == 6 and len(ck["tension_max"]) == suspended.m


def test_table_output(capsys):
    assert main(["distribute", CONFIG, "--position", "0", "0", "10", "--check"]) == 0
    out = capsys.readouterr().out
    assert "optimal" in out and "NE-1" in out and "elastic catenary: residual wrench" in out


def test_errors(capsys, tmp_path):
    assert "unknown backend 'fast'" in run_error(capsys, CONFIG, "--position", "0", "0", "10", "--solver", "fast")
    assert "not installed" in run_error(capsys, CONFIG, "--position", "0", "0", "10", "--solver", "cvxpy:MOSEK")
    assert "'min-max'" in run_error(capsys, CONFIG, "--position", "0", "0", "10", "--objective", "min-max")
    csv = tmp_path / "p.csv"
    csv.write_text("x,y,z\n0,0,10\n")
    assert "--rpy goes with --position" in run_error(capsys, CONFIG, "--poses", str(csv), "--rpy", "0", "0", "0")
    with pytest.raises(SystemExit):
        main(["distribute", CONFIG, "--position", "0", "0", "10", "--objective", "nope"])
    with pytest.raises(SystemExit):
        main(["distribute", CONFIG, "--position", "0", "0", "10", "--payload", "-3"])


def test_second_process_starts_without_compiling(tmp_path):
    """The compiled kernels come from numba's cache: a fresh process compiles nothing."""
    code = ("import sys\n"
            "from numba.core.registry import CPUDispatcher\n"
            "from wrenchset.cli import main\n"
            f"main(['distribute', {CONFIG!r}, '--position', '0', '0', '10', '--json'])\n"
            "missed = [f'{m}.{k}' for m, mod in list(sys.modules.items()) if m.startswith('wrenchset')\n"
            "          for k, v in vars(mod).items() if isinstance(v, CPUDispatcher) and v.stats.cache_misses]\n"
            "sys.stderr.write('COMPILED=' + ','.join(missed))\n")
    for _ in range(2):  # the first run may fill the cache
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600)
        assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().endswith("COMPILED="), proc.stderr[-500:]
