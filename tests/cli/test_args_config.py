"""``NAME:=VALUE`` on the command line, ``--show-args``, and ``sugar config``."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
import yaml
from sugarcoat.cli.app import app
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "systems" / "two_batteries.yaml"
runner = CliRunner()


@pytest.mark.parametrize("verb", [["validate"], ["graph"], ["run", "--dry-run"],
                                  ["config"]])
def test_arguments_reach_every_verb(verb: list[str]) -> None:
    result = runner.invoke(app, [*verb, str(EXAMPLE), "rear_start:=40", "threshold:=30"])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize("verb", [["validate"], ["graph"], ["run", "--dry-run"],
                                  ["config"]])
@pytest.mark.parametrize(("item", "message", "hint"), [
    ("rear_strat:=40", "unknown argument 'rear_strat'", "did you mean 'rear_start'?"),
    ("threshold:=low", "argument 'threshold' is float: expected a finite number, got 'low'",
     None),
    ("threshold:=nan", "expected a finite number", None),
    ("threshold=3", "'threshold=3' is not NAME:=VALUE", None),
])
def test_a_wrong_argument_is_a_usage_error(verb: list[str], item: str, message: str,
                                           hint: str | None) -> None:
    argv = [*verb, str(EXAMPLE), item]
    if "=" in item and ":=" not in item:
        argv = [*verb, str(EXAMPLE), "x:=1", item] if verb == ["validate"] else argv
    result = runner.invoke(app, argv)
    if verb == ["validate"] and ":=" not in item:
        # validate takes many files: 'threshold=3' is a (missing) file name
        assert result.exit_code == 2
        return
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    if hint:
        assert f"hint: {hint}" in result.stderr
    assert "Traceback" not in result.output


def test_choices_and_bool_arguments(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("version: 1\nname: s\nargs:\n  mode: {choices: [eco, sport]}\n"
                    "  fast: {type: bool, default: false}\n"
                    "components: {b: {type: demo.battery}}\n")
    bad = runner.invoke(app, ["validate", str(path), "mode:=race"])
    assert bad.exit_code == 2
    assert "argument 'mode' is race, not one of: eco, sport" in bad.stderr
    bad = runner.invoke(app, ["validate", str(path), "mode:=eco", "fast:=yes"])
    assert bad.exit_code == 2 and "expected true or false, got 'yes'" in bad.stderr
    missing = runner.invoke(app, ["validate", str(path)])
    assert missing.exit_code == 1
    assert f"{path}:4:3: error: required argument 'mode' not given @ args.mode" in \
        missing.stderr + missing.stdout
    ok = runner.invoke(app, ["validate", str(path), "mode:=sport", "fast:=true"])
    assert ok.exit_code == 0, ok.output


@pytest.mark.parametrize("verb", ["validate", "run"])
def test_show_args_lists_type_default_description(verb: str) -> None:
    result = runner.invoke(app, [verb, str(EXAMPLE), "--show-args"])
    assert result.exit_code == 0, result.output
    for text in ("front_start", "float", "90.0", "initial charge of the front pack (%)",
                 "threshold", "25.0"):
        assert text in result.stdout


def test_show_args_marks_required_and_choices(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text('version = 1\nname = "s"\n[args.mode]\nchoices = ["eco", "sport"]\n'
                    'description = "[bold]not markup[/bold]"\n'
                    '[components.b]\ntype = "demo.battery"\n')
    result = runner.invoke(app, ["run", str(path), "--show-args"])
    assert result.exit_code == 0, result.output
    assert "(required)" in result.stdout and "(one of: eco, sport)" in result.stdout
    assert "[bold]not markup[/bold]" in result.stdout


@pytest.mark.parametrize("fmt", ["yaml", "toml", "json"])
def test_config_prints_a_valid_expanded_system(fmt: str, tmp_path: Path) -> None:
    result = runner.invoke(app, ["config", str(EXAMPLE), "rear_start:=40", "--format", fmt])
    assert result.exit_code == 0, result.output
    text = result.stdout
    data = {"yaml": yaml.safe_load, "toml": tomllib.loads, "json": json.loads}[fmt](text)
    assert "args" not in data and "include" not in data
    assert data["topics"]["rear_level"]["name"] == "/rear/battery_level"
    assert data["topics"]["front_level"]["name"] == "/front/battery_level"
    assert data["components"]["rear_battery"]["config"]["initial_level"] == 40.0
    assert data["events"]["rear_low"]["when"] == \
        "rear_level.data < 25.0 and front_level.data > 25.0"
    out = tmp_path / f"expanded.{fmt}"
    out.write_text(text)
    again = runner.invoke(app, ["validate", str(out)])
    assert again.exit_code == 0, again.output
    same = runner.invoke(app, ["config", str(out), "--format", fmt])
    assert same.stdout == text


def test_config_of_an_invalid_file_prints_its_errors_and_exits_1(tmp_path: Path) -> None:
    (tmp_path / "part.yaml").write_text("version: 1\ncomponents: {b: {type: demo.batery}}\n")
    main = tmp_path / "main.yaml"
    main.write_text("version: 1\nname: m\ninclude: [{file: part.yaml, namespace: p}]\n")
    result = runner.invoke(app, ["config", str(main)])
    assert result.exit_code == 1
    assert f"{tmp_path / 'part.yaml'}:2:24: error: unknown component type 'demo.batery'" in \
        result.stderr
    assert result.stdout == ""


def test_config_of_a_missing_file_exits_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["config", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2
