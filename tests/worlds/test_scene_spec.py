"""The TOML scene format: shipped scenes validate, bad files fail on one line."""

import tomllib

import pytest

from dofscout.cli import main
from dofscout.errors import SceneError
from dofscout.worlds.spec import load_scene_spec, parse_scene_spec
from dofscout.worlds.world import SHIPPED_SCENES, scene_path

DOOR = {
    "name": "door",
    "shape": "box",
    "size": [0.45, 0.02, 1.0],
    "pos": [0.0, 0.0, 1.0],
    "kind": "revolute",
    "axis": [0.0, 0.0, 1.0],
    "anchor": [-0.45, 0.0, 1.0],
    "lower": -0.5,
    "upper": 1.0,
    "mass": 10.0,
}


def _write(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


def _toml_object(obj):
    def fmt(v):
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        return repr(v)

    return "[[objects]]\n" + "\n".join(f"{k} = {fmt(v)}" for k, v in obj.items()) + "\n"


@pytest.mark.parametrize("name", SHIPPED_SCENES)
def test_shipped_scenes_validate(name):
    spec = load_scene_spec(scene_path(name))
    assert spec.scene.name == name
    assert len(spec.objects) >= 2


def test_apartment_has_what_the_issue_asks():
    spec = load_scene_spec(scene_path("apartment"))
    kinds = [o.kind for o in spec.objects]
    assert len(spec.objects) >= 10
    assert sum(k in ("revolute", "prismatic") for k in kinds) >= 6
    doors = [o for o in spec.objects if o.kind == "revolute"]
    assert len(doors) >= 3
    # Left- and right-hinged: the hinge on either side of the door's centre
    # along its width (signed by the direction in which q opens it).
    sides = {
        (o.anchor[0] - o.pos[0]) + (o.anchor[1] - o.pos[1]) > 0
        for o in doors
        if o.anchor is not None
    }
    assert sides == {True, False}
    assert len({(o.lower, o.upper) for o in doors}) == len(doors)
    assert len({o.frictionloss for o in doors}) == len(doors)
    prismatic = [o for o in spec.objects if o.kind == "prismatic"]
    assert sum(o.name.startswith("drawer") for o in prismatic) >= 2
    assert any("sliding" in o.name for o in prismatic)
    assert sum(k == "static" for k in kinds) >= 3
    assert {"table", "box"} <= {o.name for o in spec.objects}


def test_wall_and_door_is_a_wall_and_a_sliding_door():
    spec = load_scene_spec(scene_path("wall-and-door"))
    assert sorted(o.kind for o in spec.objects) == ["prismatic", "static"]


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"kind": "hinge"}, ["object 'door'", "field 'kind'", "unknown kind", "static, revolute"]),
        ({"lower": 2.0}, ["object 'door'", "lower < upper"]),
        ({"mass": None}, ["object 'door'", "field 'mass'", "required"]),
        ({"axis": None}, ["object 'door'", "field 'axis'", "required"]),
        ({"size": [0.45, -0.02, 1.0]}, ["object 'door'", "field 'size'", "positive"]),
        ({"size": [0.45, 0.02]}, ["object 'door'", "field 'size'", "takes 3 values"]),
        ({"shape": "torus"}, ["object 'door'", "field 'shape'", "box, cylinder"]),
        ({"colour": [1, 0, 0, 1]}, ["object 'door'", "field 'colour'"]),
        ({"damping": -1.0}, ["object 'door'", "field 'damping'"]),
    ],
)
def test_bad_objects_give_one_line_errors(tmp_path, change, words):
    obj = {k: v for k, v in {**DOOR, **change}.items() if v is not None}
    path = _write(tmp_path, _toml_object(obj))
    with pytest.raises(SceneError) as info:
        load_scene_spec(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(str(path))
    for w in words:
        assert w in msg


def test_missing_name_field_is_reported(tmp_path):
    obj = {k: v for k, v in DOOR.items() if k != "shape"}
    with pytest.raises(SceneError, match=r"object 'door': field 'shape': missing required field"):
        load_scene_spec(_write(tmp_path, _toml_object(obj)))


def test_duplicate_names_and_bad_toml(tmp_path):
    with pytest.raises(SceneError, match="unique"):
        load_scene_spec(_write(tmp_path, _toml_object(DOOR) * 2))
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene_spec(_write(tmp_path, "[[objects]\nname="))
    with pytest.raises(SceneError, match="cannot read"):
        load_scene_spec(tmp_path / "absent.toml")


def test_parse_accepts_a_document():
    spec = parse_scene_spec(tomllib.loads(_toml_object(DOOR)))
    assert spec.objects[0].kind == "revolute"
    assert spec.scene.timestep == pytest.approx(1 / 300)


@pytest.mark.parametrize("command", ["scene check", "push", "render"])
def test_cli_exits_2_on_a_bad_scene(tmp_path, capsys, command):
    obj = {**DOOR, "kind": "wobbly"}
    path = _write(tmp_path, _toml_object(obj))
    argv = {
        "scene check": ["scene", "check", str(path)],
        "push": ["push", str(path), "door"],
        "render": ["render", str(path), "--out", str(tmp_path / "x.png")],
    }[command]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("dofscout: error: ")
    assert len(err.splitlines()) == 1
    assert "field 'kind'" in err
