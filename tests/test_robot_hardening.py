"""Robot files and Robot objects within limits: hostile files (alias bombs, devices, FIFOs, deep
nesting, huge values) are refused with one short line naming the file, and library inputs are
validated with the same rules and messages as the file.
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

import wrenchset as ws
from conftest import ROOT
from timeouts import time_limit
from wrenchset._validate import MAX_PROBLEMS
from wrenchset.cli import main
from wrenchset.exceptions import short_repr, shorten
from wrenchset.exchange import robot_file
from wrenchset.regions import BoxRegion, CylinderRegion

CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))
ROBOCRANE = ROOT / "configs" / "robocrane_6x6.yaml"
#: Longest line of an error message, whatever the value in the file.
LINE_LIMIT = 300


def _write(tmp_path: Path, text: str, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _problems(path: Path) -> list[tuple[str, str]]:
    with pytest.raises(ws.ConfigError) as info:
        ws.load_robot(path)
    err = info.value
    assert err.source == str(path)
    assert all(line.startswith(f"{path}: ") for line in str(err).splitlines())
    return err.problems


def _only(path: Path) -> tuple[str, str]:
    problems = _problems(path)
    assert len(problems) == 1, problems
    return problems[0]


def _laughs(levels: int = 9, width: int = 9) -> str:
    """Anchors of ``width`` aliases each, ``levels`` deep: ``width ** levels`` strings once expanded."""
    lines = ["  l0: &l0 [" + ", ".join(['"lol"'] * width) + "]"]
    for k in range(1, levels):
        lines.append(f"  l{k}: &l{k} [" + ", ".join([f"*l{k - 1}"] * width) + "]")
    return "\n".join(lines)


# --------------------------------------------------------------------------- aliases
BOMB_PLACES = {
    # key that the bomb is aliased into, and how the robocrane file is edited to do it
    "description": lambda text, last: text.replace("description: >", f"description: *{last}\nx_d: >"),
    "gravity": lambda text, last: text.replace("gravity: 9.81", f"gravity: *{last}"),
    "anchor": lambda text, last: text.replace("anchor: [-6.982, -4, 8]", f"anchor: *{last}", 1),
}


def _bomb_file(tmp_path: Path, place: str) -> Path:
    text = ROBOCRANE.read_text()
    assert "description: >" in text and "gravity: 9.81" in text
    # the anchors are defined under an unknown key, which the schema would only refuse after the YAML
    # checks, and aliased into an allowed one
    text = text.replace("name: robocrane-6x6\n", "name: robocrane-6x6\nlaughs:\n" + _laughs() + "\n")
    text = BOMB_PLACES[place](text, "l8")
    assert len(text) < 4000  # a few kB, as the file reported
    return _write(tmp_path, text, f"bomb-{place}.yaml")


@pytest.mark.parametrize("place", sorted(BOMB_PLACES))
def test_alias_bomb_is_refused_in_one_line_under_a_memory_limit(tmp_path, place):
    path = _bomb_file(tmp_path, place)
    script = textwrap.dedent(f"""
        import resource, sys
        limit = 600 * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        from wrenchset.cli import main
        sys.exit(main(["check", {str(path)!r}]))
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
               MKL_NUM_THREADS="1")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=30, env=env,
                          cwd=tmp_path)
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and len(lines[0]) <= LINE_LIMIT + len(str(path)), done.stderr[-2000:]
    # the smallest value that expands too far: 9 ** 5 strings
    assert lines[0].startswith(f"wrenchset: error: {path}: laughs.l4: line 10, column 7: ")
    assert lines[0].endswith(f"aliases expand this value to more than {robot_file.MAX_ALIAS_NODES} values "
                             "beyond those written: a robot file needs a few; write the values out instead")


def _alias_list(uses: int) -> str:
    # a: &a [1]; b: [*a, *a, ...]: each use adds 2 nodes (the list and its number)
    return "a: &a [1]\nb: [" + ", ".join(["*a"] * uses) + "]\n"


@pytest.mark.parametrize("loader", list(robot_file.LOADERS))
def test_alias_budget_counts_the_nodes_aliases_add(loader):
    budget = robot_file.MAX_ALIAS_NODES
    data = robot_file.parse_robot_yaml(_alias_list(budget // 2), "f.yaml", loader)
    assert len(data["b"]) == budget // 2 and data["b"][0] == [1]
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml(_alias_list(budget // 2 + 1), "f.yaml", loader)
    assert info.value.problems == [("b", "line 2, column 4: aliases expand this value to more than "
                                         f"{budget} values beyond those written: a robot file needs a few; "
                                         "write the values out instead")]


def test_aliases_within_the_budget_give_the_written_out_robot(tmp_path):
    text = ROBOCRANE.read_text()
    aliased = (text.replace("tension: {min: 10.0, max: 20000.0}", "tension: &limits {min: 10.0, max: 20000.0}")
               .replace("anchor: [-6.982, -4, 8], attachment: [-0.693, 0.4, 0]",
                        "anchor: &corner [-6.982, -4, 8], attachment: [-0.693, 0.4, 0]")
               .replace("anchor: [-6.982, -4, 8], attachment: [0, -0.8, 0]",
                        "anchor: *corner, attachment: [0, -0.8, 0], tension: *limits"))
    assert aliased.count("*") == 2
    a, b = ws.load_robot(ROBOCRANE), ws.load_robot(_write(tmp_path, aliased))
    for attr in ("anchors", "attachments", "tension_min", "tension_max", "linear_density"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr))


def test_aliases_nesting_too_deep_are_refused():
    # 40 levels written, each aliased inside the next: 40 * 2 levels once expanded
    lines = ["a0: &a0 [1]"] + [f"a{k}: &a{k} [[*a{k - 1}]]" for k in range(1, 40)]
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml("\n".join(lines) + "\n", "f.yaml")
    (key, msg), = info.value.problems
    assert key.startswith("a3") and msg.endswith(f"aliases nest this value deeper than {robot_file.MAX_DEPTH} "
                                                 "levels: a robot file needs a few")


@pytest.mark.parametrize("text, message", [
    ("a: *nowhere\n", "line 1, column 4: the alias *nowhere is used before its anchor is defined"),
    ("a: &x 1\nb: &x 2\n", "line 2, column 4: the anchor &x is defined twice (first on line 1): "
                           "give each anchor its own name"),
    ("a: 1\n---\nb: 2\n", "line 2, column 1: a second YAML document: a robot file holds one "
                          "(remove the '---' or '...')"),
], ids=["undefined-alias", "duplicate-anchor", "two-documents"])
@pytest.mark.parametrize("loader", list(robot_file.LOADERS))
def test_anchor_and_document_mistakes(text, message, loader):
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml(text, "f.yaml", loader)
    assert info.value.problems == [("", message)]


# --------------------------------------------------------------------------- depth and size
def _nested(levels: int, flow: bool) -> str:
    if flow:
        return "x: " + "[" * levels + "]" * levels + "\n"
    return "x:\n  " + "- " * levels + "1\n"  # block lists, compact form


@pytest.mark.parametrize("flow", [True, False], ids=["flow", "block"])
@pytest.mark.parametrize("loader", list(robot_file.LOADERS))
def test_nesting_limit(flow, loader):
    limit = robot_file.MAX_DEPTH
    robot_file.parse_robot_yaml(_nested(limit - 1, flow), "f.yaml", loader)  # the top mapping is one level
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml(_nested(limit, flow), "f.yaml", loader)
    (key, msg), = info.value.problems
    assert key == "" and msg.endswith(f"nested deeper than {limit} levels: a robot file needs a few "
                                      "(see docs/robot-files.md)")


@pytest.mark.parametrize("flow", [True, False], ids=["flow", "block"])
def test_file_nested_5000_deep_is_one_line_naming_the_file(tmp_path, capsys, flow):
    path = _write(tmp_path, ROBOCRANE.read_text() + _nested(5000, flow))
    with time_limit(10):
        assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith(f"wrenchset: error: {path}: line ")
    # libyaml's own limit (1000 levels) may stop a flow list first; both say what is wrong
    assert "nested deeper than 64 levels" in err or "exceeded maximum nesting depth" in err


def test_node_limit(monkeypatch):
    monkeypatch.setattr(robot_file, "MAX_NODES", 50)
    robot_file.parse_robot_yaml("x: [" + ", ".join(["1"] * 47) + "]\n", "f.yaml")  # mapping, key, list, 47 ones
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml("x: [" + ", ".join(["1"] * 48) + "]\n", "f.yaml")
    assert info.value.problems == [("", f"line 1, column {5 + 47 * 3}: more than 50 values: a robot file holds a few "
                                         "hundred (see docs/robot-files.md)")]


def test_integer_of_too_many_digits_is_refused_before_it_is_built(tmp_path):
    digits = robot_file.MAX_INT_DIGITS + 1
    text = ROBOCRANE.read_text().replace("mass: 50.0", "mass: " + "9" * digits)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith("  mass: 99"))
    assert _only(_write(tmp_path, text)) == (
        "platform.mass", f"line {line}: an integer of {digits} characters: no number in a robot file needs more "
                         f"than {robot_file.MAX_INT_DIGITS}")


def test_a_date_is_kept_as_written_and_an_invalid_one_does_not_raise(tmp_path):
    path = _write(tmp_path, ROBOCRANE.read_text().replace("gravity: 9.81", "gravity: 2001-13-45"))
    assert _only(path) == ("gravity", "expected a number, got '2001-13-45'")
    text = ROBOCRANE.read_text().replace("description: >", "description: 2024-01-31\nx: >")
    assert robot_file.parse_robot_yaml(text, "f.yaml")["description"] == "2024-01-31"


# --------------------------------------------------------------------------- files
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_a_device_is_refused_without_reading_it(device):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    with time_limit(5):
        assert _only(Path(device)) == ("", "cannot read the file: it is a character device, not a regular file: "
                                           "give the path of a YAML robot file")


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "robot.yaml"
    os.mkfifo(fifo)
    with time_limit(5):
        assert _only(fifo) == ("", "cannot read the file: it is a FIFO (named pipe), not a regular file: "
                                   "give the path of a YAML robot file")


def test_a_directory_is_refused(tmp_path):
    assert _only(tmp_path) == ("", "cannot read the file: it is a directory, not a regular file: "
                                   "give the path of a YAML robot file")


def test_a_file_above_the_size_cap_is_refused_without_reading_it(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as f:  # sparse: takes no disk space
        f.truncate(robot_file.MAX_FILE_BYTES + 1)
    with time_limit(5):
        assert _only(path) == ("", "the file is larger than 16 MB: a robot file is a few kB of YAML "
                                   "(see docs/robot-files.md)")


def test_the_read_itself_is_bounded(tmp_path, monkeypatch):
    text = ROBOCRANE.read_text()
    path = _write(tmp_path, text)
    monkeypatch.setattr(robot_file, "MAX_FILE_BYTES", len(text.encode()))
    assert ws.load_robot(path).m == 6  # exactly at the cap
    monkeypatch.setattr(robot_file, "MAX_FILE_BYTES", len(text.encode()) - 1)
    # the size given by fstat is checked first; the read stops at the cap + 1 too
    monkeypatch.setattr(os, "fstat", lambda fd, _real=os.fstat: _smaller(_real(fd)))
    assert _only(path)[1].startswith("the file is larger than ")


def _smaller(info: os.stat_result) -> os.stat_result:
    fields = list(info)
    fields[6] = 0  # st_size: as if the file grew after fstat
    return os.stat_result(fields)


@pytest.mark.parametrize("value, kind", [(3, "int"), (None, "NoneType"), (b"robot.yaml", "bytes"),
                                         (["robot.yaml"], "list")])
def test_load_robot_of_something_not_a_path(value, kind):
    with pytest.raises(ws.ConfigError) as info:
        ws.load_robot(value)
    assert str(info.value) == (f"<robot file>: expected the path of a robot file (a str or a pathlib.Path), "
                               f"got {kind}")


def test_a_path_with_a_nul_character():
    with pytest.raises(ws.ConfigError) as info:
        ws.load_robot("robot\x00.yaml")
    assert str(info.value) == "robot\\x00.yaml: cannot read the file: the path holds a NUL character"


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_both_loaders_give_the_same_data_and_robot(path):
    if "libyaml" not in robot_file.LOADERS:
        pytest.skip("PyYAML without libyaml")
    fast, _ = robot_file.load_robot_data(path, "libyaml")
    slow, _ = robot_file.load_robot_data(path, "python")
    assert fast == slow and fast == yaml.load(path.read_text(), Loader=robot_file.LOADERS["python"])
    a, b = ws.robot_from_mapping(fast), ws.robot_from_mapping(slow)
    for attr in ("anchors", "attachments", "linear_density", "axial_stiffness", "tension_min", "tension_max",
                 "center_of_mass", "disturbance_min", "disturbance_max", "required_wrenches"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr))


def test_the_fast_loader_is_the_default():
    assert next(iter(robot_file.LOADERS)) == ("libyaml" if yaml.__with_libyaml__ else "python")


@pytest.mark.parametrize("text", ["name: [unclosed\n", "a: b: c\n", "\tname: x\n", "a: 'x\n", "{a: 1\n"],
                         ids=["flow", "mapping", "tab", "quote", "brace"])
def test_both_loaders_refuse_bad_syntax_with_its_line(text):
    for loader in robot_file.LOADERS:
        with pytest.raises(ws.ConfigError) as info:
            robot_file.parse_robot_yaml(text, "f.yaml", loader)
        (key, msg), = info.value.problems
        assert key == "" and msg.startswith("line ") and "not valid YAML: " in msg, (loader, msg)


# --------------------------------------------------------------------------- message length
def _robocrane_data() -> dict:
    return copy.deepcopy(ws.load_robot(ROBOCRANE).raw)


HUGE = "x" * 100_000


def _huge_cases():
    yield "huge-string-name", lambda d: d.update(name=[HUGE])
    yield "huge-string-for-number", lambda d: d["platform"].update(mass=HUGE)
    yield "huge-motion", lambda d: d.update(motion=HUGE)
    yield "huge-unknown-key", lambda d: d.update({HUGE: 1})
    yield "huge-nested-key", lambda d: d["platform"].update({HUGE: 1})
    yield "huge-list-for-vector", lambda d: d["cables"][0].update(anchor=list(range(100_000)))
    yield "huge-list-for-string", lambda d: d.update(description=[[HUGE] * 1000] * 1000)
    yield "huge-mapping-for-number", lambda d: d.update(gravity={str(k): HUGE for k in range(1000)})
    yield "huge-integer", lambda d: d["platform"].update(mass=10**5000)
    yield "huge-integer-for-string", lambda d: d.update(name=10**5000)
    yield "many-problems", lambda d: d.update(cables=[{"anchor": HUGE}] * 1000)
    yield "complex-number", lambda d: d["platform"].update(mass=complex(1, 10**300))


@pytest.mark.parametrize("edit", [c[1] for c in _huge_cases()], ids=[c[0] for c in _huge_cases()])
def test_every_message_line_is_bounded_whatever_the_value(edit):
    data = _robocrane_data()
    edit(data)
    with pytest.raises(ws.ConfigError) as info:
        ws.robot_from_mapping(data, source="f.yaml")
    lines = str(info.value).splitlines()
    assert 1 <= len(lines) <= MAX_PROBLEMS + 1
    assert max(map(len, lines)) <= LINE_LIMIT, max(lines, key=len)[:400]


def test_many_problems_are_cut_to_a_count():
    data = _robocrane_data()
    data["cables"] = [{"anchor": "up"}] * 30
    with pytest.raises(ws.ConfigError) as info:
        ws.robot_from_mapping(data, source="f.yaml")
    problems = info.value.problems
    assert len(problems) == MAX_PROBLEMS + 1
    assert problems[0] == ("cables[0].anchor", "expected 3 numbers, got 'up'")
    assert problems[-1] == ("", f"{30 - MAX_PROBLEMS} more problem(s) not shown: fix these first")


@pytest.mark.parametrize("text", [
    "name: !" + "t" * 100_000 + " x\n",
    "a: *" + "n" * 100_000 + "\n",
    "a: &" + "n" * 100_000 + " 1\nb: &" + "n" * 100_000 + " 2\n",
    "a:\n" + "".join(f"  {'k' * 1000}{i}:\n    {'k' * 1000}:\n      a: 1\n      a: 2\n" for i in range(3)),
    "x: " + "[" * 40 + "!bad " + "x" * 10_000 + "]" * 40 + "\n",
], ids=["huge-tag", "huge-alias", "huge-anchor", "long-duplicate-key-path", "deep-tag"])
def test_every_yaml_message_line_is_bounded(text):
    for loader in robot_file.LOADERS:
        with pytest.raises(ws.ConfigError) as info:
            robot_file.parse_robot_yaml(text, "f.yaml", loader)
        lines = str(info.value).splitlines()
        assert max(map(len, lines)) <= LINE_LIMIT, max(lines, key=len)[:400]


def test_shorten_and_short_repr():
    assert shorten("abc", 5) == "abc" and shorten("abcdefgh", 5) == "ab..."
    assert short_repr("x" * 1000, 20) == "'xxxxxxx...xxxxxxxx'"
    assert short_repr(list(range(10**6))) == "[0, 1, 2, 3, 4, 5, ...]"
    assert short_repr(10**5000) == "<an integer of about 5001 digits>"

    class Broken:
        def __repr__(self):
            raise RuntimeError

    assert short_repr(Broken()).startswith("<Broken instance at 0x")


# --------------------------------------------------------------------------- Robot objects
# (edit of the robocrane file's data, the same change to the loaded Robot, the file's key, the Robot's)
SAME_RULES = [
    ("gravity-zero", lambda d: d.update(gravity=0), {"gravity": 0}, "gravity", "gravity"),
    ("gravity-negative", lambda d: d.update(gravity=-9.81), {"gravity": -9.81}, "gravity", "gravity"),
    ("gravity-bool", lambda d: d.update(gravity=True), {"gravity": True}, "gravity", "gravity"),
    ("mass-nan", lambda d: d["platform"].update(mass=float("nan")), {"mass": float("nan")}, "platform.mass", "mass"),
    ("mass-inf", lambda d: d["platform"].update(mass=float("inf")), {"mass": float("inf")}, "platform.mass", "mass"),
    ("mass-text", lambda d: d["platform"].update(mass="heavy"), {"mass": "heavy"}, "platform.mass", "mass"),
    ("mass-complex", lambda d: d["platform"].update(mass=50 + 1j), {"mass": 50 + 1j}, "platform.mass", "mass"),
    ("mass-huge-integer", lambda d: d["platform"].update(mass=10**400), {"mass": 10**400}, "platform.mass", "mass"),
    ("payload-negative", lambda d: d["platform"].update(payload={"min": -1.0, "max": 5.0}),
     {"payload_min": -1.0, "payload_max": 5.0}, "platform.payload.min", "payload_min"),
    ("payload-min-above-max", lambda d: d["platform"].update(payload={"min": 500.0, "max": 450.0}),
     {"payload_min": 500.0, "payload_max": 450.0}, "platform.payload", "payload_min"),
    ("tension-min-above-max", lambda d: d["cable"].update(tension={"min": 30000.0, "max": 20000.0}),
     {"tension_min": 30000.0}, "cable.tension", "tension_min[0]"),
    ("stiffness-negative", lambda d: d["cables"][4].update(axial_stiffness=-5.0),
     {"axial_stiffness": [7.85e6] * 4 + [-5.0, 7.85e6]}, "cables[4].axial_stiffness", "axial_stiffness[4]"),
    ("anchor-nan", lambda d: d["cables"][2].update(anchor=[0.0, float("nan"), 8.0]),
     {"anchors": np.where(np.arange(6)[:, None] == 2, [0.0, np.nan, 8.0], ws.load_robot(ROBOCRANE).anchors)},
     "cables[2].anchor", "anchors[2]"),
    ("motion-unknown", lambda d: d.update(motion="flying"), {"motion": "flying"}, "motion", "motion"),
    ("name-not-text", lambda d: d.update(name=3), {"name": 3}, "name", "name"),
    ("point-attachment", lambda d: d.update(motion="point"), {"motion": "point"}, "cables[0].attachment",
     "attachments[0]"),
    ("moment-on-point-mass", lambda d: d.update(motion="point", required={"wrenches": [[0, 0, -1, 0, 1, 0]]},
                                                cables=[{"anchor": c["anchor"]} for c in d["cables"]]),
     {"motion": "point", "attachments": 0.0, "required_wrenches": [[0, 0, -1, 0, 1, 0]]},
     "required.wrenches[0]", "required_wrenches[0]"),
]


@pytest.mark.parametrize("edit, changes, file_key, robot_key", [c[1:] for c in SAME_RULES],
                         ids=[c[0] for c in SAME_RULES])
def test_with_changes_refuses_what_the_file_refuses_with_the_same_message(edit, changes, file_key, robot_key):
    data = _robocrane_data()
    edit(data)
    with pytest.raises(ws.ConfigError) as from_file:
        ws.robot_from_mapping(data, source="f.yaml")
    with pytest.raises(ws.ConfigError) as from_robot:
        ws.load_robot(ROBOCRANE).with_changes(**changes)
    assert from_file.value.problems[0][0] == file_key
    assert from_robot.value.problems[0] == (robot_key, from_file.value.problems[0][1])
    assert str(from_robot.value).startswith(f"Robot.with_changes: {robot_key}: ")


def test_messages_of_robot_values(robocrane):
    def problems(**changes):
        with pytest.raises(ws.ConfigError) as info:
            robocrane.with_changes(**changes)
        return info.value.problems

    assert problems(gravity=0) == [("gravity", "must be > 0, got 0")]
    assert problems(mass=float("nan")) == [("mass", "expected a finite number, got nan")]
    assert problems(payload_min=500.0) == [("payload_min", "min (500 kg) is above max (450 kg)")]
    assert problems(linear_density=np.full(6, 0.3 + 0.1j)) == [
        ("linear_density", "expected real numbers, got complex ones: array([0.3+0.1j, 0.3+0.1j, "
                           "0....3+0.1j, 0.3+0.1j, 0.3+0.1j])")]
    shapes = problems(anchors=np.zeros((5, 3)))
    assert shapes[:5] == [("attachments", "expected shape (5, 3), got (6, 3)")] + [
        (key, "expected shape (5,), got (6,)") for key in ("linear_density", "axial_stiffness", "tension_min",
                                                           "tension_max")]
    assert shapes[5][0] == "cable_names" and shapes[5][1].startswith(
        "expected 5 strings, one per cable, got ('cable 1', 'cable 2', ")
    assert problems(anchors=np.zeros(3)) == [("anchors", "expected an (m, 3) array, one point per cable, got "
                                                         "shape (3,)")]
    assert problems(required_wrenches=[[1, 2, 3]]) == [
        ("required_wrenches", "expected a (k, 6) array of wrenches [Fx, Fy, Fz, Mx, My, Mz], got shape (1, 3)")]
    assert problems(tension_max="lots") == [("tension_max", "expected numbers, got 'lots'")]
    assert problems(tension_min=[1, 2, None, 4, 5, 6]) == [
        ("tension_min", "expected numbers, got [1, 2, None, 4, 5, 6]")]
    assert problems(workspace="everywhere") == [
        ("workspace", "expected a CylinderRegion, a BoxRegion or None, got 'everywhere'")]
    assert problems(raw=3) == [("raw", "expected a mapping, got int")]
    # fewer cables than DOF: refused in a file, accepted in code (the solvers refuse such a robot)
    few = robocrane.with_changes(anchors=robocrane.anchors[:5], attachments=robocrane.attachments[:5],
                                 linear_density=0.3, axial_stiffness=np.nan, tension_min=1, tension_max=2,
                                 cable_names=("a",) * 5)
    assert (few.m, few.n) == (5, 6) and few.linear_density.shape == (5,)


def test_with_changes_keeps_what_a_study_needs(robocrane):
    massless = robocrane.with_changes(linear_density=0.0)  # massless cables: allowed on a Robot
    np.testing.assert_array_equal(massless.linear_density, np.zeros(6))
    unset = robocrane.with_changes(axial_stiffness=[7.85e6, np.nan, 7.85e6, 7.85e6, 7.85e6, np.nan])
    assert np.isnan(unset.axial_stiffness[1]) and unset.axial_stiffness.dtype == float
    ints = robocrane.with_changes(tension_max=np.full(6, 30000, dtype=np.int64), center_of_mass=[0, 0, -1])
    assert ints.tension_max.dtype == float and np.all(ints.tension_max == 30000.0)
    np.testing.assert_array_equal(ints.center_of_mass, [0.0, 0.0, -1.0])
    one = robocrane.with_changes(required_wrenches=[0, 0, -10, 0, 0, 0])
    assert one.required_wrenches.shape == (1, 6)
    # a file's robot is unchanged by its own constructor's checks
    again = ws.Robot(**{k: getattr(robocrane, k) for k in robocrane.__dataclass_fields__})
    np.testing.assert_array_equal(again.anchors, robocrane.anchors)


def test_robot_constructor_validates_too(robocrane):
    values = {k: getattr(robocrane, k) for k in robocrane.__dataclass_fields__}
    with pytest.raises(ws.ConfigError) as info:
        ws.Robot(**{**values, "gravity": 0.0, "mass": -1.0})
    assert str(info.value) == "Robot: gravity: must be > 0, got 0.0\nRobot: mass: must be > 0, got -1.0"


def test_region_constructors_validate():
    with pytest.raises(ws.ConfigError) as info:
        CylinderRegion(np.zeros(2), 0.0, -1.0)
    assert info.value.problems == [("center", "expected shape (3,), got (2,)"), ("radius", "must be > 0, got 0.0"),
                                   ("height", "must be >= 0, got -1.0")]
    with pytest.raises(ws.ConfigError) as info:
        BoxRegion([0, 0, 0], [1, -1, 1])
    assert str(info.value) == "BoxRegion: min is above max along y"
    box = BoxRegion([0, 0, 0], [1, 2, 3])
    assert box.min.dtype == float and box.max.tolist() == [1.0, 2.0, 3.0]


def test_only_wrenchset_errors_escape(robocrane):
    for bad in ({"gravity": object()}, {"anchors": [[1, 2], [3]]}, {"cable_names": 7}, {"motion": ["spatial"]},
                {"required_wrenches": {"a": 1}}, {"center_of_mass": 1 + 2j}):
        with pytest.raises(ws.WrenchsetError):
            robocrane.with_changes(**bad)



# --------------------------------------------------------------------------- found by the fuzz
@pytest.mark.parametrize("loader", list(robot_file.LOADERS))
@pytest.mark.parametrize("value, tag", [("!!float heavy", "!!float"), ("!!int 1.5", "!!int"),
                                        ("!!bool maybe", "!!bool")])
def test_an_explicit_tag_that_cannot_read_its_value(loader, value, tag):
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml(f"name: x\nplatform:\n  mass: {value}\n", "f.yaml", loader)
    written = value.split()[1]
    assert info.value.problems == [("platform.mass", f"line 3: the tag {tag} cannot read '{written}': remove the "
                                                     "tag or fix the value")]
    assert robot_file.parse_robot_yaml("a: !!float 1\nb: !!str 2\n", "f.yaml", loader) == {"a": 1.0, "b": "2"}


def test_a_key_with_a_line_break_stays_on_one_line(tmp_path):
    text = ROBOCRANE.read_text() + 'required:\n  "a\\rb\\nc": 1\n'
    key, msg = _only(_write(tmp_path, text))
    assert (key, msg) == ("required.a\\rb\\nc", "unknown key")


@pytest.mark.parametrize("loader", list(robot_file.LOADERS))
@pytest.mark.parametrize("char", ["\x00", "\x07", "\ud800"])
def test_a_character_yaml_does_not_allow(loader, char):
    with pytest.raises(ws.ConfigError) as info:
        robot_file.parse_robot_yaml(f"a: {char}\n", "f.yaml", loader)
    assert str(info.value) == (f"f.yaml: character 4: the character {char!r} (U+{ord(char):04X}) is not allowed "
                               "in YAML: remove it")


def test_points_near_the_largest_float_are_accepted_without_warnings(tmp_path, capsys):
    text = ROBOCRANE.read_text().replace("anchor: [0, 8, 8]", "anchor: [0, 1e308, 8]")
    assert text.count("1e308") == 2
    path = _write(tmp_path, text)
    with np.errstate(all="raise"):
        assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert err == "" and "anchor extent [13.964, inf, 0.0] m" in out
    box = BoxRegion([-1e308, 0, 0], [1e308, 1e308, 1])
    np.testing.assert_array_equal(box.centroid, [0.0, 5e307, 0.5])


def test_a_fraction_too_large_for_float64_is_one_config_error():
    from fractions import Fraction

    robot = ws.load_robot(ROOT / "configs" / "robocrane_6x6.yaml")
    with pytest.raises(ws.ConfigError, match=r"mass: expected a finite number, got a number of 401 digits"):
        robot.with_changes(mass=Fraction(10**400))
