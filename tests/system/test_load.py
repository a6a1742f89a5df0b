"""Parsing: YAML and TOML keep line:col of every value; limits end in diagnostics."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sugarcoat.system.load import (
    MAX_FILE_BYTES,
    UnreadableFileError,
    load_document,
    parse_text,
)
from sugarcoat.system.tomlpos import Loc, scan_toml


def test_yaml_positions_of_values_and_keys() -> None:
    text = 'a:\n  b: [1, "two"]\n  c: {d: x}\n'
    doc, diags = parse_text(text, "f.yaml")
    assert diags == [] and doc is not None
    assert doc.data == {"a": {"b": [1, "two"], "c": {"d": "x"}}}
    assert doc.loc(("a", "b")) == Loc(2, 6)
    assert doc.loc(("a", "b", 1)) == Loc(2, 10, '"')
    assert doc.loc(("a", "c", "d")) == Loc(3, 10)
    assert doc.key_loc(("a", "c")) == Loc(3, 3)
    assert doc.loc(("a", "c", "missing", 3)) == Loc(3, 6)  # nearest ancestor


def test_yaml_keys_stay_strings_and_norway_is_not_false() -> None:
    doc, _ = parse_text("on: 1\nno: 2\n3: x\n", "f.yaml")
    assert doc is not None and doc.data == {"on": 1, "no": 2, "3": "x"}


def test_yaml_merge_keys_and_anchors() -> None:
    doc, diags = parse_text("base: &b {x: 1, y: 2}\nm: {<<: *b, y: 3}\n", "f.yaml")
    assert diags == [] and doc is not None
    assert doc.data["m"] == {"x": 1, "y": 3}


def test_yaml_duplicate_key_is_reported_at_the_second_key() -> None:
    doc, diags = parse_text("a: 1\nb: 2\na: 3\n", "f.yaml")
    assert [(d.line, d.col, d.path) for d in diags] == [(3, 1, "a")]
    assert "duplicate key 'a'" in diags[0].message and "line 1" in diags[0].hint


@pytest.mark.parametrize("text", [
    "a: !!python/object/apply:os.system [ls]\n",
    "a: !!python/name:os.system\n",
    "a: !!binary aGVsbG8=\n",
    "a: !custom x\n",
    "a: !!set {x, y}\n",
])
def test_yaml_unsafe_and_unknown_tags_are_errors(text: str) -> None:
    _doc, diags = parse_text(text, "f.yaml")
    assert any("unsupported YAML tag" in d.message for d in diags)


def test_yaml_alias_bomb_is_stopped() -> None:
    rows = ["l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    rows += [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]" for i in range(1, 9)]
    doc, diags = parse_text("\n".join(rows) + "\n", "bomb.yaml")
    assert doc is None and "alias bomb" in diags[0].message


def test_yaml_recursive_alias_and_deep_nesting_do_not_crash() -> None:
    _doc, diags = parse_text("a: &a [*a]\n", "f.yaml")
    assert diags and diags[0].line >= 1
    deep = "[" * 5000 + "]" * 5000
    doc, diags = parse_text(f"a: {deep}\n", "f.yaml")
    assert doc is None and diags
    doc, diags = parse_text("a = " + "[" * 5000 + "]" * 5000 + "\n", "f.toml", "toml")
    assert doc is None and diags


def test_yaml_syntax_error_has_position() -> None:
    doc, diags = parse_text("a: [1, 2\nb: 3\n", "f.yaml")
    assert doc is None and diags[0].line == 2 and "invalid YAML" in diags[0].message


def test_nul_byte_and_size_cap(tmp_path: Path) -> None:
    doc, diags = parse_text("a: 1\nb: \x00\n", "f.yaml")
    assert doc is None and (diags[0].line, diags[0].col) == (2, 1)
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)
    doc, diags = load_document(big)
    assert doc is None and "too large" in diags[0].message


def test_non_utf8_is_a_diagnostic_at_1_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"version: 1\nname: \xff\xfe\n")
    doc, diags = load_document(bad)
    assert doc is None and (diags[0].line, diags[0].col) == (1, 1)
    assert "UTF-8" in diags[0].message


def test_unreadable_files_raise(tmp_path: Path) -> None:
    with pytest.raises(UnreadableFileError, match="no such file"):
        load_document(tmp_path / "missing.yaml")
    with pytest.raises(UnreadableFileError, match="directory"):
        load_document(tmp_path)
    locked = tmp_path / "locked.yaml"
    locked.write_text("a: 1\n")
    locked.chmod(0)
    try:
        if os.access(locked, os.R_OK):  # running as root: permissions do not apply
            pytest.skip("root can read any file")
        with pytest.raises(UnreadableFileError, match="permission"):
            load_document(locked)
    finally:
        locked.chmod(0o600)


TOML = '''\
version = 1  # comment
"quoted key" = 'lit'
[topics.battery]
name = "/b"
qos = { depth = 3, "x" = [1, { y = 2 }] }
[components.a]
config.speed = 0.5
config . turn = 1.0
[[events.e.do]]
action = "log"
msg = """multi
line"""
[[events.e.do]]
action = "x"
[events.e.do.args]
k = [
  1,  # one
  "two",
]
[[events.f.do]]
action = "y"
'''


def test_toml_scanner_positions() -> None:
    locs, keys, dups = scan_toml(TOML)
    assert dups == []
    assert locs[("version",)] == Loc(1, 11)
    assert locs[("quoted key",)] == Loc(2, 16, "'")
    assert keys[("quoted key",)] == Loc(2, 1)
    assert locs[("topics", "battery", "name")] == Loc(4, 8, '"')
    assert locs[("topics", "battery", "qos", "depth")] == Loc(5, 17)
    assert locs[("topics", "battery", "qos", "x", 1, "y")] == Loc(5, 36)
    assert locs[("components", "a", "config", "speed")] == Loc(7, 16)
    assert locs[("components", "a", "config", "turn")] == Loc(8, 17)
    assert keys[("components", "a", "config", "turn")] == Loc(8, 10)
    assert locs[("events", "e", "do", 0, "msg")] == Loc(11, 7)
    assert locs[("events", "e", "do", 1, "action")] == Loc(14, 10, '"')
    assert locs[("events", "e", "do", 1, "args", "k", 1)] == Loc(18, 3, '"')
    assert locs[("events", "f", "do", 0, "action")] == Loc(21, 10, '"')


def test_toml_document_matches_tomllib_and_reports_duplicates() -> None:
    doc, diags = parse_text(TOML, "f.toml", "toml")
    assert diags == [] and doc is not None
    assert doc.data["events"]["e"]["do"][1]["args"]["k"] == [1, "two"]
    doc, diags = parse_text('a = 1\nb = 2\na = 3\n', "f.toml", "toml")
    assert doc is None and (diags[0].line, diags[0].col, diags[0].path) == (3, 1, "a")
    doc, diags = parse_text('a = {b = 1, b = 2}\n', "f.toml", "toml")
    assert doc is None and diags[0].line == 1 and "b" in diags[0].message


def test_toml_scanner_never_raises_on_garbage() -> None:
    for text in ['[a', 'a = "unterminated', '= 1', '[[', 'a = [1, 2', 'x = {a = ', '"\\']:
        scan_toml(text)


def test_toml_scanner_crlf_spaced_headers_and_quoted_dotted_keys() -> None:
    text = 'a = 1\r\n[ x . "y.z" ]\r\nk = "v"\r\n[[ arr ]]\r\nq = [ 1 ,\r\n 2 ]\r\n'
    locs, keys, dups = scan_toml(text)
    assert dups == []
    assert locs[("x", "y.z", "k")] == Loc(3, 5, '"')
    assert locs[("arr", 0, "q", 1)] == Loc(6, 2)
    doc, diags = parse_text(text, "f.toml", "toml")
    assert diags == [] and doc is not None and doc.data["x"]["y.z"] == {"k": "v"}
