"""The JSON export's one-pass writer gives exactly the text of json.dumps(indent=2) with its
number lists joined (``to_json.dumps_reference``, the definition), for every document.

The expectation is json itself: real documents of the tool (several robots, both conventions,
named poses, calibrated and rounded descriptions) and generated ones (any nesting, hostile
strings and keys, every kind of number json writes, NaN and the infinities included).
"""

from __future__ import annotations

import json
import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import FIXTURES

from baxter_dh_cli import api
from baxter_dh_cli.export import to_json

ROBOTS = [
    (None, {"chain": "left"}),
    (None, {"chain": "head"}),
    (FIXTURES / "datasheets" / "ur5.urdf", {}),
    (FIXTURES / "datasheets" / "panda_hand.urdf", {}),
    (FIXTURES / "three_link.urdf", {}),
]


@pytest.mark.parametrize(("path", "options"), ROBOTS, ids=lambda v: str(getattr(v, "name", v)))
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_the_tools_documents_are_written_as_json_writes_them(path, options, convention):
    conv = api.convert(None if path is None else str(path), convention=convention, samples=20, **options)
    doc = to_json.document(conv)
    text = to_json.dumps(doc)
    assert text == to_json.dumps_reference(doc)
    assert json.loads(text) == json.loads(to_json.dumps_reference(doc))
    # The rewrite's pattern before it was made linear gives the same text on these documents.
    spread = json.dumps(doc, indent=2, ensure_ascii=False)
    assert _OLD_NUMBER_LIST.sub(_join, spread) == text


_OLD_NUMBER_LIST = re.compile(r"\[\n\s*((?:-?[0-9][0-9.eE+-]*,?\s*)+)\]")


def _join(m) -> str:
    return "[" + ", ".join(m.group(1).split()).replace(",,", ",") + "]"


def test_the_export_uses_the_one_pass_writer():
    conv = api.convert(None, samples=10)
    assert to_json.render(conv) == to_json.dumps_reference(to_json.document(conv)) + "\n"


NUMBERS = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-05, 1e16, -1e-300, 5e-324, math.pi, 0.1 + 0.2]),
)
SCALARS = st.one_of(NUMBERS, st.booleans(), st.none(), st.text(max_size=8))
KEYS = st.one_of(st.text(max_size=6), st.sampled_from(["", "[\n1]", '"', "\\", "\u2028", "é", "\x00"]))
DOCS = st.recursive(
    SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.lists(NUMBERS, max_size=4),
        st.lists(inner, max_size=3).map(tuple),
        st.dictionaries(KEYS, inner, max_size=5),
    ),
    max_leaves=30,
)


@settings(max_examples=400, deadline=None)
@given(doc=DOCS)
def test_any_document_is_written_as_json_writes_it(doc):
    assert to_json.dumps(doc) == to_json.dumps_reference(doc)


def test_what_it_does_not_know_goes_to_json_itself():
    class Flag(int):
        pass

    for doc in ({1: "a"}, {"a": Flag(3)}, [Flag(2), 1.5], {"a": [1, {2: 3}]}):
        assert to_json.dumps(doc) == to_json.dumps_reference(doc)
    with pytest.raises(TypeError):
        to_json.dumps({"a": object()})


def test_the_reference_rewrite_takes_linear_time_on_long_digit_runs():
    """A run of digits before a non-number once made the rewrite's pattern try every split."""
    doc = {"a": [10**60, "x"], "b": [-(10**80), None, 1.5], "c": [[1, 2], [3.5e-12, 4]]}
    assert to_json.dumps_reference(doc) == to_json.dumps(doc)
    assert '"c": [\n    [1, 2],\n    [3.5e-12, 4]\n  ]' in to_json.dumps(doc)
