"""Fuzzed TOML scenes and MJCF snippets: a ``World`` or a one-line ``SceneError``."""

import json
import math
import tempfile
import warnings
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from dofscout.errors import DofscoutWarning, SceneError
from dofscout.worlds import World, load_world

FUZZ = settings(max_examples=120, deadline=10_000, derandomize=True, database=None)

_weird = st.one_of(
    st.sampled_from(
        [0.0, -0.0, -1.0, 1.0, 0.5, 1e300, -1e300, 1e-300, math.nan, math.inf, -math.inf]
    ),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.booleans(),
    st.text(max_size=6),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=5),
    st.lists(st.sampled_from([0.0, 1.0, -1.0, 1e300, math.nan]), min_size=3, max_size=3),
    st.just([]),
    st.just({"x": 1.0}),
)

_BASE_OBJECTS = [
    {"name": "wall", "shape": "box", "size": [1.0, 0.05, 1.0], "pos": [0.0, 1.0, 1.0],
     "kind": "static"},
    {"name": "door", "shape": "box", "size": [0.4, 0.03, 0.9], "pos": [0.0, 0.0, 1.0],
     "kind": "revolute", "axis": [0.0, 0.0, 1.0], "anchor": [-0.4, 0.0, 1.0], "lower": -0.5,
     "upper": 1.5, "mass": 10.0, "frictionloss": 1.0, "q0": 0.2,
     "parts": [{"name": "knob", "shape": "sphere", "size": [0.03], "pos": [0.3, -0.05, 0.0],
                "handle": True}]},
    {"name": "drawer", "shape": "box", "size": [0.2, 0.2, 0.1], "pos": [1.0, 0.0, 0.5],
     "kind": "prismatic", "axis": [0.0, -1.0, 0.0], "lower": 0.0, "upper": 0.3, "mass": 2.0,
     "damping": 0.5},
    {"name": "ball", "shape": "sphere", "size": [0.1], "pos": [-1.0, 0.0, 0.1], "kind": "free",
     "mass": 1.0},
]  # fmt: skip
_OBJECT_FIELDS = sorted(
    {k for o in _BASE_OBJECTS for k in o} | {"euler", "rgba", "armature", "typo"}
)
_SCENE_FIELDS = ["name", "timestep", "floor", "ball_start", "typo"]


def _toml(value):  # noqa: PLR0911 - one return per TOML type
    """One TOML value (inline tables and arrays, so every key fits on one line)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in value.items()) + "}"


def _toml_document(doc):
    return "\n".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in doc.items()) + "\n"


@st.composite
def _scene_documents(draw):
    """A valid scene with a few fields replaced, removed or added."""
    objects = [dict(o) for o in draw(st.lists(st.sampled_from(_BASE_OBJECTS), max_size=4))]
    scene = {"name": "fuzz"}
    for _ in range(draw(st.integers(min_value=0, max_value=3))):
        if objects and draw(st.booleans()):
            obj = objects[draw(st.integers(0, len(objects) - 1))]
            field = draw(st.sampled_from(_OBJECT_FIELDS))
        else:
            obj, field = scene, draw(st.sampled_from(_SCENE_FIELDS))
        if draw(st.integers(0, 4)) == 0:
            obj.pop(field, None)
        else:
            obj[field] = draw(_weird)
    doc = {"scene": scene, "objects": objects}
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.sampled_from(["objects", "scene", "typo"]))] = draw(_weird)
    return doc


def _load(name, content, outcome, listing):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8", errors="surrogatepass")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DofscoutWarning)
            result = outcome(lambda: load_world(path))
        assert listing(Path(tmp)) == [name]
    assert isinstance(result, World | SceneError), type(result)
    return result


@FUZZ
@given(doc=_scene_documents())
def test_toml_scene_with_fuzzed_fields(doc, outcome, listing):
    result = _load("scene.toml", _toml_document(doc), outcome, listing)
    if isinstance(result, World):
        assert len(result.objects) == len(doc["objects"]) > 0


_toml_lines = st.lists(
    st.one_of(
        st.sampled_from(["[scene]", "[[objects]]", "[[objects.parts]]", "[objects]", "name = 1",
                         'kind = "revolute"', 'shape = "box"', "size = [1, 1, 1]",
                         "pos = [0, 0, 0]", "mass = 1", "lower = 0", "upper = nan", "= 1"]),
        st.text(max_size=12),
    ),
    max_size=10,
).map("\n".join)  # fmt: skip


@FUZZ
@given(content=_toml_lines | st.binary(max_size=100))
def test_toml_scene_from_any_text(content, outcome, listing):
    _load("scene.toml", content, outcome, listing)


_mj_numbers = st.sampled_from(["0", "1", "-1", "0.5", "1e300", "-1e300", "nan", "inf", "x", ""])


@st.composite
def _mj_vector(draw, n_min=1, n_max=4):
    return " ".join(draw(st.lists(_mj_numbers, min_size=n_min, max_size=n_max)))


@st.composite
def _mj_body(draw, depth):
    name = draw(st.sampled_from(["a", "b", "door", "dofscout_x", "", "a"]))
    attrs = f'name="{name}"' if name else ""
    if draw(st.booleans()):
        attrs += f' pos="{draw(_mj_vector(3, 3))}"'
    if draw(st.integers(0, 3)) == 0:
        attrs += f' euler="{draw(_mj_vector(3, 3))}"'
    inner = []
    for _ in range(draw(st.integers(0, 2))):
        kind = draw(st.sampled_from(["hinge", "slide", "ball", "free", "bogus"]))
        j = f'<joint type="{kind}" axis="{draw(_mj_vector(3, 3))}"'
        if draw(st.booleans()):
            limited = draw(st.sampled_from(["true", "false", "auto"]))
            j += f' range="{draw(_mj_vector(2, 2))}" limited="{limited}"'
        if draw(st.booleans()):
            j += f' frictionloss="{draw(_mj_numbers)}" damping="{draw(_mj_numbers)}"'
        inner.append(j + "/>")
    for _ in range(draw(st.integers(0, 2))):
        shape = draw(
            st.sampled_from(["box", "sphere", "capsule", "cylinder", "ellipsoid", "mesh", "bogus"])
        )
        g = f'<geom type="{shape}" size="{draw(_mj_vector())}"'
        if draw(st.booleans()):
            g += f' mass="{draw(_mj_numbers)}"'
        if draw(st.integers(0, 3)) == 0:
            g += f' fromto="{draw(_mj_vector(6, 6))}"'
        inner.append(g + "/>")
    if depth < 2:
        inner += [draw(_mj_body(depth + 1)) for _ in range(draw(st.integers(0, 2)))]
    return f"<body {attrs}>{''.join(inner)}</body>"


@st.composite
def _mjcf(draw):
    angle = draw(st.sampled_from(["", '<compiler angle="radian"/>', '<compiler angle="degree"/>']))
    option = draw(st.sampled_from(["", '<option timestep="0"/>', '<option timestep="-1"/>',
                                   '<option timestep="0.002"/>']))  # fmt: skip
    bodies = "".join(draw(st.lists(_mj_body(0), max_size=3)))
    extra = draw(st.sampled_from(["", '<include file="missing.xml"/>', "<bogus/>", "</worldbody>"]))
    return f"<mujoco>{angle}{option}<worldbody>{bodies}{extra}</worldbody></mujoco>"


@FUZZ
@given(content=_mjcf() | st.text(max_size=40) | st.binary(max_size=60))
def test_mjcf_snippets(content, outcome, listing):
    result = _load("scene.xml", content, outcome, listing)
    if isinstance(result, World):
        for obj in result.objects:
            assert obj.name in result.truth


@st.composite
def _urdf(draw):
    """A robot of links and joints with fuzzed types, axes, limits, origins and geometry."""
    names = ["base", "door", "drawer", "base", ""]
    links = draw(st.lists(st.sampled_from(names), min_size=0, max_size=3))
    parts = []
    for name in links:
        shape = draw(
            st.sampled_from([
                f'<box size="{draw(_mj_vector(1, 4))}"/>',
                f'<cylinder radius="{draw(_mj_numbers)}" length="{draw(_mj_numbers)}"/>',
                f'<sphere radius="{draw(_mj_numbers)}"/>',
                '<mesh filename="missing.stl"/>',
                "",
            ])
        )  # fmt: skip
        inertial = ""
        if draw(st.booleans()):
            inertial = (
                f'<inertial><mass value="{draw(_mj_numbers)}"/>'
                f'<inertia ixx="{draw(_mj_numbers)}" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>'
                "</inertial>"
            )
        parts.append(
            f'<link name="{name}">{inertial}<collision><geometry>{shape}</geometry></collision>'
            "</link>"
        )
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["revolute", "prismatic", "continuous", "fixed", "floating",
                                     "planar", "bogus"]))  # fmt: skip
        parent, child = draw(st.sampled_from(names)), draw(st.sampled_from(names))
        joint = (
            f'<joint name="j{len(parts)}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{draw(_mj_vector(3, 3))}"/>'
            f'<axis xyz="{draw(_mj_vector(3, 3))}"/>'
        )
        if draw(st.booleans()):
            joint += f'<limit lower="{draw(_mj_numbers)}" upper="{draw(_mj_numbers)}"/>'
        if draw(st.booleans()):
            joint += f'<dynamics damping="{draw(_mj_numbers)}" friction="{draw(_mj_numbers)}"/>'
        parts.append(joint + "</joint>")
    root = draw(st.sampled_from(['<robot name="fuzz">', "<robot>", "<mujoco>"]))
    return f"{root}{''.join(parts)}</{root[1:6].strip()}>"


@FUZZ
@given(content=_urdf() | st.text(max_size=40))
def test_urdf_snippets(content, outcome, listing):
    result = _load("asset.urdf", content, outcome, listing)
    if isinstance(result, World):
        for obj in result.objects:
            assert obj.name in result.truth
