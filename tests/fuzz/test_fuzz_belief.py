"""Fuzzed belief JSON: a ``BeliefView`` or a one-line ``ConfigError``."""

import json
import tempfile
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from dofscout.errors import ConfigError
from dofscout.viz.belief import BeliefView, load_belief

FUZZ = settings(max_examples=150, deadline=10_000, derandomize=True, database=None)

_scalars = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**400), max_value=10**400)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8)
)
_json = st.recursive(
    _scalars,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)
_field_names = st.sampled_from(
    ["name", "entropy", "p_static", "p_revolute", "p_prismatic", "joint", "lower", "upper",
     "friction", "lower_sd", "upper_sd", "friction_sd", "measure", "typo"]
)  # fmt: skip
_objects = st.dictionaries(_field_names, _json | _scalars, max_size=6)
_beliefs = st.fixed_dictionaries(
    {"objects": st.lists(_objects, max_size=4) | _json},
    optional={"entropy_scale": _scalars, "measure": _scalars},
)


def _load(text_or_bytes, outcome, listing):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "belief.json"
        if isinstance(text_or_bytes, bytes):
            path.write_bytes(text_or_bytes)
        else:
            path.write_text(text_or_bytes, encoding="utf-8")
        result = outcome(lambda: load_belief(path))
        assert listing(Path(tmp)) == ["belief.json"]
    assert isinstance(result, BeliefView | ConfigError), type(result)
    return result


@FUZZ
@given(doc=_beliefs | _json)
def test_any_json_document(doc, outcome, listing):
    result = _load(json.dumps(doc), outcome, listing)
    if isinstance(result, BeliefView):
        assert all(isinstance(v, float) for v in result.entropy.values())


@FUZZ
@given(data=st.binary(max_size=200))
def test_any_bytes(data, outcome, listing):
    _load(data, outcome, listing)


@settings(max_examples=5, deadline=None, derandomize=True, database=None)
@given(depth=st.integers(min_value=1, max_value=100_000))
def test_deep_nesting(depth, outcome, listing):
    _load("[" * depth + "]" * depth, outcome, listing)
