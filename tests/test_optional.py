"""Optional extras: a missing one is named with the pip install to run; the core works without any."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import numpy as np
import pytest

import wrenchset as ws
from conftest import CONFIGS, ROOT
from wrenchset._optional import EXTRAS, check_extra, require
from wrenchset.cli import main
from wrenchset.exceptions import DistributionError, MissingDependencyError, MissingSolverError, WrenchsetError

SUSPENDED = str(CONFIGS / "suspended_8x6.yaml")
ROBOCRANE = str(CONFIGS / "robocrane_6x6.yaml")


def hide(monkeypatch, *packages: str) -> None:
    """Make ``import package`` (and of its submodules) fail as if it were not installed."""
    for name in list(sys.modules):
        if name.partition(".")[0] in packages:
            monkeypatch.setitem(sys.modules, name, None)
    for name in packages:
        monkeypatch.setitem(sys.modules, name, None)


def cli_error(capsys, *argv: str) -> str:
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("wrenchset: error: ")
    assert err.count("\n") == 1  # one line
    return err.removeprefix("wrenchset: error: ").rstrip("\n")


# ------------------------------------------------------------------ the one place
def test_require_names_the_extra(monkeypatch):
    hide(monkeypatch, "matplotlib")
    with pytest.raises(MissingDependencyError) as info:
        require("matplotlib.figure", "report", "wrenchset report")
    assert str(info.value) == ('wrenchset report needs matplotlib, from the [report] extra: '
                               'pip install "wrenchset[report]"')
    assert isinstance(info.value, ImportError) and isinstance(info.value, WrenchsetError)
    assert info.value.name == "matplotlib"


def test_require_returns_the_module():
    import matplotlib.figure

    assert require("matplotlib.figure", "report", "x") is matplotlib.figure


def test_distribution_names_differ_from_import_names(monkeypatch):
    hide(monkeypatch, "skimage")
    with pytest.raises(MissingDependencyError, match=r"^x needs scikit-image, from the \[report\] extra"):
        require("skimage.measure", "report", "x")


def test_a_broken_package_says_what_it_misses(tmp_path, monkeypatch):
    (tmp_path / "brokenpkg").mkdir()
    (tmp_path / "brokenpkg" / "__init__.py").write_text("import no_such_module_of_brokenpkg\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(MissingDependencyError) as info:
        require("brokenpkg", "report", "x")
    assert str(info.value).startswith('x needs brokenpkg, from the [report] extra: pip install "wrenchset[report]" '
                                      "(importing brokenpkg failed: No module named 'no_such_module_of_brokenpkg')")


def test_check_extra_names_every_missing_package(monkeypatch):
    check_extra("report", "x")  # all installed here
    hide(monkeypatch, "pandas", "tqdm")
    with pytest.raises(MissingDependencyError) as info:
        check_extra("report", "wrenchset report")
    assert str(info.value) == ('wrenchset report needs pandas and tqdm, from the [report] extra: '
                               'pip install "wrenchset[report]"')
    check_extra("report", "x", ["matplotlib"])  # only what is asked for


def test_extras_agree_with_pyproject():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]

    def names(requirements):
        return {r.split(">")[0].split("=")[0].split("[")[0].strip().lower() for r in requirements}

    assert names(extras["report"]) == set(EXTRAS["report"].values())
    assert names(extras["solvers"]) == set(EXTRAS["solvers"].values())
    assert [r.split(">")[0] for r in extras["dask"]] == ["dask[distributed]"]
    assert set(EXTRAS["dask"]) == {"dask", "distributed"}
    assert extras["all"] == ["wrenchset[report,dask,solvers]"]
    assert "wrenchset[report,dask,solvers]" in extras["test"]
    core = names(project["dependencies"])
    assert core == {"numpy", "scipy", "numba", "pydantic", "pyyaml", "cvxpy", "clarabel", "osqp", "qpsolvers",
                    "trimesh"}
    for extra in EXTRAS.values():
        assert not core & set(extra.values())


# ------------------------------------------------------------------ the report extra
def test_report_command_refuses_before_sweeping(capsys, monkeypatch, tmp_path):
    hide(monkeypatch, "matplotlib")
    out = tmp_path / "report"
    msg = cli_error(capsys, "report", ROBOCRANE, "--out", str(out), "--resolution", "3")
    assert msg == 'wrenchset report needs matplotlib, from the [report] extra: pip install "wrenchset[report]"'
    assert not out.exists()  # nothing was computed


def test_report_command_needs_dask_for_dask(capsys, monkeypatch, tmp_path):
    hide(monkeypatch, "distributed")
    out = tmp_path / "report"
    msg = cli_error(capsys, "report", ROBOCRANE, "--out", str(out), "--dask", "local")
    assert msg == 'wrenchset report --dask needs distributed, from the [dask] extra: pip install "wrenchset[dask]"'
    assert not out.exists()


def test_run_sweep_needs_dask_for_dask(monkeypatch, tmp_path):
    from wrenchset.sweep import SweepSettings, plan_sweep, run_sweep

    hide(monkeypatch, "dask", "distributed")
    plan = plan_sweep(ROBOCRANE, SweepSettings(resolution=3))
    with pytest.raises(MissingDependencyError, match=r"needs dask and distributed, from the \[dask\] extra: "
                                                     r'pip install "wrenchset\[dask\]"'):
        run_sweep(plan, tmp_path / "out", dask="local")
    assert not (tmp_path / "out").exists()


def test_compare_command_names_the_extra(capsys, monkeypatch, tmp_path):
    hide(monkeypatch, "matplotlib")
    msg = cli_error(capsys, "compare", ROBOCRANE, "--resolution", "3", "--out", str(tmp_path / "c"))
    assert msg == 'wrenchset compare needs matplotlib, from the [report] extra: pip install "wrenchset[report]"'


def test_report_figures_module_names_the_extra(monkeypatch):
    hide(monkeypatch, "matplotlib")
    monkeypatch.delitem(sys.modules, "wrenchset.report.figures", raising=False)
    import importlib

    with pytest.raises(MissingDependencyError, match=r"^wrenchset.report.figures needs matplotlib, from the "
                                                     r"\[report\] extra"):
        importlib.import_module("wrenchset.report.figures")


def test_table_and_progress_bar_name_the_extra(monkeypatch):
    from wrenchset.cli.progress import ProgressReporter
    from wrenchset.sweep import SweepResult

    hide(monkeypatch, "pandas", "tqdm")
    result = SweepResult.__new__(SweepResult)
    result.columns = {"pose": np.arange(3)}
    with pytest.raises(MissingDependencyError, match=r"SweepResult.table\(\) needs pandas, from the \[report\]"):
        result.table()
    with pytest.raises(MissingDependencyError, match=r"the progress bar needs tqdm, from the \[report\]"):
        ProgressReporter(bar=True)(1, 10)


# ------------------------------------------------------------------ the solvers extra
@pytest.mark.parametrize("solver, module", [("daqp", "daqp"), ("quadprog", "quadprog"), ("highs", "highspy")])
def test_qpsolvers_backend_names_the_extra(monkeypatch, solver, module):
    robot = ws.load_robot(SUSPENDED)
    hide(monkeypatch, module)
    with pytest.raises(MissingSolverError) as info:
        ws.distribute(robot, [[0, 0, 10]], solver=f"qpsolvers:{solver}")
    assert str(info.value) == (f"solver 'qpsolvers:{solver}' needs {module}, from the [solvers] extra: "
                               'pip install "wrenchset[solvers]"')
    assert isinstance(info.value, DistributionError)  # as every unavailable solver
    with pytest.raises(MissingSolverError):
        ws.TensionSolver(robot, solver=f"qpsolvers:{solver}")


@pytest.mark.parametrize("solver, module", [("DAQP", "daqp"), ("HIGHS", "highspy")])
def test_cvxpy_backend_names_the_extra(monkeypatch, solver, module):
    robot = ws.load_robot(SUSPENDED)
    hide(monkeypatch, module)
    with pytest.raises(MissingSolverError, match=rf"^solver 'cvxpy:{solver.lower()}' needs {module}, from the "
                                                 r'\[solvers\] extra: pip install "wrenchset\[solvers\]"$'):
        ws.distribute(robot, [[0, 0, 10]], solver=f"cvxpy:{solver.lower()}")


def test_distribute_command_names_the_extra(capsys, monkeypatch):
    hide(monkeypatch, "daqp")
    msg = cli_error(capsys, "distribute", SUSPENDED, "--position", "0", "0", "10", "--solver", "qpsolvers:daqp")
    assert msg == "solver 'qpsolvers:daqp' needs daqp, from the [solvers] extra: pip install \"wrenchset[solvers]\""


def test_core_solvers_need_no_extra(monkeypatch):
    robot = ws.load_robot(SUSPENDED)
    reference = ws.distribute(robot, [[0, 0, 10]], payload=200)
    hide(monkeypatch, "daqp", "quadprog", "highspy")
    for solver in ("cvxpy", "cvxpy:osqp", "qpsolvers:clarabel", "qpsolvers:osqp"):
        result = ws.distribute(robot, [[0, 0, 10]], payload=200, solver=solver)
        assert result.status[0] == ws.DistributionStatus.OPTIMAL, solver
        np.testing.assert_allclose(result.tau_x, reference.tau_x, rtol=1e-5, atol=1e-3 * robot.tension_max.max(),
                                   err_msg=solver)


def test_chebyshev_center_without_daqp(monkeypatch):
    from wrenchset.aws.mesh import chebyshev_center

    # the box |x_i| <= 1 and the triangle x >= 0, y >= 0, x + y <= 1 (inradius 1 - 1/sqrt(2))
    box = (np.vstack([np.eye(3), -np.eye(3)]), np.ones(6))
    triangle = (np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]]), np.array([0.0, 0.0, 1.0]))
    with_daqp = [chebyshev_center(*box), chebyshev_center(*triangle)]
    hide(monkeypatch, "daqp")
    without = [chebyshev_center(*box), chebyshev_center(*triangle)]
    r = 1.0 - 1.0 / np.sqrt(2.0)
    expected = [(np.zeros(3), 1.0), (np.array([r, r]), r)]
    for (c0, r0), (c1, r1), (centre, radius) in zip(with_daqp, without, expected, strict=True):
        assert r0 == pytest.approx(radius, abs=1e-9) and r1 == pytest.approx(radius, abs=1e-9)
        np.testing.assert_allclose(c0, centre, atol=1e-9)
        np.testing.assert_allclose(c1, centre, atol=1e-9)


def test_core_runs_with_every_extra_missing():
    """Statics, tension distribution and the available wrench set with its mesh, every extra hidden."""
    hidden = sorted({m for extra in EXTRAS.values() for m in extra})
    code = ("import sys\n"
            f"for name in {hidden!r}:\n"
            "    sys.modules[name] = None\n"
            "import numpy as np\n"
            "import wrenchset as ws\n"
            "from wrenchset.aws import available_wrench_set, wrench_set_view, capacity_margin\n"
            f"robot = ws.load_robot({SUSPENDED!r})\n"
            "r = ws.distribute(robot, [[0, 0, 10]], payload=200)\n"
            "q = ws.distribute(robot, [[0, 0, 10]], payload=200, solver='qpsolvers:clarabel')\n"
            "aws = available_wrench_set(robot, [0, 0, 10])\n"
            "mesh = wrench_set_view(aws)\n"
            "margin = capacity_margin(robot, [[0, 0, 10]])\n"
            f"square = ws.solve_statics(ws.load_robot({ROBOCRANE!r}), [[0, 0, 2]], model='parabolic')\n"
            "assert not any(sys.modules.get(n) for n in " + repr(hidden) + ")\n"
            "print(int(r.status[0]), int(q.status[0]), mesh.is_watertight, bool(mesh.volume > 0),\n"
            "      bool(np.isfinite(margin.margin[0])), int(square.status[0]))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.split() == ["0", "0", "True", "True", "True", "0"]
