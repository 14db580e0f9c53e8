"""A light import: ``import wrenchset``, ``wrenchset --help`` and ``wrenchset check`` load no
compiled kernel, not numba, and none of the large libraries; the public names still resolve; the
package's modules import each other without a cycle.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

import wrenchset as ws
from conftest import CONFIGS, ROOT
from wrenchset._jit import kernel_sources
from wrenchset.cli import COMMANDS

#: what the light paths must not load (import names)
HEAVY = ("numba", "llvmlite", "cvxpy", "dask", "distributed", "plotly", "matplotlib", "pandas", "pyarrow",
         "skimage", "trimesh", "scipy", "qpsolvers", "tqdm")


def kernel_modules() -> set[str]:
    """Dotted names of the package's modules that declare or call compiled kernels."""
    package = ROOT / "wrenchset"
    names = set()
    for path in kernel_sources():
        parts = path.relative_to(package).with_suffix("").parts
        parts = parts[:-1] if parts[-1] == "__init__" else parts
        names.add(".".join(("wrenchset",) + parts))
    return names


def loaded_by(code: str) -> tuple[set[str], str]:
    """The modules that ``code`` adds to those a bare interpreter of this environment loads (its site,
    its .pth files, any sitecustomize), and what it wrote on stdout, run in a fresh process.
    """
    script = ("import sys, json\n"
              "_before_ = set(sys.modules)\n"
              f"{code}\n"
              "sys.stderr.write('\\nMODULES=' + json.dumps(sorted(set(sys.modules) - _before_)))\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    modules = json.loads(proc.stderr.rpartition("MODULES=")[2])
    return set(modules), proc.stdout


def assert_light(modules: set[str]) -> None:
    heavy = sorted(m for m in modules if m.partition(".")[0] in HEAVY)
    assert heavy == [], f"loaded {heavy}"
    kernels = sorted(modules & kernel_modules())
    assert kernels == [], f"loaded the kernel modules {kernels}"


def test_the_kernel_modules_are_found():
    # the checks below are only as good as this list
    found = kernel_modules()
    assert {"wrenchset.statics", "wrenchset.bounds", "wrenchset.poses", "wrenchset.cables.parabolic",
            "wrenchset.distribution.native_kernel", "wrenchset.aws.margin_kernel", "wrenchset._jit"} <= found
    assert "wrenchset.robot" not in found and "wrenchset.cli" not in found


def test_import_is_light():
    modules, _ = loaded_by("import wrenchset\nprint(wrenchset.__version__, wrenchset.tol.newton_rtol)")
    assert "wrenchset" in modules and "wrenchset.tolerances" in modules
    assert_light(modules)


def test_help_is_light():
    modules, out = loaded_by("from wrenchset.cli import main\n"
                             "try:\n    main(['--help'])\nexcept SystemExit as exc:\n    assert exc.code == 0\n")
    assert_light(modules)
    assert "wrenchset.robot" not in modules and "pydantic" not in modules
    assert out.startswith("usage: wrenchset")
    for command in COMMANDS:
        assert f"    {command} " in out, command


@pytest.mark.parametrize("command", COMMANDS)
def test_command_help_is_light(command):
    modules, out = loaded_by("from wrenchset.cli import main\n"
                             f"try:\n    main([{command!r}, '--help'])\nexcept SystemExit as exc:\n"
                             "    assert exc.code == 0\n")
    assert_light(modules)
    assert out.startswith(f"usage: wrenchset {command} ")


def test_check_is_light():
    config = CONFIGS / "suspended_8x6.yaml"
    modules, out = loaded_by(f"from wrenchset.cli import main\nassert main(['check', {str(config)!r}]) == 0")
    assert_light(modules)
    assert out.splitlines()[0] == "robot suspended-8x6: 8 cables, 6 DOF (spatial)"
    assert out.splitlines()[-1] == f"{config}: ok"


def test_public_names_resolve_lazily():
    code = ("import sys, wrenchset\n"
            "listed = set(dir(wrenchset))\n"
            "out = {}\n"
            "for name in wrenchset.__all__:\n"
            "    value = getattr(wrenchset, name)\n"
            "    out[name] = [getattr(value, '__module__', None), getattr(value, '__name__', None),\n"
            "                 name in listed, name in vars(wrenchset)]\n"
            "print(json.dumps(out))\n")
    modules, stdout = loaded_by(code)
    found = json.loads(stdout)
    assert sorted(found) == sorted(ws.__all__)
    for name, (module, own_name, listed, cached) in found.items():
        assert listed, f"dir(wrenchset) misses {name}"
        assert cached, f"{name} was not kept in the namespace after its first look-up"
        if name == "tol":
            continue  # an instance, not a class or function
        assert module.startswith("wrenchset.") and own_name == name, (name, module, own_name)
        assert module in modules  # its module was imported by the look-up, not before
    # the values are those of the modules that define them
    for name in ws.__all__:
        value = getattr(ws, name)
        if name != "tol":
            assert getattr(sys.modules[value.__module__], name) is value


def test_names_are_loaded_on_first_use_only():
    code = ("import sys, wrenchset\n"
            "before = 'wrenchset.robot' in sys.modules\n"
            "robot = wrenchset.load_robot\n"
            "print(json.dumps([before, 'wrenchset.robot' in sys.modules, 'wrenchset.statics' in sys.modules]))\n")
    _, out = loaded_by(code)
    assert json.loads(out) == [False, True, False]


def test_submodules_and_unknown_names():
    assert ws.statics.solve_statics is ws.solve_statics
    assert ws.robot.Robot is ws.Robot
    with pytest.raises(AttributeError, match="module 'wrenchset' has no attribute 'no_such_name'"):
        ws.no_such_name  # noqa: B018 - the look-up raises
    assert not hasattr(ws, "__no_such_dunder__")
    assert set(ws.__all__) <= set(dir(ws))


@pytest.mark.parametrize("package", ["wrenchset.distribution", "wrenchset.report", "wrenchset.exchange",
                                     "wrenchset.aws"])
def test_subpackage_names_resolve(package):
    import importlib

    module = importlib.import_module(package)
    for name in module.__all__:
        value = getattr(module, name)
        assert value is not None and name in dir(module)
        if hasattr(value, "__module__") and hasattr(value, "__name__"):
            assert getattr(sys.modules[value.__module__], name) is value


def test_the_robot_module_gives_the_readers_of_robot_files():
    from wrenchset.exchange import robot_reader
    from wrenchset.robot import load_robot, robot_from_mapping

    assert load_robot is robot_reader.load_robot is ws.load_robot is ws.exchange.load_robot
    assert robot_from_mapping is robot_reader.robot_from_mapping is ws.robot_from_mapping
    assert {"load_robot", "robot_from_mapping", "Robot", "CylinderRegion"} <= set(ws.robot.__all__)
    assert ws.robot.CylinderRegion is ws.regions.CylinderRegion
    with pytest.raises(AttributeError, match="module 'wrenchset.robot' has no attribute 'no_such_name'"):
        ws.robot.no_such_name  # noqa: B018


def test_the_former_robot_file_module_is_the_exchange_one(monkeypatch):
    import importlib

    from wrenchset.exchange import robot_file

    monkeypatch.delitem(sys.modules, "wrenchset.robot_file", raising=False)
    with pytest.warns(DeprecationWarning, match="wrenchset.robot_file is deprecated: import "
                                                "wrenchset.exchange.robot_file instead"):
        old = importlib.import_module("wrenchset.robot_file")
    assert old is robot_file and old.MAX_FILE_BYTES == 16 * 2**20  # the same module: the same limits


@pytest.mark.parametrize("module", ["wrenchset", "wrenchset.exceptions"])
def test_the_former_name_of_wrench_error_warns_and_is_the_same_class(module):
    import importlib

    namespace = importlib.import_module(module)
    with pytest.warns(DeprecationWarning, match=rf"^{module}.WrenchSetError is deprecated: use "
                                                rf"{module}.WrenchError, the same class$") as record:
        assert namespace.WrenchSetError is ws.WrenchError
    assert record[0].filename == __file__  # the warning points at the code that used the name
    assert "WrenchSetError" not in ws.__all__ and "WrenchSetError" not in namespace.__dir__()
    assert issubclass(ws.WrenchError, ws.WrenchsetError) and issubclass(ws.WrenchError, ValueError)
    with pytest.raises(AttributeError, match=f"module '{module}' has no attribute 'NoSuchError'"):
        namespace.NoSuchError  # noqa: B018


def test_distribution_objectives_are_light():
    # the distribute command's parser reads them
    modules, out = loaded_by("from wrenchset.distribution import OBJECTIVES\nprint(json.dumps(list(OBJECTIVES)))")
    assert_light(modules)
    assert json.loads(out) == ["min-norm", "min-sum", "min-max"]


def test_cli_model_names_are_the_models():
    from wrenchset.cables import MODELS
    from wrenchset.cli.statics import MODEL_NAMES

    assert MODEL_NAMES == tuple(MODELS)


def test_the_flat_namespace_exports_every_error_and_entry_point():
    import importlib.metadata
    import inspect

    import wrenchset.exceptions as exceptions

    assert ws.__all__ == sorted(ws.__all__)
    errors = {name for name, obj in vars(exceptions).items()
              if inspect.isclass(obj) and issubclass(obj, exceptions.WrenchsetError)}
    assert errors <= set(ws.__all__)
    assert {"capacity_margin", "available_wrench_set", "DistributionProblem", "distribute", "solve_statics",
            "TensionSolver", "load_robot", "warm_up"} <= set(ws.__all__)
    for name in ws.__all__:
        assert getattr(ws, name) is not None, name
    assert ws.capacity_margin is importlib.import_module("wrenchset.aws").capacity_margin
    # one version: the package metadata is read from wrenchset.__version__
    assert importlib.metadata.version("wrenchset") == ws.__version__


# --------------------------------------------------------------------------- the import graph
def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _top_level_imports(body: list[ast.stmt]):
    """The import statements run when the module is imported: at top level, also in a top-level
    ``try`` or ``if`` (except ``if TYPE_CHECKING:``), never inside a function or a class.
    """
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.If):
            if not _is_type_checking(node):
                yield from _top_level_imports(node.body)
            yield from _top_level_imports(node.orelse)
        elif isinstance(node, ast.Try):
            for block in (node.body, *(h.body for h in node.handlers), node.orelse, node.finalbody):
                yield from _top_level_imports(block)


def import_graph(package: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports when it is imported (dotted names)."""
    modules = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package.parent).with_suffix("").parts
        is_package = parts[-1] == "__init__"
        modules[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    root = package.name
    graph = {}
    for name, (path, is_package) in modules.items():
        here = name.split(".") if is_package else name.split(".")[:-1]
        edges = set()
        for node in _top_level_imports(ast.parse(path.read_bytes(), str(path)).body):
            if isinstance(node, ast.Import):
                edges.update(a.name for a in node.names if a.name.partition(".")[0] == root)
                continue
            base = here[:len(here) - node.level + 1] if node.level else []
            target = ".".join(base + (node.module.split(".") if node.module else []))
            if target.partition(".")[0] != root:
                continue
            for alias in node.names:  # ``from . import x`` imports the submodule x when there is one
                sub = f"{target}.{alias.name}"
                edges.add(sub if sub in modules else target)
        graph[name] = {e for e in edges if e in modules and e != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph, as the modules along it (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        state[node] = 2
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_import_graph_reads_the_imports_run_at_import(tmp_path):
    pkg = tmp_path / "wrenchset"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import x\nimport wrenchset.b\n")
    (pkg / "a.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .b import y\n"
                              "def f():\n    from . import b\ntry:\n    from .sub import c\nexcept ImportError:\n"
                              "    pass\n")
    (pkg / "b.py").write_text("import os\n")
    (pkg / "sub" / "__init__.py").write_text("from .. import a\nfrom . import c\n")
    (pkg / "sub" / "c.py").write_text("from ..b import z\n")
    assert import_graph(pkg) == {"wrenchset": {"wrenchset.a", "wrenchset.b"}, "wrenchset.a": {"wrenchset.sub.c"},
                                 "wrenchset.b": set(), "wrenchset.sub": {"wrenchset.a", "wrenchset.sub.c"},
                                 "wrenchset.sub.c": {"wrenchset.b"}}


def test_the_package_has_no_import_cycle():
    graph = import_graph(ROOT / "wrenchset")
    assert {"wrenchset", "wrenchset.distribution", "wrenchset.distribution.planner", "wrenchset.robot",
            "wrenchset.regions", "wrenchset._validate", "wrenchset.exchange.robot_file",
            "wrenchset.exchange.robot_schema", "wrenchset.exchange.robot_reader", "wrenchset.aws.polytope",
            "wrenchset.aws.required", "wrenchset.sweep.columns", "wrenchset.cli._arg_types"} <= set(graph)
    # the readers of robot files import the Robot, never the other way round at import time
    assert "wrenchset.robot" in graph["wrenchset.exchange.robot_reader"]
    assert not any(m.startswith("wrenchset.exchange") for m in graph["wrenchset.robot"])
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)
