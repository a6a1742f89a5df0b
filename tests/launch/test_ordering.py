"""depends_on graph: order, levels, cycles, unknown names (pure units)."""

from __future__ import annotations

import pytest

from sugarcoat.errors import DependencyCycleError, LaunchError
from sugarcoat.launch.ordering import DependencyGraph


def test_order_respects_dependencies_and_declaration():
    g = DependencyGraph(["driver", "battery", "odom", "watcher"],
                        {"driver": ["battery", "odom"], "watcher": ["driver"]})
    order = g.order()
    assert order.index("battery") < order.index("driver")
    assert order.index("odom") < order.index("driver") < order.index("watcher")
    assert g.levels() == [["battery", "odom"], ["driver"], ["watcher"]]
    assert g.shutdown_order() == list(reversed(order))
    assert g.ready_to_activate("driver", {"battery"}) is False
    assert g.ready_to_activate("driver", {"battery", "odom"}) is True
    assert g.ready_to_stop("battery", set()) is False
    assert g.ready_to_stop("battery", {"driver"}) is True


def test_independent_components_share_level_zero():
    g = DependencyGraph(["a", "b", "c"])
    assert g.levels() == [["a", "b", "c"]]
    assert g.order() == ["a", "b", "c"]


@pytest.mark.parametrize(
    ("deps", "members"),
    [
        ({"a": ["b"], "b": ["a"]}, {"a", "b"}),
        ({"a": ["a"]}, {"a"}),
        ({"a": ["b"], "b": ["c"], "c": ["a"], "d": ["a"]}, {"a", "b", "c"}),
    ],
)
def test_cycle_is_an_error_naming_the_cycle(deps, members):
    with pytest.raises(DependencyCycleError) as info:
        DependencyGraph(["a", "b", "c", "d"], deps)
    cycle = info.value.cycle
    assert cycle[0] == cycle[-1]
    assert set(cycle) == members
    assert "cycle" in str(info.value)


def test_unknown_dependency_and_duplicates():
    with pytest.raises(LaunchError, match="unknown component 'x'") as info:
        DependencyGraph(["a"], {"a": ["x"]})
    assert info.value.path == "components.a.depends_on"
    with pytest.raises(LaunchError, match="unknown component"):
        DependencyGraph(["a"], {"zz": ["a"]})
    with pytest.raises(LaunchError, match="twice"):
        DependencyGraph(["a", "a"])


def test_activation_closure_adds_dependencies():
    g = DependencyGraph(["a", "b", "c", "d"], {"c": ["b"], "b": ["a"]})
    assert g.closure(["c"]) == {"a", "b", "c"}
    assert g.closure(["d"]) == {"d"}


def test_long_chain_is_not_recursive():
    names = [f"n{i}" for i in range(3000)]
    g = DependencyGraph(names, {names[i]: [names[i - 1]] for i in range(1, 3000)})
    assert g.order() == names
