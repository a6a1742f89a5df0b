"""Seeded generator of invalid system files, YAML and TOML.

Every case is invalid by construction (the mutation always breaks a rule of the format),
so the suite can assert that each one is rejected: exit status 1 (2 where the file cannot be
read), a ``FILE:LINE:COL`` error, no traceback.

The categories follow issue 7: syntax errors, wrong types, unknown keys, dangling
references, bad conditions, deep nesting, huge files, binary junk, YAML alias bombs,
duplicate keys, non-UTF-8.
"""

from __future__ import annotations

import copy
import random
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w
import yaml

__all__ = ["Case", "generate_cases", "BASE_SYSTEM"]

#: A small valid system used as the seed of the structured mutations (demo components).
BASE_SYSTEM: dict[str, Any] = {
    "version": 1,
    "name": "mutant",
    "launch": {"mode": "threads", "activation_timeout": 5.0},
    "topics": {
        "battery": {"name": "/battery_level", "type": "Float32"},
        "cmd_vel": {"name": "/cmd_vel", "type": "Twist", "qos": {"depth": 5}},
        "alerts": {"name": "/alerts", "type": "String"},
        "odom": {"name": "/odom", "type": "Odometry"},
    },
    "components": {
        "battery": {
            "type": "demo.battery",
            "outputs": ["battery"],
            "config": {"loop_rate": 10.0, "drain_per_second": 1.5},
        },
        "driver": {
            "type": "demo.driver",
            "inputs": ["battery"],
            "outputs": ["cmd_vel"],
            "depends_on": ["battery"],
            "config": {"speed": 0.3},
            "fallbacks": {"on_component_fail": {"do": ["restart"], "max_retries": 2}},
        },
        "odometry": {
            "type": "demo.odometry",
            "inputs": ["cmd_vel"],
            "outputs": ["odom"],
        },
    },
    "events": {
        "low_battery": {
            "when": "battery.data < 20.0",
            "on_change": True,
            "do": [
                "driver.halt",
                {"action": "publish_message", "topic": "alerts", "msg": {"data": "low"}},
            ],
        },
        "far": {
            "when": "odom.pose.pose.position.x > 2.0",
            "do": [{"action": "log", "msg": "far"}],
        },
    },
}


@dataclass(frozen=True)
class Case:
    """One invalid file: its name, bytes, suffix and the category it tests."""

    name: str
    category: str
    suffix: str
    data: bytes


_YAML_KEY = re.compile(r"^\s*[A-Za-z_][\w]*:( |$)")
_TOML_KEY = re.compile(r"^\s*[A-Za-z_][\w-]*\s*=")

Mutation = Callable[[dict[str, Any], random.Random], None]


def _pick_mapping(doc: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """A random mapping node of the document (where an unknown key is always an error)."""
    maps: list[dict[str, Any]] = [doc, doc["launch"]]
    maps += list(doc["topics"].values()) + list(doc["components"].values())
    maps += list(doc["events"].values())
    maps += [t["qos"] for t in doc["topics"].values() if "qos" in t]
    return rng.choice(maps)


def unknown_key(doc: dict[str, Any], rng: random.Random) -> None:
    target = _pick_mapping(doc, rng)
    key = rng.choice(["tpye", "inptus", "extra", "onchange", "mode_", "nmae", "x_y"])
    target[key + str(rng.randrange(100))] = rng.choice([1, "x", True, [1], {"a": 1}])


def wrong_type(doc: dict[str, Any], rng: random.Random) -> None:
    choices: list[tuple[dict[str, Any], str, Any]] = [
        (doc, "version", rng.choice(["one", 2, 1.5, [1], None])),
        (doc, "name", rng.choice([3, "has space", "1abc", "", ["x"]])),
        (doc["launch"], "mode", rng.choice(["thread", 1, "fork", None])),
        (doc["launch"], "activation_timeout", rng.choice(["ten", [1], {"a": 1}, True])),
        (doc["topics"]["battery"], "type", rng.choice(["Float33", 7, "std_msgs/msg/Nope"])),
        (doc["topics"]["battery"], "name", rng.choice(["no spaces", 5, "/bad//name", ""])),
        (doc["topics"]["cmd_vel"]["qos"], "depth", rng.choice([-1, "deep", 1.5, [3]])),
        (doc["components"]["driver"], "inputs", rng.choice(["battery", 3, {"a": 1}])),
        (doc["components"]["driver"]["config"], "speed", rng.choice(["fast", 9.0, -1.0, [1]])),
        (doc["components"]["battery"]["config"], "loop_rate", rng.choice(["x", True, None])),
        (doc["events"]["low_battery"], "on_change", rng.choice(["yes", 1, [True]])),
        (doc["events"]["low_battery"], "do", rng.choice([3, True, {"action": 5}])),
    ]
    target, key, value = rng.choice(choices)
    target[key] = value


def dangling_reference(doc: dict[str, Any], rng: random.Random) -> None:
    ghost = rng.choice(["batery", "planner", "ghost", "cmdvel", "odom2"]) + str(rng.randrange(9))
    kind = rng.randrange(6)
    comps = doc["components"]
    if kind == 0:
        comps["driver"]["inputs"] = [ghost]
    elif kind == 1:
        comps["odometry"]["outputs"] = [ghost]
    elif kind == 2:
        comps["driver"]["depends_on"] = [ghost]
    elif kind == 3:
        doc["events"]["low_battery"]["do"] = [f"{ghost}.halt"]
    elif kind == 4:
        doc["events"]["low_battery"]["do"] = [f"driver.{ghost}"]
    else:
        comps["driver"]["type"] = f"demo.{ghost}"


def bad_condition(doc: dict[str, Any], rng: random.Random) -> None:
    bad = rng.choice(
        [
            "battery.data <",
            "battery.data << 3",
            "battery.dta < 20",
            "ghost.data < 1",
            "battery.data < 'low'",
            "(battery.data < 20",
            "battery.data < 20)",
            "battery.data and and alerts",
            "__import__('os').system('true')",
            "battery.data in 3",
            "odom.pose.pose.position.q > 1",
            "odom.pose[0] > 1",
            "battery.data < 20 or",
            "not",
            "",
            "battery.data = 20",
            "alerts.data > 3",
            "battery.data < 1e",
            "lambda: True",
        ]
    )
    doc["events"][rng.choice(["low_battery", "far"])]["when"] = bad


def depends_cycle(doc: dict[str, Any], rng: random.Random) -> None:
    names = list(doc["components"])
    rng.shuffle(names)
    length = rng.randrange(1, len(names) + 1)
    cycle = names[:length]
    for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True):
        doc["components"][a]["depends_on"] = [b]


def missing_required(doc: dict[str, Any], rng: random.Random) -> None:
    target = rng.choice(
        [
            (doc, "version"),
            (doc, "name"),
            (doc, "components"),
            (doc["topics"]["battery"], "type"),
            (doc["topics"]["alerts"], "name"),
            (doc["components"]["odometry"], "type"),
            (doc["events"]["far"], "when"),
            (doc["events"]["far"], "do"),
        ]
    )
    del target[0][target[1]]


STRUCTURED: dict[str, Mutation] = {
    "unknown-key": unknown_key,
    "wrong-type": wrong_type,
    "dangling-reference": dangling_reference,
    "bad-condition": bad_condition,
    "depends-cycle": depends_cycle,
    "missing-required": missing_required,
}


def _dump(doc: dict[str, Any], suffix: str) -> bytes:
    if suffix == ".toml":
        return tomli_w.dumps(_toml_safe(doc)).encode()
    return yaml.safe_dump(doc, sort_keys=False).encode()


def _toml_safe(value: Any) -> Any:
    """TOML has no null: mutations that wrote None write an empty inline table instead."""
    if value is None:
        return {}
    if isinstance(value, dict):
        return {k: _toml_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_toml_safe(v) for v in value]
    return value


def _syntax_cases(rng: random.Random, n: int) -> Iterator[Case]:
    base_yaml = yaml.safe_dump(BASE_SYSTEM, sort_keys=False)
    base_toml = tomli_w.dumps(BASE_SYSTEM)
    yaml_breakers = ["{", "[", ": :", '"', "\t- x", "key: [1, 2", "- - : -",
                     "!!python/name:os.system"]
    toml_breakers = ["[", "= 3", '"unterminated', "[[", "a = [1, 2", "x = 1\nx = 2", "==", "[a.]"]
    for i in range(n):
        if i % 2 == 0:
            lines = base_yaml.splitlines()
            pos = rng.randrange(len(lines))
            lines.insert(pos, rng.choice(yaml_breakers))
            yield Case(f"syntax-{i}", "syntax", ".yaml", "\n".join(lines).encode())
        else:
            lines = base_toml.splitlines()
            pos = rng.randrange(len(lines))
            lines.insert(pos, rng.choice(toml_breakers))
            yield Case(f"syntax-{i}", "syntax", ".toml", "\n".join(lines).encode())


def _duplicate_key_cases(rng: random.Random, n: int) -> Iterator[Case]:
    base_yaml = yaml.safe_dump(BASE_SYSTEM, sort_keys=False).splitlines()
    base_toml = tomli_w.dumps(BASE_SYSTEM).splitlines()
    for i in range(n):
        lines = base_yaml if i % 2 == 0 else base_toml
        suffix = ".yaml" if i % 2 == 0 else ".toml"
        key_line = _YAML_KEY if suffix == ".yaml" else _TOML_KEY
        candidates = [j for j, line in enumerate(lines) if key_line.match(line)]
        j = rng.choice(candidates)
        out = lines[: j + 1] + [lines[j]] + lines[j + 1 :]
        yield Case(f"duplicate-{i}", "duplicate-key", suffix, "\n".join(out).encode())


def _special_cases() -> Iterator[Case]:
    depth = 5000
    yield Case("deep-list", "deep-nesting", ".yaml", ("x: " + "[" * depth + "]" * depth).encode())
    yield Case("deep-map", "deep-nesting", ".yaml", ("a: {" * depth + "}" * depth).encode())
    yield Case("deep-toml", "deep-nesting", ".toml", ("x = " + "[" * depth + "]" * depth).encode())
    bomb = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for k in range(1, 10):
        prev = f"*a{k - 1}"
        bomb.append(f"a{k}: &a{k} [{', '.join([prev] * 10)}]")
    yield Case("alias-bomb", "alias-bomb", ".yaml", "\n".join(bomb).encode())
    bomb2 = "version: 1\nname: bomb\ncomponents: &c {x: {type: demo.battery}}\n"
    bomb2 += "".join(f"k{i}: &k{i} [*c, *c, *c, *c, *c, *c, *c, *c]\n" for i in range(3))
    yield Case("alias-in-system", "alias-bomb", ".yaml", bomb2.encode())
    huge = (yaml.safe_dump(BASE_SYSTEM, sort_keys=False) + "padding: |\n"
            + ("  " + "x" * 200 + "\n") * 60000)
    yield Case("huge", "huge", ".yaml", huge.encode())
    many = copy.deepcopy(BASE_SYSTEM)
    for i in range(3000):
        many["topics"][f"t{i}"] = {"name": f"/t{i}", "type": "Float32", "bogus": i}
    yield Case("many-errors", "huge", ".yaml", _dump(many, ".yaml"))
    rng = random.Random(7)
    for i in range(10):
        junk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 4096)))
        yield Case(f"junk-{i}", "binary-junk", rng.choice([".yaml", ".toml"]), junk)
    latin = yaml.safe_dump(BASE_SYSTEM, sort_keys=False).replace("mutant", "mütant")
    yield Case("latin1-yaml", "non-utf8", ".yaml", latin.encode("latin-1"))
    yield Case("latin1-toml", "non-utf8", ".toml", tomli_w.dumps(BASE_SYSTEM).replace(
        "mutant", "mütant").encode("latin-1"))
    yield Case("utf16", "non-utf8", ".yaml", yaml.safe_dump(BASE_SYSTEM).encode("utf-16"))
    yield Case("empty", "syntax", ".yaml", b"")
    yield Case("scalar", "wrong-type", ".yaml", b"just a string\n")
    yield Case("list-root", "wrong-type", ".yaml", b"- version: 1\n")
    yield Case("python-tag", "syntax", ".yaml",
               b"version: !!python/object/apply:os.system [true]\n")
    yield Case("nul-bytes", "binary-junk", ".yaml", b"version: 1\x00\x00\nname: x\n")


def generate_cases(seed: int = 20261213, per_category: int = 60) -> list[Case]:
    """All invalid cases: ``per_category`` of each structured mutation in YAML and TOML,
    plus syntax, duplicate-key and the special (deep, bomb, huge, junk, encoding) cases."""
    rng = random.Random(seed)
    cases: list[Case] = []
    for category, mutate in STRUCTURED.items():
        for i in range(per_category):
            doc = copy.deepcopy(BASE_SYSTEM)
            mutate(doc, rng)
            suffix = ".yaml" if i % 2 == 0 else ".toml"
            cases.append(Case(f"{category}-{i}", category, suffix, _dump(doc, suffix)))
    cases += list(_syntax_cases(rng, per_category * 2))
    cases += list(_duplicate_key_cases(rng, per_category))
    cases += list(_special_cases())
    return cases


def write_cases(directory: Path, cases: list[Case]) -> list[Path]:
    """Write each case to ``directory`` and return the paths."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for case in cases:
        path = directory / f"{case.name}{case.suffix}"
        path.write_bytes(case.data)
        paths.append(path)
    return paths
