"""Robot files: every mistake is refused with one ConfigError naming the file,
the key path and what is wrong; good files give the arrays they describe.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

import wrenchset as ws
from conftest import ROOT
from wrenchset.cli import main

ROBOCRANE = ROOT / "configs" / "robocrane_6x6.yaml"


def _robocrane_data() -> dict:
    # the shipped file parsed by the library's own loader, so 7.85e6 is a number
    return copy.deepcopy(ws.load_robot(ROBOCRANE).raw)


def _write(tmp_path: Path, data, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def _refusal(path: Path) -> ws.ConfigError:
    with pytest.raises(ws.ConfigError) as info:
        ws.load_robot(path)
    return info.value


def _single_problem(path: Path) -> tuple[str, str]:
    err = _refusal(path)
    assert len(err.problems) == 1, str(err)
    key, msg = err.problems[0]
    assert str(err) == (f"{path}: {key}: {msg}" if key else f"{path}: {msg}")
    return key, msg


def _set(*keys_and_value):
    *keys, value = keys_and_value

    def edit(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return edit


def _drop(*keys):
    def edit(d):
        for k in keys[:-1]:
            d = d[k]
        del d[keys[-1]]
    return edit


def _as_lists(d):
    d["anchors"] = [c["anchor"] for c in d["cables"]]
    d["attachments"] = [c["attachment"] for c in d["cables"]][:5]
    del d["cables"]


# (edit of the robocrane data, key path, exact message)
SCHEMA_ERRORS = [
    ("missing-key", _drop("platform", "mass"), "platform.mass", "missing key"),
    ("missing-top-key", _drop("name"), "name", "missing key"),
    ("missing-density", _drop("cable", "linear_density"), "cable.linear_density", "missing key"),
    ("missing-cables", _drop("cables"), "cables", "missing key (or give 'anchors' and 'attachments' lists)"),
    ("unknown-key", _set("platform", "masss", 3.0), "platform.masss", "unknown key"),
    ("unknown-top-key", _set("workspaces", {}), "workspaces", "unknown key"),
    ("wrong-length", _set("cables", 3, "anchor", [1.0, 2.0]), "cables[3].anchor", "expected 3 numbers, got 2"),
    ("wrong-length-long", _set("cables", 0, "attachment", [0, 0, 0, 0]), "cables[0].attachment",
     "expected 3 numbers, got 4"),
    ("wrong-type-vector", _set("cables", 3, "anchor", "up"), "cables[3].anchor", "expected 3 numbers, got 'up'"),
    ("wrong-type-number", _set("platform", "mass", "heavy"), "platform.mass", "expected a number, got 'heavy'"),
    ("wrong-type-bool", _set("gravity", True), "gravity", "expected a number, got True"),
    ("wrong-type-list", _set("cables", 5), "cables", "expected a list, got int"),
    ("wrong-type-mapping", _set("platform", 3), "platform", "expected a mapping of keys, got int"),
    ("wrong-type-name", _set("name", 3), "name", "expected a string, got 3"),
    ("unknown-motion", _set("motion", "flying"), "motion",
     "expected one of 'spatial', 'point' or 'planar', got 'flying'"),
    ("infinite", _set("platform", "mass", float("inf")), "platform.mass", "expected a finite number, got inf"),
    ("nan", _set("cable", "linear_density", float("nan")), "cable.linear_density",
     "expected a finite number, got nan"),
    ("nan-in-vector", _set("cables", 2, "anchor", [0.0, float("nan"), 8.0]), "cables[2].anchor",
     "expected a finite number, got nan"),
    ("huge-integer", _set("platform", "mass", 10**400), "platform.mass",
     "expected a finite number, got an integer of 401 digits"),
    ("zero-density", _set("cable", "linear_density", 0), "cable.linear_density", "must be > 0, got 0"),
    ("negative-density", _set("cable", "linear_density", -0.343), "cable.linear_density",
     "must be > 0, got -0.343"),
    ("negative-override-density", _set("cables", 2, "linear_density", -1.0), "cables[2].linear_density",
     "must be > 0, got -1.0"),
    ("zero-stiffness", _set("cable", "axial_stiffness", 0.0), "cable.axial_stiffness", "must be > 0, got 0.0"),
    ("negative-override-stiffness", _set("cables", 4, "axial_stiffness", -5.0), "cables[4].axial_stiffness",
     "must be > 0, got -5.0"),
    ("zero-sag-ratio", _set("cable", "max_sag_ratio", 0.0), "cable.max_sag_ratio", "must be > 0, got 0.0"),
    ("nan-sag-ratio", _set("cable", "max_sag_ratio", float("nan")), "cable.max_sag_ratio",
     "expected a finite number, got nan"),
    ("zero-mass", _set("platform", "mass", 0), "platform.mass", "must be > 0, got 0"),
    ("negative-mass", _set("platform", "mass", -50.0), "platform.mass", "must be > 0, got -50.0"),
    ("negative-payload", _set("platform", "payload", {"min": -1.0, "max": 5.0}), "platform.payload.min",
     "must be >= 0, got -1.0"),
    ("payload-min-above-max", _set("platform", "payload", {"min": 500.0, "max": 450.0}), "platform.payload",
     "min (500 kg) is above max (450 kg)"),
    ("tension-min-above-max", _set("cable", "tension", {"min": 30000.0, "max": 20000.0}), "cable.tension",
     "min (30000 N) is above max (20000 N)"),
    ("override-min-above-default-max", _set("cables", 1, "tension", {"min": 25000.0}), "cables[1].tension",
     "min (25000 N) is above max (20000 N)"),
    ("override-max-below-default-min", _set("cables", 4, "tension", {"max": 5.0}), "cables[4].tension",
     "min (10 N) is above max (5 N)"),
    ("tension-min-missing", _set("cable", "tension", {"max": 20000.0}), "cable.tension.min", "missing key"),
    ("anchor-count-mismatch", _as_lists, "attachments",
     "5 attachments for 6 anchors: give one attachment per anchor"),
    ("both-cable-forms", _set("anchors", [[0, 0, 8]] * 6), "cables",
     "give the cables either as 'cables' or as 'anchors' and 'attachments' lists, not both"),
    ("no-cables", _set("cables", []), "cables", "no cables given"),
    ("box-min-above-max", _set("workspace", {"box": {"min": [0, 0, 0], "max": [-1, 1, 1]}}), "workspace.box",
     "min is above max along x"),
    ("two-regions", _set("workspace", {"box": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                       "cylinder": {"center": [0, 0, 0], "radius": 1, "height": 1}}),
     "workspace", "give exactly one region: 'cylinder' or 'box'"),
    ("zero-radius", _set("workspace", "cylinder", "radius", 0.0), "workspace.cylinder.radius",
     "must be > 0, got 0.0"),
    ("disturbance-min-above-max",
     _set("required", {"disturbance": {"force": {"min": [0, 0, 60], "max": [50, 50, 20]}}}),
     "required.disturbance.force", "min is above max along z"),
    ("moment-min-above-max",
     _set("required", {"disturbance": {"moment": {"min": [6, -5, -5], "max": [5, 5, 5]}}}),
     "required.disturbance.moment", "min is above max along x"),
    ("required-wrench-length", _set("required", {"wrenches": [[0, 0, 0, 0, 0, 0], [1, 2, 3]]}),
     "required.wrenches[1]", "expected 6 numbers, got 3"),
    ("required-unknown", _set("required", {"torque": 1}), "required.torque", "unknown key"),
    ("disturbance-missing-max", _set("required", {"disturbance": {"force": {"min": [0, 0, 0]}}}),
     "required.disturbance.force.max", "missing key"),
]


@pytest.mark.parametrize("edit, key, message", [c[1:] for c in SCHEMA_ERRORS], ids=[c[0] for c in SCHEMA_ERRORS])
def test_each_mistake_is_one_error_with_file_key_path_and_message(tmp_path, edit, key, message):
    data = _robocrane_data()
    edit(data)
    assert _single_problem(_write(tmp_path, data)) == (key, message)


def test_an_infinite_sag_ratio_turns_the_limit_off(tmp_path):
    data = _robocrane_data()
    data["cable"]["max_sag_ratio"] = float("inf")
    robot = ws.load_robot(_write(tmp_path, data))
    assert robot.max_sag_ratio == np.inf
    assert robot.with_changes(max_sag_ratio=2.5).max_sag_ratio == 2.5
    with pytest.raises(ws.ConfigError, match=r"max_sag_ratio: must be > 0, got -1"):
        robot.with_changes(max_sag_ratio=-1.0)


def test_fewer_cables_than_dof(tmp_path):
    data = _robocrane_data()
    data["cables"] = data["cables"][:5]
    assert _single_problem(_write(tmp_path, data)) == (
        "cables", "5 cables for a 6-DOF (spatial) platform: at least 6 are needed")


def test_fewer_cables_than_dof_point_mass(tmp_path):
    data = _robocrane_data()
    data["motion"] = "point"
    data["cables"] = [{"anchor": [0, 0, 8]}, {"anchor": [5, 0, 8]}]
    assert _single_problem(_write(tmp_path, data)) == (
        "cables", "2 cables for a 3-DOF (point) platform: at least 3 are needed")


def test_attachment_on_its_anchor_at_the_workspace_centre(tmp_path):
    data = _robocrane_data()
    a, b = np.array(data["cables"][3]["anchor"]), np.array(data["cables"][3]["attachment"])
    # the cylinder's centroid is half its height above its centre
    centre = a - b - np.array([0.0, 0.0, 1.0])
    data["workspace"] = {"cylinder": {"center": centre.tolist(), "radius": 0.5, "height": 2.0}}
    key, msg = _single_problem(_write(tmp_path, data))
    assert key == "cables[3].attachment"
    assert msg.startswith("coincides with its anchor when the platform is at the workspace centre")


def test_attachment_on_its_anchor_lists_form(tmp_path):
    data = _robocrane_data()
    data["anchors"] = [c["anchor"] for c in data["cables"]]
    data["attachments"] = [c["attachment"] for c in data.pop("cables")]
    data["attachments"][4] = [0.0, 0.0, 0.0]
    data["workspace"] = {"box": {"min": [0, 8, 7], "max": [0, 8, 9]}}  # centre on anchor 5
    key, _ = _single_problem(_write(tmp_path, data))
    assert key == "attachments[4]"


def test_attachment_off_its_anchor_is_accepted_near_the_centre(tmp_path):
    data = _robocrane_data()
    a, b = np.array(data["cables"][3]["anchor"]), np.array(data["cables"][3]["attachment"])
    centre = a - b - np.array([0.0, 0.0, 1.0 + 1e-3])
    data["workspace"] = {"cylinder": {"center": centre.tolist(), "radius": 0.5, "height": 2.0}}
    assert ws.load_robot(_write(tmp_path, data)).m == 6


def test_several_mistakes_are_one_error_listing_each(tmp_path):
    data = _robocrane_data()
    data["platform"]["mass"] = -1
    data["cables"][2]["anchor"] = [1, 2]
    err = _refusal(_write(tmp_path, data))
    assert [k for k, _ in err.problems] == ["platform.mass", "cables[2].anchor"]
    assert str(err).count(str(tmp_path)) == 2


# --------------------------------------------------------------------------- motions
def _point_robot() -> dict:
    return {"name": "cam", "motion": "point", "platform": {"mass": 20.0},
            "cable": {"linear_density": 0.2, "tension": {"min": 10.0, "max": 5000.0}},
            "cables": [{"anchor": [sx * 50.0, sy * 30.0, 40.0]} for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]}


def _planar_robot() -> dict:
    return {"name": "plane", "motion": "planar", "platform": {"mass": 20.0},
            "cable": {"linear_density": 0.1, "tension": {"min": 10.0, "max": 5000.0}},
            "anchors": [[-5, 0, 5], [5, 0, 5], [0, 0, 6]],
            "attachments": [[-0.3, 0, 0], [0.3, 0, 0], [0, 0, 0.2]],
            "workspace": {"box": {"min": [-2, 0, 1], "max": [2, 0, 3]}}}


MOTION_ERRORS = [
    ("point-attachment", _point_robot, _set("cables", 2, "attachment", [0, 0, 0.1]), "cables[2].attachment",
     "a point-mass platform has every cable at its origin: use [0, 0, 0] or omit it"),
    ("point-centre-of-mass", _point_robot, _set("platform", "center_of_mass", [0, 0, -0.2]),
     "platform.center_of_mass", "a point-mass platform carries its mass at its origin: use [0, 0, 0] or omit it"),
    ("point-moment", _point_robot,
     _set("required", {"disturbance": {"moment": {"min": [0, 0, 0], "max": [0, 1, 0]}}}),
     "required.disturbance.moment.max", "a point-mass platform takes only Fx, Fy, Fz: My must be 0"),
    ("planar-anchor-y", _planar_robot, _set("anchors", 1, [5, 0.5, 5]), "anchors[1]",
     "a planar robot lies in the x-z plane: y must be 0"),
    ("planar-attachment-y", _planar_robot, _set("attachments", 2, [0, 0.1, 0.2]), "attachments[2]",
     "a planar robot lies in the x-z plane: y must be 0"),
    ("planar-missing-attachments", _planar_robot, _drop("attachments"), "attachments", "missing key"),
    ("planar-cylinder", _planar_robot,
     _set("workspace", {"cylinder": {"center": [0, 0, 1], "radius": 1, "height": 2}}), "workspace.cylinder",
     "a planar robot moves in the x-z plane: give a flat box with min[1] = max[1] = 0 instead"),
    ("planar-thick-box", _planar_robot, _set("workspace", "box", "max", [2, 1, 3]), "workspace.box",
     "a planar robot moves in the x-z plane: y must be 0 in min and max"),
    ("planar-out-of-plane-wrench", _planar_robot, _set("required", {"wrenches": [[0, 0, -10, 1, 0, 2]]}),
     "required.wrenches[0]", "a planar platform takes only Fx, Fz, My: Mx, Mz must be 0"),
]


@pytest.mark.parametrize("make, edit, key, message", [c[1:] for c in MOTION_ERRORS],
                         ids=[c[0] for c in MOTION_ERRORS])
def test_motion_specific_mistakes(tmp_path, make, edit, key, message):
    data = make()
    ws.robot_from_mapping(copy.deepcopy(data))  # the unedited robot is fine
    edit(data)
    assert _single_problem(_write(tmp_path, data)) == (key, message)


def test_point_mass_attachments_default_to_the_origin():
    robot = ws.robot_from_mapping(_point_robot())
    assert robot.n == 3 and robot.wrench_rows == (0, 1, 2)
    np.testing.assert_array_equal(robot.attachments, np.zeros((4, 3)))


def test_planar_robot_keeps_fx_fz_my():
    robot = ws.robot_from_mapping(_planar_robot())
    assert robot.n == 3 and robot.wrench_rows == (0, 2, 4)


# --------------------------------------------------------------------------- YAML level
def test_python_tag_is_refused_and_nothing_is_executed(tmp_path):
    marker = tmp_path / "executed"
    text = ROBOCRANE.read_text().replace(
        "name: robocrane-6x6", f"name: !!python/object/apply:os.system ['touch {marker}']")
    key, msg = _single_problem(_write(tmp_path, text))
    assert key == "name"
    assert msg.startswith("line 4: the tag !!python/object/apply:os.system is refused")
    assert not marker.exists()


def test_python_tag_deep_in_a_list_names_its_key_path(tmp_path):
    marker = tmp_path / "executed"
    text = ROBOCRANE.read_text().replace(
        "  - {anchor: [6.982, -4, 8], attachment: [0, -0.8, 0]}",
        f"  - {{anchor: !!python/object/apply:os.system ['touch {marker}'], attachment: [0, -0.8, 0]}}")
    key, _ = _single_problem(_write(tmp_path, text))
    assert key == "cables[2].anchor"
    assert not marker.exists()


def test_local_tag_is_refused(tmp_path):
    text = ROBOCRANE.read_text().replace("gravity: 9.81", "gravity: !metric 9.81")
    key, msg = _single_problem(_write(tmp_path, text))
    assert key == "gravity" and "the tag !metric is refused" in msg


def test_duplicate_key_is_refused_with_both_lines(tmp_path):
    text = ROBOCRANE.read_text().replace("  mass: 50.0\n", "  mass: 50.0\n  mass: 60.0\n")
    line = text.splitlines().index("  mass: 60.0") + 1
    assert _single_problem(_write(tmp_path, text)) == (
        "platform.mass", f"line {line}: duplicate key (first given on line {line - 1}): give each key once")


def test_duplicate_top_level_key(tmp_path):
    text = ROBOCRANE.read_text() + "gravity: 9.80665\n"
    key, msg = _single_problem(_write(tmp_path, text))
    assert key == "gravity" and "duplicate key" in msg


def test_bad_yaml_syntax_names_line_and_column(tmp_path):
    text = ROBOCRANE.read_text().replace("payload: {min: 0.0, max: 450.0}", "payload: {min: 0.0, max: 450.0")
    key, msg = _single_problem(_write(tmp_path, text))
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith("cable:"))
    assert key == "" and msg.startswith(f"line {line}, column ") and "not valid YAML" in msg


def test_unreadable_file(tmp_path):
    missing = tmp_path / "absent.yaml"
    assert _single_problem(missing) == ("", "cannot read the file: No such file or directory")
    assert _single_problem(tmp_path)[1].startswith("cannot read the file: ")


def test_binary_file(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_bytes(b"name: \xff\xfe")
    assert _single_problem(path) == ("", "not a UTF-8 text file (byte 6): a robot file is plain YAML text")


def test_empty_file_and_top_level_list(tmp_path):
    assert _single_problem(_write(tmp_path, "# nothing\n"))[1].startswith("the file is empty")
    assert _single_problem(_write(tmp_path, "- 1\n- 2\n")) == (
        "", "expected a mapping of keys at the top level, got list")


def test_recursive_alias_is_refused_with_its_key_path(tmp_path):
    text = ROBOCRANE.read_text() + "extra: &loop [1, *loop]\n"
    line = len(text.splitlines())
    assert _single_problem(_write(tmp_path, text)) == (
        "extra[1]", f"line {line}, column 8: an alias is used inside its own anchor: a robot file cannot hold "
                    "a recursive structure")


def test_numbers_without_a_dot_or_exponent_sign_are_numbers(tmp_path):
    text = ROBOCRANE.read_text().replace("axial_stiffness: 7.85e6", "axial_stiffness: 785e4")
    robot = ws.load_robot(_write(tmp_path, text))
    np.testing.assert_array_equal(robot.axial_stiffness, 7.85e6)
    assert ws.load_robot(ROBOCRANE).axial_stiffness[0] == 7.85e6


# --------------------------------------------------------------------------- good files
def test_both_cable_forms_give_the_same_robot():
    data = _robocrane_data()
    lists = copy.deepcopy(data)
    lists["anchors"] = [c["anchor"] for c in lists["cables"]]
    lists["attachments"] = [c["attachment"] for c in lists.pop("cables")]
    a, b = ws.robot_from_mapping(data), ws.robot_from_mapping(lists)
    for attr in ("anchors", "attachments", "linear_density", "axial_stiffness", "tension_min", "tension_max"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr))


def test_per_cable_overrides_apply_to_that_cable_only():
    data = _robocrane_data()
    data["cables"][1].update(tension={"max": 15000.0}, linear_density=0.5, name="spare")
    data["cables"][2]["axial_stiffness"] = 1e6
    robot = ws.robot_from_mapping(data)
    np.testing.assert_array_equal(robot.tension_max, [20000.0, 15000.0, 20000.0, 20000.0, 20000.0, 20000.0])
    np.testing.assert_array_equal(robot.tension_min, 10.0)
    np.testing.assert_array_equal(robot.linear_density, [0.343, 0.5, 0.343, 0.343, 0.343, 0.343])
    np.testing.assert_array_equal(robot.axial_stiffness, [7.85e6, 7.85e6, 1e6, 7.85e6, 7.85e6, 7.85e6])
    assert robot.cable_names[:3] == ("cable 1", "spare", "cable 3")


def test_stiffness_is_nan_where_none_is_given():
    data = _robocrane_data()
    del data["cable"]["axial_stiffness"]
    data["cables"][0]["axial_stiffness"] = 2e6
    robot = ws.robot_from_mapping(data)
    assert robot.axial_stiffness[0] == 2e6 and np.all(np.isnan(robot.axial_stiffness[1:]))


def test_defaults():
    data = _robocrane_data()
    for key in ("gravity", "workspace"):
        del data[key]
    del data["platform"]["center_of_mass"], data["platform"]["payload"]
    robot = ws.robot_from_mapping(data)
    assert robot.gravity == 9.81 and robot.motion == "spatial" and robot.workspace is None
    assert robot.payload_min == robot.payload_max == 0.0
    np.testing.assert_array_equal(robot.center_of_mass, 0.0)
    assert robot.source == "<mapping>"


def test_required_section_absent_gives_zeros_and_no_wrenches():
    robot = ws.load_robot(ROBOCRANE)
    np.testing.assert_array_equal(robot.disturbance_min, np.zeros(6))
    np.testing.assert_array_equal(robot.disturbance_max, np.zeros(6))
    assert robot.required_wrenches.shape == (0, 6)


def test_required_section_is_read_in_wrench_order():
    data = _robocrane_data()
    data["required"] = {"disturbance": {"force": {"min": [-50, -40, -20], "max": [50, 40, 20]},
                                        "moment": {"min": [-5, -4, -3], "max": [5, 4, 3]}},
                        "wrenches": [[1, 2, 3, 4, 5, 6], [0, 0, -100, 0, 0, 0]]}
    robot = ws.robot_from_mapping(data)
    np.testing.assert_array_equal(robot.disturbance_min, [-50, -40, -20, -5, -4, -3])
    np.testing.assert_array_equal(robot.disturbance_max, [50, 40, 20, 5, 4, 3])
    np.testing.assert_array_equal(robot.required_wrenches, [[1, 2, 3, 4, 5, 6], [0, 0, -100, 0, 0, 0]])


def test_required_force_only_leaves_moments_zero():
    data = _robocrane_data()
    data["required"] = {"disturbance": {"force": {"min": [-1, -2, -3], "max": [1, 2, 3]}}}
    robot = ws.robot_from_mapping(data)
    np.testing.assert_array_equal(robot.disturbance_max, [1, 2, 3, 0, 0, 0])


def test_with_changes_keeps_shapes_and_refuses_unknown_attributes(robocrane):
    light = robocrane.with_changes(linear_density=1e-9, required_wrenches=[[0, 0, -10, 0, 0, 0]])
    assert light.linear_density.shape == (6,) and np.all(light.linear_density == 1e-9)
    assert light.required_wrenches.shape == (1, 6)
    assert np.all(robocrane.linear_density == 0.343)  # the original is untouched
    with pytest.raises(ws.ConfigError) as info:
        robocrane.with_changes(density=1.0)
    assert str(info.value) == "Robot.with_changes: density: unknown attribute: see wrenchset.Robot for its attributes"


def test_cylinder_region_spans_up_from_its_centre(robocrane):
    region = robocrane.workspace
    assert region.z_range == (0.0, 5.0)
    np.testing.assert_array_equal(region.centroid, [0.0, 0.0, 2.5])
    inside = region.contains(np.array([[0, 0, 0], [2.5, 0, 5], [1.8, 1.7, 2], [0, 0, -0.01], [2.6, 0, 1]]))
    np.testing.assert_array_equal(inside, [True, True, True, False, False])


def test_mapping_errors_name_the_mapping_source():
    with pytest.raises(ws.ConfigError) as info:
        ws.robot_from_mapping({"name": "x"}, source="inline")
    assert all(line.startswith("inline: ") for line in str(info.value).splitlines())


# --------------------------------------------------------------------------- command line
def test_cli_check_refuses_a_bad_file_with_one_line_and_status_2(tmp_path, capsys):
    data = _robocrane_data()
    data["cables"][3]["anchor"] = [1.0, 2.0]
    path = _write(tmp_path, data, "bad.yaml")
    assert main(["check", str(path)]) == 2
    out, err = capsys.readouterr()
    assert err == f"wrenchset: error: {path}: cables[3].anchor: expected 3 numbers, got 2\n"
    assert "Traceback" not in err and out == ""


def test_cli_check_refuses_an_unsafe_file_without_running_it(tmp_path, capsys):
    marker = tmp_path / "executed"
    path = _write(tmp_path, f"name: !!python/object/apply:os.system ['touch {marker}']\n", "bad.yaml")
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err.startswith(f"wrenchset: error: {path}: name: line 1: the tag ")
    assert not marker.exists()


def test_cli_check_accepts_a_good_file(capsys):
    assert main(["check", str(ROBOCRANE)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("robot robocrane-6x6: 6 cables, 6 DOF (spatial)")
    assert out.endswith(f"{ROBOCRANE}: ok\n")
