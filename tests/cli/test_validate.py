"""`sugar validate`: compiler-style diagnostics, JSON output, exit codes 0/1/2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sugarcoat.cli.app import app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "systems"
runner = CliRunner()

BAD = """\
version: 1
name: bad
components:
  driver:
    tpye: demo.driver
events:
  replan:
    when: battery.data < 20
    do: [planer.replan]
"""


def _write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


def test_valid_files_exit_0() -> None:
    result = runner.invoke(app, ["validate", str(EXAMPLES / "odometry_geofence.yaml"),
                                 str(EXAMPLES / "odometry_geofence.toml")])
    assert result.exit_code == 0, result.output
    assert "odometry_geofence.yaml: ok" in result.stdout
    assert "odometry_geofence.toml: ok" in result.stdout


def test_invalid_file_lists_every_error_with_position_path_and_hint(tmp_path: Path) -> None:
    bad = _write(tmp_path, "bad.yaml", BAD)
    result = runner.invoke(app, ["validate", str(bad)])
    assert result.exit_code == 1
    out = result.stdout
    assert f"{bad}:5:5: error: unknown key 'tpye' @ components.driver.tpye\n" \
           "  hint: did you mean 'type'?" in out
    assert f"{bad}:5:5: error: missing required key 'type' @ components.driver" in out
    assert f"{bad}:8:11: error: unknown topic 'battery' in condition @ events.replan.when" in out
    assert f"{bad}:9:10: error: unknown component 'planer' @ events.replan.do[0]" in out
    assert "Traceback" not in result.output


def test_json_format_is_a_list_of_diagnostics(tmp_path: Path) -> None:
    bad = _write(tmp_path, "bad.yaml", BAD)
    result = runner.invoke(app, ["validate", "--format", "json", str(bad)])
    assert result.exit_code == 1
    items = json.loads(result.stdout)
    assert isinstance(items, list) and len(items) == 4
    first = items[0]
    assert set(first) >= {"severity", "message", "path", "line", "col", "hint", "file"}
    assert {(d["line"], d["col"]) for d in items} == {(5, 5), (8, 11), (9, 10)}
    ok = runner.invoke(app, ["validate", "-f", "json", str(EXAMPLES / "self_healing.yaml")])
    assert ok.exit_code == 0 and json.loads(ok.stdout) == []


def test_strict_turns_warnings_into_failures() -> None:
    patrol = str(EXAMPLES / "battery_patrol.yaml")
    lenient = runner.invoke(app, ["validate", patrol])
    assert lenient.exit_code == 0 and "warning: nothing in this system reads" in lenient.stdout
    strict = runner.invoke(app, ["validate", "--strict", patrol])
    assert strict.exit_code == 1


def test_unreadable_files_exit_2(tmp_path: Path) -> None:
    missing = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert missing.exit_code == 2 and "no such file" in missing.stderr
    directory = runner.invoke(app, ["validate", str(tmp_path)])
    assert directory.exit_code == 2 and "directory" in directory.stderr
    mixed = runner.invoke(app, ["validate", str(EXAMPLES / "self_healing.yaml"),
                                str(tmp_path / "nope.yaml")])
    assert mixed.exit_code == 2


@pytest.mark.parametrize(("name", "data"), [
    ("junk.yaml", bytes(range(256)) * 4),
    ("latin1.yaml", "name: caf\xe9\n".encode("latin-1")),
    ("nul.toml", b"version = 1\x00\n"),
    ("empty.toml", b""),
    ("list.yaml", b"- 1\n- 2\n"),
    ("deep.yaml", b"a: " + b"[" * 3000 + b"]" * 3000 + b"\n"),
    ("bomb.yaml", b"a: &a [x,x,x,x,x,x,x,x,x,x]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a,*a]\n"
                  b"c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c,*c]\n"
                  b"e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d,*d]\nf: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e,*e]\n"
                  b"g: [*f,*f,*f,*f,*f,*f,*f,*f,*f,*f]\n"),
    ("tag.yaml", b"version: !!python/object/apply:os.system [id]\n"),
    ("bad.toml", b"[[a]\n"),
])
def test_garbage_exits_1_with_a_diagnostic_and_no_traceback(tmp_path: Path, name: str,
                                                           data: bytes) -> None:
    path = _write(tmp_path, name, data)
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 1, result.output
    assert f"{path}:" in result.stdout and ": error: " in result.stdout
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_bad_flags_are_usage_errors() -> None:
    assert runner.invoke(app, ["validate"]).exit_code == 2
    assert runner.invoke(app, ["validate", "--format", "xml", "x.yaml"]).exit_code == 2
    assert runner.invoke(app, ["validate", "--bogus", "x.yaml"]).exit_code == 2
    assert runner.invoke(app, ["nonsense"]).exit_code == 2


def test_main_never_prints_a_traceback(monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    import sys

    from sugarcoat.cli.app import main

    import sugarcoat.system.validate as validate_mod

    def explode(*_a: object, **_k: object) -> None:
        raise RuntimeError("boom")

    monkeypatch.setattr(validate_mod, "validate_file", explode)
    monkeypatch.setattr(sys, "argv", ["sugar", "validate", str(EXAMPLES / "self_healing.yaml")])
    with pytest.raises(SystemExit) as info:
        main()
    assert info.value.code == 1
    err = capsys.readouterr().err
    assert "internal error: RuntimeError: boom" in err and "Traceback" not in err


def test_the_console_script_runs(tmp_path: Path) -> None:
    import subprocess
    import sys

    bad = _write(tmp_path, "bad.yaml", BAD)
    sugar = Path(sys.executable).with_name("sugar")
    proc = subprocess.run([str(sugar), "validate", str(bad)], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 1
    assert f"{bad}:9:10: error: unknown component 'planer'" in proc.stdout
    assert "Traceback" not in proc.stdout + proc.stderr


@pytest.mark.parametrize("case", ["invalid-hosts-duplicate-name.yaml",
                                  "invalid-hosts-name-too-long.yaml"])
def test_duplicate_host_names_are_located_errors_exit_1(case: str) -> None:
    path = ROOT / "tests" / "system" / "cases" / case
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 1, res.output
    first = res.stdout.splitlines()[0]
    assert first.startswith(f"{path}:") and ": error: " in first and " @ hosts." in first
    assert "  hint: " in res.stdout
