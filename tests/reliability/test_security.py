"""What a system file or a topic can make the machine do (see SECURITY.md), checked.

- nothing from a system file or a topic reaches eval/exec/pickle: a static scan of the
  package (beyond tests/test_architecture.py: os.system/popen/exec*/spawn*, string
  commands, unsafe YAML loaders, ``__import__``) and an allow-list of the places that
  import a module by a name read at run time;
- YAML python tags are refused with FILE:LINE:COL by ``sugar validate`` and ``sugar run``
  and have no effect; a condition or a component type cannot smuggle code;
- live values (``${topic.field}``) are text: a message carrying code or ``${...}`` is
  interpolated verbatim, once;
- (over ROS, in test_faults.py: ExecuteMethod reaches only registered actions, and no
  process of a running system is a shell.)
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SUGAR = str(Path(sys.executable).with_name("sugar"))
SOURCES = sorted((ROOT / "sugarcoat").rglob("*.py")) + sorted((ROOT / "cli").rglob("*.py"))

#: the only modules that import a module whose name is data (each reviewed):
#: protocol/component_types — a component type ``package.module:Class`` (BaseComponent checked
#: before use); introspection/action_context — ROS interfaces ``pkg/msg|srv|action/Name``
#: (only ``<pkg>.msg``/``.srv``/``.action`` modules); the package ``__init__``s and cli/app —
#: fixed tables of their own submodules (through ``_lazy``).
DYNAMIC_IMPORT_ALLOWED = {
    "sugarcoat/_lazy.py",
    "sugarcoat/io/introspection.py", "sugarcoat/core/action_context.py",
    "sugarcoat/system/__init__.py", "sugarcoat/io/__init__.py", "sugarcoat/core/__init__.py",
    "sugarcoat/launch/__init__.py", "sugarcoat/io/supported_types.py", "cli/app.py",
    # the launcher's own recipe script / sys.path for a component process (SECURITY.md)
    "sugarcoat/launch/class_import.py",
    # component types by import path (moved from launch/description.py's resolve_class:
    # the same import of a module named by the system file or entry point, never eval)
    "sugarcoat/protocol/component_types.py",
    # the warm spare pre-imports a fixed tuple of our own and ROS modules (WARM_MODULES);
    # the component's own class is imported after go, by protocol/component_types
    "sugarcoat/launch/spare.py",
}

_OS_EXEC = {"system", "popen", "execl", "execle", "execlp", "execlpe", "execv", "execve",
            "execvp", "execvpe", "spawnl", "spawnle", "spawnlp", "spawnlpe", "spawnv",
            "spawnve", "spawnvp", "spawnvpe", "startfile"}
_SUBPROCESS = {"run", "Popen", "call", "check_call", "check_output", "getoutput",
               "getstatusoutput"}


def _dotted(node: ast.AST) -> str:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
    return ".".join(reversed(parts))


def test_static_no_code_execution_paths() -> None:
    offenders: list[str] = []
    dynamic_importers: set[str] = set()
    for path in SOURCES:
        rel = str(path.relative_to(ROOT))
        tree = ast.parse(path.read_text(), filename=rel)
        for node in ast.walk(tree):
            if not isinstance(node, ast.Call):
                continue
            name = _dotted(node.func)
            where = f"{rel}:{node.lineno}"
            if name in {"eval", "exec", "compile", "__import__", "builtins.eval",
                        "builtins.exec"}:
                offenders.append(f"{where} calls {name}")
            if name.startswith("os.") and name[3:] in _OS_EXEC:
                offenders.append(f"{where} calls {name}")
            if name.startswith("subprocess.") and name.split(".")[-1] in _SUBPROCESS:
                if name.endswith(("getoutput", "getstatusoutput")):
                    offenders.append(f"{where} {name} runs a shell")
                elif node.args and isinstance(node.args[0], ast.Constant | ast.JoinedStr):
                    offenders.append(f"{where} {name} with a command string")
            if name in {"yaml.load", "yaml.load_all", "yaml.unsafe_load", "yaml.full_load",
                        "yaml.unsafe_load_all", "yaml.full_load_all"}:
                offenders.append(f"{where} {name} (use yaml.safe_load or a SafeLoader)")
            if name in {"pickle.loads", "pickle.load", "marshal.loads", "shelve.open"}:
                offenders.append(f"{where} {name}")
            if name in {"importlib.import_module", "import_module"}:
                dynamic_importers.add(rel)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _dotted(node) in {
                    "yaml.Loader", "yaml.UnsafeLoader", "yaml.FullLoader", "yaml.CLoader",
                    "yaml.CUnsafeLoader", "yaml.CFullLoader"}:
                offenders.append(f"{rel}:{node.lineno} uses {_dotted(node)}")
    assert offenders == []
    assert dynamic_importers <= DYNAMIC_IMPORT_ALLOWED, (
        f"new dynamic imports need a security review: {dynamic_importers - DYNAMIC_IMPORT_ALLOWED}")


BASE = """version: 1
name: sec
topics:
  cmd: {{name: /sec/cmd, type: String}}
components:
  c:
    type: {type}
    inputs: [cmd]
    config: {config}
events:
  e:
    when: {when}
    do: {{action: log, msg: "x"}}
"""


def _file(tmp_path: Path, name: str, **parts: str) -> Path:
    values = {"type": "demo.flaky", "config": "{loop_rate: 1.0}", "when": "cmd"} | parts
    path = tmp_path / name
    path.write_text(BASE.format(**values))
    return path


def _cases(mark: Path) -> dict[str, dict[str, str]]:
    touch = f"['touch', '{mark}']"
    return {
        "tag_in_config": {"config": f"!!python/object/apply:subprocess.call [{touch}]"},
        "tag_as_type": {"type": f"!!python/object/apply:os.system ['touch {mark}']"},
        "name_tag": {"config": "{loop_rate: !!python/name:os.system }"},
        "new_tag": {"config": f"!!python/object/new:subprocess.Popen [{touch}]"},
        "condition_code": {"when": f"\"__import__('os').system('touch {mark}')\""},
        "condition_value_code": {
            "when": f"\"cmd.data == __import__('os').system('touch {mark}')\""},
        "type_os_system": {"type": "'os:system'"},
        "type_popen": {"type": "'subprocess:Popen'"},
        "type_eval": {"type": "'builtins:eval'"},
    }


@pytest.mark.parametrize("case", sorted(_cases(Path("/x"))))
def test_system_file_cannot_run_code(tmp_path: Path, case: str) -> None:
    mark = tmp_path / "pwned"
    path = _file(tmp_path, f"{case}.yaml", **_cases(mark)[case])
    for verb in (["validate"], ["run", "--no-live", "--duration", "1"]):
        proc = subprocess.run([SUGAR, *verb, str(path)], capture_output=True, text=True,
                              timeout=60)
        out = proc.stdout + proc.stderr
        assert proc.returncode == 1, (verb, out)
        assert f"{path}:" in out and ": error: " in out, out
        assert "Traceback" not in out
        assert not mark.exists(), f"{case}: the file made the machine run a command"


def test_yaml_python_tag_points_at_its_line(tmp_path: Path) -> None:
    mark = tmp_path / "pwned"
    path = _file(tmp_path, "tag.yaml", config=f"!!python/object/apply:os.system ['touch {mark}']")
    proc = subprocess.run([SUGAR, "validate", str(path)], capture_output=True, text=True,
                          timeout=60)
    assert f"{path}:8:" in proc.stdout + proc.stderr, proc.stdout + proc.stderr
    assert not mark.exists()


def test_live_values_are_text_not_code(tmp_path: Path) -> None:
    from std_msgs.msg import String

    from sugarcoat.core.action import Action

    mark = tmp_path / "pwned"
    payloads = [
        f"__import__('os').system('touch {mark}')",
        "${cmd.data}${cmd.data}",  # no recursion, no second expansion
        "{0.__class__.__mro__}",  # no str.format on message data
        "%s%s%n",
        "!!python/object/apply:os.system ['id']",
    ]
    seen: list[object] = []
    for payload in payloads:
        msgs = {"/sec/cmd": String(data=payload)}
        text = Action(seen.append, args=("said ${cmd.data} !",))(msgs)
        exact = Action(seen.append, args=("${cmd.data}",))(msgs)
        assert text is None and exact is None
        assert seen[-2:] == [f"said {payload} !", payload]
    assert not mark.exists()


def test_execute_method_table_has_no_private_names() -> None:
    from sugarcoat.demo.flaky import FlakyComponent
    from tests.reliability.faulty import Fragile, Hanger, Sink

    for cls in (FlakyComponent, Sink, Fragile, Hanger):
        names = set(cls.get_actions())
        assert not {n for n in names if n.startswith("_")}, names
        assert names.isdisjoint({"destroy_node", "get_logger", "trigger_shutdown",
                                 "create_subscription", "config_class", "get_actions"})
