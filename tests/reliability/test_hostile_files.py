"""Hostile system and config files: nothing hangs, nothing eats the machine, nothing runs.

Each case runs the real ``sugar`` in a subprocess through :func:`run_bounded`, which
measures the time and the peak RSS of that process and kills it at a deadline; the test
asserts the bounds (issue 11: every accepted-size input validates in <= 5 s and <= 1 GB,
or is refused early with a located error). The 5 s held on the machine of issue 11; CPU
time is the machine's, so an accepted input may also take up to :data:`PARSE_RATIO` times
what its format's own parser alone takes for it on this machine, in the same test.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.reliability.bounded import SUGAR, run_bounded

TIME_S = 5.0
RSS_MB = 1024.0
#: an accepted-size input may cost this many times what parsing it alone costs (the
#: format's own parser in a bare interpreter, measured in the same test), plus
#: :data:`START_S`: on a machine where the stdlib's tomllib alone takes 4.3 s of CPU for
#: the 40,000-table file (2026-12-22; 3.4 s for the whole validate on 2026-12-15) no
#: implementation meets 5 s. Ours: 1.6-2.8x (the position scan before tomllib; the YAML
#: event count before composition); a super-linear cost would show as far more.
PARSE_RATIO = 3.0
#: CPU s of starting `sugar` and importing the validator, beyond a bare interpreter
START_S = 1.0
_PARSE = ("import sys, tomllib, yaml\n"
          "text = open(sys.argv[1], encoding='utf-8').read()\n"
          "if sys.argv[1].endswith('.toml'):\n    tomllib.loads(text)\n"
          "else:\n    yaml.load(text, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))\n")
#: CPU s of a refusal (`sugar` starts in ~0.4 s; importing a component class ~0.7 s)
REFUSE_S = 5.0
HEAD = "version: 1\nname: t\n"
COMPONENTS = "components:\n  b: {type: demo.battery}\n"


def _located(path: Path, text: str) -> bool:
    return re.search(rf"^{re.escape(str(path))}:\d+:\d+: error: ", text, re.MULTILINE) is not None


def _budget(path: Path) -> float:
    """CPU s an accepted input may take: :data:`TIME_S`, or :data:`PARSE_RATIO` times its
    bare parse on this machine plus :data:`START_S` when that is more."""
    raw = run_bounded([sys.executable, "-c", _PARSE, str(path)], timeout=120)
    assert raw.returncode == 0, raw.stderr[-2000:]
    return max(TIME_S, PARSE_RATIO * raw.cpu_seconds + START_S)


def _validate(path: Path | str, **kw: object):
    return run_bounded([SUGAR, "validate", str(path)], timeout=60, **kw)  # type: ignore[arg-type]


# ----------------------------------------------------------------- special files (item 6)


def test_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "system.yaml"
    os.mkfifo(fifo)
    run = _validate(fifo)
    run.check(REFUSE_S, RSS_MB)
    assert run.returncode == 2
    assert "FIFO or pipe, not a regular file" in run.stderr


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_devices_are_refused_before_reading(device: str) -> None:
    run = _validate(device)
    run.check(REFUSE_S, 300)
    assert run.returncode == 2
    assert "character device, not a regular file" in run.stderr


def test_a_pipe_of_zeros_on_stdin_is_refused() -> None:
    """``cat /dev/zero | sugar validate /dev/stdin``, without a shell."""
    run = _validate("/dev/stdin", stdin=subprocess.PIPE, feed=b"\0" * 65536)
    run.check(REFUSE_S, 300)
    assert run.returncode == 2
    assert "/dev/stdin is a FIFO or pipe" in run.stderr


def test_a_sparse_file_over_the_limit_is_refused_unread(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    with open(big, "wb") as fh:
        fh.truncate(1024**3)  # 1 GB, sparse
    run = _validate(big)
    run.check(REFUSE_S, 300)
    assert run.returncode == 1
    assert _located(big, run.stdout + run.stderr)
    assert "file too large" in run.stdout


def test_an_empty_path_says_so() -> None:
    run = _validate("")
    run.check(REFUSE_S, 300)
    assert run.returncode == 2
    assert "no system file given" in run.stderr
    assert "is a directory" not in run.stderr


# ----------------------------------------------------------------- sizes (item 6)


def _deep_dotted_toml(tmp_path: Path) -> Path:
    """80 KB of one deep dotted key (was 29 s and 6.3 GB: quadratic position scan)."""
    keys = ".".join(f"k{i}" for i in range(14_000))
    path = tmp_path / "deep.toml"
    path.write_text(f'version = 1\nname = "t"\n{keys} = 1\n', encoding="utf-8")
    return path


def _deep_headers_toml(tmp_path: Path) -> Path:
    path = tmp_path / "headers.toml"
    lines = ['version = 1', 'name = "t"']
    for i in range(400):
        lines.append("[" + ".".join(f"t{i}k{j}" for j in range(30)) + "]\nx = 1")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _yaml_list_15mb(tmp_path: Path) -> Path:
    """A 15 MB YAML list (was 18 s and 2.4 GB: the node limit was checked after
    composing)."""
    path = tmp_path / "list.yaml"
    path.write_text(HEAD + "x: [" + ",".join(["1"] * 7_500_000) + "]\n", encoding="utf-8")
    return path


def _toml_tables_15mb(tmp_path: Path) -> Path:
    """400,000 tables (a value count limit for TOML too, checked by the position scanner
    before tomllib builds anything)."""
    path = tmp_path / "tables15.toml"
    rows = "".join(f"[x.t{i}.a.b.c.d.e.f.g.h]\nv = {i}\n" for i in range(400_000))
    path.write_text('version = 1\nname = "t"\n' + rows, encoding="utf-8")
    return path


@pytest.mark.parametrize("make", [_deep_dotted_toml, _yaml_list_15mb, _toml_tables_15mb],
                         ids=["toml-deep-dotted-80kb", "yaml-list-15mb", "toml-tables-15mb"])
def test_hostile_sizes_are_refused_early_and_located(tmp_path: Path, make) -> None:
    path = make(tmp_path)
    run = _validate(path)
    assert run.returncode == 1
    assert _located(path, run.stdout), run.stdout[-2000:]
    run.check(_refusal_budget(path, run.stdout), RSS_MB)


def _refusal_budget(path: Path, stdout: str) -> float:
    """CPU s a refusal may take: :data:`TIME_S`, or for TOML (refused by the position
    scanner once it has counted the limit) :func:`_budget` of the lines it read before the
    located error, when that is more."""
    found = re.search(rf"^{re.escape(str(path))}:(\d+):\d+: error: ", stdout, re.MULTILINE)
    if path.suffix != ".toml" or found is None:
        return TIME_S
    with path.open(encoding="utf-8") as src:
        read = [line for _, line in zip(range(int(found.group(1)) - 1), src, strict=False)]
    prefix = path.with_name(f"{path.stem}-read.toml")
    prefix.write_text("".join(read), encoding="utf-8")
    return _budget(prefix)


def _yaml_many_nodes(tmp_path: Path) -> Path:
    path = tmp_path / "nodes.yaml"
    path.write_text(HEAD + COMPONENTS + "x: [" + ",".join(["1"] * 490_000) + "]\n",
                    encoding="utf-8")
    return path


def _yaml_long_strings(tmp_path: Path) -> Path:
    path = tmp_path / "strings.yaml"
    body = "".join(f"  k{i}: '{'a' * 150_000}'\n" for i in range(100))
    path.write_text(HEAD + COMPONENTS + "x:\n" + body, encoding="utf-8")
    return path


def _toml_big_array(tmp_path: Path) -> Path:
    path = tmp_path / "array.toml"
    path.write_text('version = 1\nname = "t"\nx = [' + ",".join(["1"] * 480_000) + "]\n"
                    '[components.b]\ntype = "demo.battery"\n', encoding="utf-8")
    return path


def _toml_many_tables(tmp_path: Path) -> Path:
    path = tmp_path / "tables.toml"
    rows = "".join(f"[x.t{i}.a.b.c.d.e.f.g.h]\nv = {i}\n" for i in range(40_000))
    path.write_text('version = 1\nname = "t"\n' + rows + '[components.b]\ntype = "demo.battery"\n',
                    encoding="utf-8")
    return path


def _toml_deep_but_allowed(tmp_path: Path) -> Path:
    keys = ".".join(f"k{i}" for i in range(60))
    path = tmp_path / "deep-ok.toml"
    path.write_text('version = 1\nname = "t"\n' + "".join(f"{keys}.v{i} = {i}\n"
                                                           for i in range(3000))
                    + '[components.b]\ntype = "demo.battery"\n', encoding="utf-8")
    return path


@pytest.mark.parametrize("make", [_yaml_many_nodes, _yaml_long_strings, _toml_big_array,
                                  _toml_many_tables, _toml_deep_but_allowed, _deep_headers_toml],
                         ids=["yaml-490k-nodes", "yaml-15mb-strings", "toml-480k-array",
                              "toml-40k-tables", "toml-60-deep-3000-keys", "toml-deep-headers"])
def test_accepted_size_inputs_validate_within_budget(tmp_path: Path, make) -> None:
    path = make(tmp_path)
    assert path.stat().st_size < 16 * 1024 * 1024
    run = _validate(path)
    run.check(_budget(path), RSS_MB)
    assert run.returncode in (0, 1)
    assert run.returncode == 0 or _located(path, run.stdout), run.stdout[-2000:]


def test_toml_huge_integer_is_located_not_internal(tmp_path: Path) -> None:
    path = tmp_path / "int.toml"
    path.write_text('version = 1\nname = "t"\n[launch]\nactivation_timeout = '
                    + "9" * 5000 + "\n", encoding="utf-8")
    run = _validate(path)
    run.check(TIME_S, RSS_MB)
    assert run.returncode == 1
    assert f"{path}:4:22: error: integer too long" in run.stdout
    assert "internal error" not in run.stderr


# ----------------------------------------------------------------- config files (items 5, 12)


def _with_config(tmp_path: Path, config: str) -> Path:
    system = tmp_path / "system.yaml"
    system.write_text(HEAD + f"components:\n  b:\n    type: demo.battery\n"
                             f"    config_file: {config}\n", encoding="utf-8")
    return system


def test_config_alias_bomb_is_refused_before_the_merge(tmp_path: Path) -> None:
    """921 bytes of aliases expanded by the ``/**``+section merge: was > 60 s, 1.9 GB."""
    rows = ["a0: &a0 {x: 1, y: 2}"]
    for i in range(1, 25):
        rows.append(f"a{i}: &a{i} {{p: *a{i - 1}, q: *a{i - 1}}}")
    bomb = "\n".join(rows)
    (tmp_path / "bomb.yaml").write_text(
        bomb + "\n/**: {loop_rate: 5.0, x: *a24}\nb: {x: *a24}\n", encoding="utf-8")
    system = _with_config(tmp_path, "bomb.yaml")
    run = _validate(system)
    run.check(TIME_S, RSS_MB)
    assert run.returncode == 1
    assert re.search(rf"{re.escape(str(system))}:6:18: error: cannot read config file: "
                     r"config file too big", run.stdout), run.stdout


def test_config_sparse_file_is_refused_unread(tmp_path: Path) -> None:
    with open(tmp_path / "big.yaml", "wb") as fh:
        fh.truncate(1024**3)
    system = _with_config(tmp_path, "big.yaml")
    run = _validate(system)
    run.check(REFUSE_S, 300)
    assert run.returncode == 1
    assert "file too large" in run.stdout and _located(system, run.stdout)


def test_config_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "cfg.yaml")
    system = _with_config(tmp_path, "cfg.yaml")
    run = _validate(system)
    run.check(REFUSE_S, 300)
    assert run.returncode == 1
    assert "not a regular file" in run.stdout and _located(system, run.stdout)


SECRET = "root:$6$Zm9vYmFyYmF6$0123456789abcdefSECRETHASH:19000:0:99999:7:::"


@pytest.mark.parametrize("content", [
    SECRET + "\ndaemon:*:19000:0:99999:7:::\n",  # a shadow file: a plain scalar
    "root: " + SECRET + "\n" + "\n".join(f"user{i}: x{i}" for i in range(5)) + "\n",  # a map
    SECRET + ": [unclosed\n",  # a parse error
])
def test_config_symlink_to_a_secret_never_prints_its_lines(tmp_path: Path,
                                                           content: str) -> None:
    secret = tmp_path / "shadow"
    secret.write_text(content, encoding="utf-8")
    (tmp_path / "cfg.yaml").symlink_to(secret)
    system = _with_config(tmp_path, "cfg.yaml")
    run = _validate(system)
    run.check(TIME_S, RSS_MB)
    assert run.returncode == 1
    assert _located(system, run.stdout)
    everything = run.stdout + run.stderr
    assert "SECRETHASH" not in everything, everything
    assert "19000" not in everything, everything


# ----------------------------------------------------------------- CLI (item 14)


def test_output_to_dev_full_is_a_clear_error() -> None:
    with open("/dev/full", "w") as full:
        run = run_bounded([SUGAR, "validate", str(Path(__file__).parents[2] / "examples"
                                                  / "systems" / "battery_patrol.yaml")],
                          timeout=60)
        proc = subprocess.run(
            [SUGAR, "validate", str(Path(__file__).parents[2] / "examples" / "systems"
                                    / "battery_patrol.yaml")],
            stdout=full, stderr=subprocess.PIPE, text=True, timeout=60, check=False)
    assert run.returncode == 0
    assert proc.returncode == 2
    assert "error: cannot write the output: No space left on device" in proc.stderr
    assert "internal error" not in proc.stderr and "Traceback" not in proc.stderr
    assert "Exception ignored" not in proc.stderr


def test_trace_into_the_system_file_is_refused(tmp_path: Path) -> None:
    system = tmp_path / "system.yaml"
    system.write_text(HEAD + COMPONENTS, encoding="utf-8")
    before = system.read_bytes()
    run = run_bounded([SUGAR, "run", str(system), "--trace", str(system), "--duration", "0"],
                      timeout=60)
    run.check(TIME_S, RSS_MB)
    assert run.returncode == 2
    assert "is the system file" in run.stderr
    assert system.read_bytes() == before


def test_names_at_the_limits_are_valid_ros_names() -> None:
    """The longest names a file may give stay valid for ROS, with everything derived."""
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_namespace import validate_namespace
    from rclpy.validate_node_name import validate_node_name

    from sugarcoat.system.checks_limits import (
        MAX_NAME_CHARS,
        MAX_NAMESPACE_CHARS,
        MAX_TOPIC_CHARS,
    )

    ns = "/" + "n" * (MAX_NAMESPACE_CHARS - 1)
    comp = "c" * MAX_NAME_CHARS
    validate_namespace(ns)
    validate_node_name(comp)
    validate_node_name("s" * MAX_NAME_CHARS + "_monitor_4194304_999")
    for suffix in ("get_available_transitions", "transition_event", "status",
                   "configure_from_file", "execute_method"):
        validate_full_topic_name(f"{ns}/{comp}/{suffix}")
    validate_full_topic_name(f"{ns}/" + "t" * MAX_TOPIC_CHARS)
