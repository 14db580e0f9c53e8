"""The kernel cache: its key, its folder, what a compilation at run time says, and the warm-up."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import wrenchset
from conftest import ROOT
from wrenchset import _jit

PACKAGE = Path(wrenchset.__file__).resolve().parent


def _cache_dir_of(package_parent: Path, env: dict | None = None) -> str:
    out = subprocess.run([sys.executable, "-c", "from wrenchset._jit import cache_dir; print(cache_dir())"],
                         cwd=package_parent, env={**os.environ, "PYTHONPATH": str(package_parent), **(env or {})},
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


@pytest.fixture(scope="module")
def package_copy(tmp_path_factory) -> Path:
    parent = tmp_path_factory.mktemp("tree")
    shutil.copytree(PACKAGE, parent / "wrenchset", ignore=shutil.ignore_patterns("__pycache__"))
    return parent


def test_cache_folder_is_keyed_on_every_kernel_module(package_copy):
    """An edit to any kernel module, not only the one that defines a kernel, opens a new folder;
    an edit elsewhere does not.
    """
    env = {"NUMBA_CACHE_DIR": str(package_copy / "cache")}
    before = _cache_dir_of(package_copy, env)
    assert before.startswith(str(package_copy / "cache" / "numba-"))
    cli = package_copy / "wrenchset" / "cli" / "check.py"
    cli.write_text(cli.read_text() + "\n# not a kernel module\n")
    assert _cache_dir_of(package_copy, env) == before
    core = package_copy / "wrenchset" / "pose_core.py"
    original = core.read_text()
    core.write_text(original + "\n# an edit to an inlined helper\n")
    try:
        assert _cache_dir_of(package_copy, env) != before
    finally:
        core.write_text(original)
    assert _cache_dir_of(package_copy, env) == before


def test_cache_folder_is_keyed_on_the_status_codes(package_copy):
    """The kernels read wrenchset.status's codes as constants: a changed code is a new folder,
    although status.py declares no kernel.
    """
    assert "status.py" in _jit.FROZEN_CONSTANTS
    assert PACKAGE / "status.py" not in _jit.kernel_sources()
    env = {"NUMBA_CACHE_DIR": str(package_copy / "cache")}
    before = _cache_dir_of(package_copy, env)
    codes = package_copy / "wrenchset" / "status.py"
    original = codes.read_text()
    assert "\nSLACK = 7\n" in original
    codes.write_text(original.replace("\nSLACK = 7\n", "\nSLACK = 11\n"))
    try:
        assert _cache_dir_of(package_copy, env) != before
    finally:
        codes.write_text(original)
    assert _cache_dir_of(package_copy, env) == before


def test_cache_folder_defaults_to_the_user_cache(package_copy, tmp_path):
    env = {"NUMBA_CACHE_DIR": "", "XDG_CACHE_HOME": str(tmp_path)}
    folder = Path(_cache_dir_of(package_copy, env))
    assert folder.parent == tmp_path / "wrenchset"
    assert folder.name.startswith("numba-")


def test_kernel_modules_are_found():
    names = {p.relative_to(PACKAGE).as_posix() for p in _jit.kernel_sources()}
    assert {"pose_core.py", "bounds.py", "distribution/native_kernel.py", "aws/margin_kernel.py", "statics.py"} <= names
    assert "robot.py" not in names and "cli/check.py" not in names


def test_kernels_cache_in_that_folder_and_leave_numbas_setting_alone():
    import numba

    from wrenchset.pose_core import pose_chords

    assert pose_chords._cache._cache_path.startswith(str(_jit.cache_dir()))
    assert numba.config.CACHE_DIR == os.environ.get("NUMBA_CACHE_DIR", "")


KERNELS = """
from wrenchset._jit import njit


@njit
def scaled(x, k):
    return k * x


@njit
def caller(x):
    zero = 0
    return scaled(x, 0) + scaled(x, 1) + scaled(x, 2) + scaled(x, zero)
"""


def test_constant_arguments_compile_one_specialisation(tmp_path, monkeypatch):
    """A kernel called with different constants from another is compiled once, for the plain type."""
    import importlib

    (tmp_path / "kernels_under_test.py").write_text(KERNELS)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("kernels_under_test")
    assert module.caller(2.0) == 6.0
    assert [str(sig) for sig in module.scaled.signatures] == ["(float64, int64)"]


def _statics(cache: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wrenchset", "statics", str(ROOT / "configs" / "robocrane_6x6.yaml"),
                           "--model", "massless", "--position", "0", "0", "1", "--json"],
                          env={**os.environ, "NUMBA_CACHE_DIR": str(cache)}, capture_output=True, text=True,
                          timeout=600)


def test_a_compilation_at_run_time_says_so_once_and_a_second_run_compiles_nothing(tmp_path):
    first = _statics(tmp_path)
    assert first.returncode == 0, first.stderr
    notices = [line for line in first.stderr.splitlines() if line.startswith("wrenchset: compiling")]
    assert len(notices) == 1
    assert "once" in notices[0] and "wrenchset warmup" in notices[0]
    second = _statics(tmp_path)
    assert second.returncode == 0
    assert "compiling" not in second.stderr
    assert second.stdout == first.stdout


def test_warm_up_leaves_nothing_to_compile(tmp_path):
    """After ``wrenchset warmup`` a command loads every kernel from the cache (a fresh process says
    nothing of compiling), and a second warm-up compiles nothing.
    """
    from wrenchset.warmup import builtin_robots

    assert {(r.motion, r.m, r.n) for r in builtin_robots()} == {
        ("spatial", 8, 6), ("spatial", 6, 6), ("point", 4, 3), ("point", 3, 3), ("planar", 4, 3), ("planar", 3, 3)}
    env = {**os.environ, "NUMBA_CACHE_DIR": os.environ.get("NUMBA_CACHE_DIR", "")}
    warm = subprocess.run([sys.executable, "-m", "wrenchset", "warmup"], env=env, capture_output=True, text=True,
                          timeout=1800)
    assert warm.returncode == 0, warm.stderr
    assert "warm-up done" in warm.stderr.splitlines()[-1]
    for args in (["distribute", "configs/suspended_8x6.yaml", "--position", "5", "5", "10", "--json"],
                 ["aws", "configs/stadium_cam_4x3.yaml", "--position", "0", "0", "10", "--json"]):
        run = subprocess.run([sys.executable, "-m", "wrenchset", *args], cwd=ROOT, env=env, capture_output=True,
                             text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        assert "compiling" not in run.stderr, run.stderr
    again = subprocess.run([sys.executable, "-m", "wrenchset", "warmup"], env=env, capture_output=True, text=True,
                           timeout=600)
    assert "(0.0 s of it compiling" in again.stderr
    skipped = subprocess.run([sys.executable, "-m", "wrenchset", "warmup", "--if-needed"], env=env,
                             capture_output=True, text=True, timeout=600)
    assert skipped.returncode == 0 and "compiling" not in skipped.stderr and "warm-up done" not in skipped.stderr


def test_an_unwritable_cache_falls_back_to_a_keyed_folder(package_copy, tmp_path):
    """Where the cache folder cannot be made, a folder of the same key in the temporary folder
    serves (never numba's __pycache__ beside the sources, which would not see an edit elsewhere).
    """
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the cache's parent would be\n")
    env = {"NUMBA_CACHE_DIR": str(blocker / "cache"), "TMPDIR": str(tmp_path / "tmp")}
    (tmp_path / "tmp").mkdir()
    code = ("import logging, sys; logging.basicConfig(stream=sys.stderr)\n"
            "from wrenchset._jit import cache_dir\nfrom wrenchset.pose_core import rotation_into\n"
            "print(cache_dir()); print(rotation_into._cache._cache_path)")
    out = subprocess.run([sys.executable, "-c", code], cwd=package_copy,
                         env={**os.environ, "PYTHONPATH": str(package_copy), **env}, capture_output=True,
                         text=True, check=True)
    folder, kernel_cache = out.stdout.split()
    assert Path(folder).parent.parent == tmp_path / "tmp"
    assert Path(folder).name.startswith("numba-")
    assert kernel_cache.startswith(folder)
    assert "cannot write the kernel cache" in out.stderr


def test_a_kernel_sent_to_a_fresh_process_runs_there(tmp_path):
    """A pickled kernel (as a worker process receives it) compiles and runs in a process that has
    imported nothing of wrenchset before.
    """
    import pickle

    from wrenchset.pose_core import rotation_into

    blob = tmp_path / "kernel.pickle"
    blob.write_bytes(pickle.dumps(rotation_into))
    code = ("import pickle, sys, numpy as np\n"
            f"kernel = pickle.loads(open({str(blob)!r}, 'rb').read())\n"
            "R = np.empty((3, 3)); kernel(0.0, 0.0, np.pi / 2, R)\n"
            "print(np.round(R, 12).tolist())")
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "c")},
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    import json

    import numpy as np

    np.testing.assert_allclose(json.loads(out.stdout), [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
                               atol=1e-12)


def test_warm_up_skips_what_a_missing_extra_stops(monkeypatch):
    """Without the [report] extra the comparison and report steps are skipped, the rest is done."""
    from wrenchset import warmup
    from wrenchset.exceptions import MissingDependencyError

    def missing():
        raise MissingDependencyError("wrenchset compare needs matplotlib, from the [report] extra")

    done = []
    steps = [("statics", lambda: done.append("statics")), ("model comparison", missing),
             ("distribution", lambda: done.append("distribution"))]
    monkeypatch.setattr(warmup, "_steps", lambda robots: iter(steps))
    report = warmup.warm_up()
    assert done == ["statics", "distribution"]
    assert report.steps == 2


def test_the_warm_up_marker_is_keyed_on_this_copy_and_python():
    from wrenchset.warmup import marker_path

    marker = marker_path()
    assert marker.parent == _jit.cache_dir()
    assert marker.name.startswith(f"warm-py{sys.version_info[0]}{sys.version_info[1]}-")
