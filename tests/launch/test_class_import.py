"""Component classes from the user's script or sys.path, found again in a child process."""

from __future__ import annotations

import os
import sys
import textwrap

import pytest

from sugarcoat.errors import LaunchError
from sugarcoat.launch.class_import import child_sys_path, class_origin, load_class
from sugarcoat.launch.description import ComponentSpec

SCRIPT = textwrap.dedent('''
    from pathlib import Path
    from sugarcoat.core import BaseComponent
    from sugarcoat.core.node_init import nodes_deferred
    from sugarcoat.launch import Launcher

    MARK = Path(__file__).with_suffix(".ran")

    class ScriptComp(BaseComponent):
        pass

    DEFERRED = nodes_deferred()
    comp = ScriptComp("script_comp")       # module level, as upstream recipes do
    launcher = Launcher()
    launcher.add_pkg(components=[comp])
    launcher.bringup()                      # no __main__ guard: must not run in a child
    MARK.write_text("bringup returned")

    if __name__ == "__main__":
        MARK.write_text("main block ran")
''')


def test_child_sys_path_never_holds_the_cwd(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    other = tmp_path / "lib"
    other.mkdir()
    path = child_sys_path(["", ".", str(tmp_path), str(other), "/does/not/exist", str(other)])
    assert path == [str(other)]
    # the child's side: a script in the cwd does not put the cwd on sys.path either
    before = list(sys.path)
    try:
        load_class("json:JSONDecoder", {"script": None, "sys_path": ["", str(tmp_path)]})
        assert str(tmp_path) not in sys.path[len(before):] and "" not in sys.path[len(before):]
    finally:
        sys.path[:] = before


def test_script_class_loaded_without_main_block_nor_bringup(tmp_path) -> None:
    script = tmp_path / "my_recipe.py"
    script.write_text(SCRIPT)
    cls = load_class("__main__:ScriptComp", {"script": str(script), "sys_path": []})
    assert cls.__name__ == "ScriptComp" and cls.__module__ == "__sugarcoat_script_my_recipe__"
    module = sys.modules[cls.__module__]
    assert module.DEFERRED is True  # module-level components get no node in a child
    assert not module.comp.has_ros_node
    assert not (tmp_path / "my_recipe.ran").exists()  # neither bringup's tail nor __main__


def test_class_origin_of_a_script_class_and_errors(tmp_path) -> None:
    class Local:
        pass

    with pytest.raises(LaunchError) as ei:
        class_origin(Local)
    assert "Local" in str(ei.value) and "expected None" not in str(ei.value)
    assert "module level" in str(ei.value)
    ctype, origin = class_origin(ComponentSpec)
    assert ctype == "sugarcoat.launch.description:ComponentSpec"
    assert origin["script"] is None and os.getcwd() not in origin["sys_path"]


def test_missing_class_error_names_it_and_says_what_to_do(tmp_path) -> None:
    script = tmp_path / "other_recipe.py"
    script.write_text("X = 1\n")
    spec = ComponentSpec(name="c", component_type="__main__:Gone",
                         import_from={"script": str(script), "sys_path": []})
    with pytest.raises(LaunchError) as ei:
        spec.resolve()
    text = str(ei.value)
    assert "'Gone'" in text and "module level" in text and "expected None" not in text
    broken = tmp_path / "broken_recipe.py"
    broken.write_text("raise RuntimeError('boom at import')\n")
    with pytest.raises(LaunchError, match="boom at import.*__name__"):
        load_class("__main__:Comp", {"script": str(broken), "sys_path": []})
    with pytest.raises(LaunchError) as ei:
        ComponentSpec(name="c", component_type="no_such_mod_xyz:C").resolve()
    assert "expected None" not in str(ei.value) and "PYTHONPATH" in str(ei.value)


@pytest.mark.ros
def test_processes_mode_class_from_a_module_only_on_the_parents_path(tmp_path) -> None:
    lib = tmp_path / "only_here"
    lib.mkdir()
    (lib / "mycomps_only_here.py").write_text(textwrap.dedent('''
        from sugarcoat.core import BaseComponent

        class OnlyHere(BaseComponent):
            pass
    '''))
    sys.path.insert(0, str(lib))
    try:
        import mycomps_only_here  # type: ignore[import-not-found]

        from sugarcoat.launch import Launcher

        comp = mycomps_only_here.OnlyHere("only_here_comp")
        la = Launcher(activation_timeout=30.0)
        la.add_pkg(components=[comp], multiprocessing=True)
        try:
            la.start()
            info = la.status()["only_here_comp"]
            assert info.lifecycle_state == "active" and info.pid != os.getpid()
        finally:
            la.stop()
    finally:
        sys.path.remove(str(lib))
        sys.modules.pop("mycomps_only_here", None)
