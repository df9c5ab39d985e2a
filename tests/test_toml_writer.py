"""The TOML writer against tomllib: every document it writes reads back as it was, with
hostile keys and strings (control characters, quotes, backslashes, dots, spaces,
non-ASCII, empty), and a scene's table round-trips through scene.toml."""

import math
import tomllib

import pytest

from fefric.io.scene import DEFAULT_SCENE, scene_from_dict, scene_to_dict
from fefric.io.toml_writer import dumps, inline_table

HOSTILE = [
    "",
    " ",
    "plain",
    "with space",
    "dotted.key",
    "a=b",
    "#hash",
    "[bracket]",
    '"double"',
    "'single'",
    "back\\slash",
    "new\nline",
    "carriage\rreturn",
    "tab\tstop",
    "nul\x00byte",
    "bell\x07 escape\x1b del\x7f",
    "".join(chr(c) for c in range(32)),
    "unicode éλ中",
    "emoji 🙂",
    "\u2028line separator\u2029",
    "\ufeffbom",
    '"""triple"""',
    "'''triple'''",
    "trailing\\",
]


def _document():
    table = {key: value for key, value in zip(HOSTILE, reversed(HOSTILE), strict=True)}
    return {
        "title": "top-level \x01 string",
        "n": -(2**63),
        "big": 2**63 - 1,
        "x": -0.0,
        "tiny": 5e-324,
        "huge": 1.7976931348623157e308,
        "flags": [True, False],
        "strings": list(HOSTILE),
        "nested": [[1, 2], ["a", "b"], []],
        "empty": {},
        "table": table,
        "deep": {"a b": {"c.d": {"": "empty key"}}},
        "load": [{"steps": 2, "arc": {"center": [0.0, 1.0]}}, {k: k for k in HOSTILE}],
    }


def test_documents_with_hostile_keys_and_strings_read_back_equal():
    doc = _document()
    assert tomllib.loads(dumps(doc)) == doc


@pytest.mark.parametrize("key", HOSTILE)
def test_each_hostile_string_as_a_key_and_a_value(key):
    doc = {key: {key: key, "list": [key, {key: key}]}}
    assert tomllib.loads(dumps(doc)) == doc
    assert tomllib.loads(f"t = {inline_table(doc)}")["t"] == doc


def test_non_finite_floats_read_back():
    back = tomllib.loads(dumps({"a": math.inf, "b": -math.inf, "c": math.nan}))
    assert back["a"] == math.inf and back["b"] == -math.inf and math.isnan(back["c"])


def test_an_inline_table_is_one_line_that_reads_back():
    doc = _document()
    text = inline_table(doc)
    assert "\n" not in text and tomllib.loads(f"t = {text}")["t"] == doc


def test_a_scene_with_hostile_names_round_trips_through_its_file(tmp_path):
    """Boundary names and a mesh path with quotes, backslashes and control characters:
    the saved scene file reads back to the same scene."""
    from pathlib import Path

    mesh = Path(__file__).resolve().parent.parent / "meshes" / "half_cylinder_2d.msh"
    odd = tmp_path / 'we"ird\\ dir\ttab'
    odd.mkdir()
    (odd / "m.msh").write_bytes(mesh.read_bytes())
    d = {
        "mesh": {"file": str(odd / "m.msh"), "contact": "contact", "loaded": "loaded"},
        "load": [{"steps": 1, "displacement": [0.0, -0.001]}],
    }
    scene = scene_from_dict(d)
    table = scene_to_dict(scene)
    assert tomllib.loads(dumps(table)) == table
    assert scene_from_dict(tomllib.loads(dumps(table))) == scene
    assert scene_from_dict(tomllib.loads(dumps(DEFAULT_SCENE))) == scene_from_dict(DEFAULT_SCENE)
