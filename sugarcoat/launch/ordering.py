"""The ``depends_on`` graph: validation, cycle detection and bring-up order.

Pure Python, no ROS. Every operation is linear in components + edges (20,000 components
are planned in well under a second). A component's dependencies must be ACTIVE before it
is activated; components with no path between them may come up concurrently. A cycle, a
dependency on an unknown component or on itself is an error *before* anything starts.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping, Sequence

from sugarcoat.errors import DependencyCycleError, LaunchError

__all__ = ["DependencyGraph"]


class DependencyGraph:
    """A validated DAG of components and their ``depends_on`` lists.

    Args:
        names: every component name, in declaration order (ties keep this order).
        depends_on: ``{component: [names it depends on]}``; missing keys mean no dependency.

    Raises:
        LaunchError: a dependency names an unknown component, or a name is duplicated.
        DependencyCycleError: the dependencies form a cycle (``cycle`` lists it, closed:
            ``["a", "b", "a"]``).
    """

    def __init__(
        self, names: Sequence[str], depends_on: Mapping[str, Iterable[str]] | None = None
    ) -> None:
        self.names: list[str] = list(names)
        seen: set[str] = set()
        for name in self.names:
            if name in seen:
                raise LaunchError(
                    f"component name {name!r} is used twice",
                    path=f"components.{name}",
                    hint="component names are ROS node names and must be unique",
                )
            seen.add(name)
        deps: dict[str, list[str]] = {n: [] for n in self.names}
        dep_sets: dict[str, set[str]] = {}
        for comp, wanted in (depends_on or {}).items():
            if comp not in deps:
                raise LaunchError(
                    f"depends_on given for unknown component {comp!r}",
                    path=f"components.{comp}.depends_on",
                    expected=f"one of {sorted(deps)}",
                    got=comp,
                )
            for dep in wanted:
                if dep not in deps:
                    raise LaunchError(
                        f"component {comp!r} depends on unknown component {dep!r}",
                        path=f"components.{comp}.depends_on",
                        expected=f"one of {sorted(deps)}",
                        got=dep,
                    )
                have = dep_sets.setdefault(comp, set())
                if dep not in have:
                    have.add(dep)
                    deps[comp].append(dep)
        self.depends_on: dict[str, list[str]] = deps
        self.dependents: dict[str, list[str]] = {n: [] for n in self.names}
        for comp, wanted in deps.items():
            for dep in wanted:
                self.dependents[dep].append(comp)
        cycle = self._find_cycle()
        if cycle:
            raise DependencyCycleError(
                "depends_on forms a cycle: " + " -> ".join(cycle),
                cycle=cycle,
                path=f"components.{cycle[0]}.depends_on",
                hint="remove one of the dependencies in the cycle",
            )

    def _find_cycle(self) -> list[str] | None:
        """Iterative DFS; returns the first cycle found, closed, or None."""
        white, grey, black = 0, 1, 2
        color = dict.fromkeys(self.names, white)
        for root in self.names:
            if color[root] != white:
                continue
            stack: list[tuple[str, int]] = [(root, 0)]
            path: list[str] = [root]
            color[root] = grey
            while stack:
                node, idx = stack[-1]
                children = self.depends_on[node]
                if idx < len(children):
                    stack[-1] = (node, idx + 1)
                    child = children[idx]
                    if color[child] == grey:
                        return path[path.index(child) :] + [child]
                    if color[child] == white:
                        color[child] = grey
                        stack.append((child, 0))
                        path.append(child)
                else:
                    color[node] = black
                    stack.pop()
                    path.pop()
        return None

    def levels(self) -> list[list[str]]:
        """Components grouped by depth: level 0 depends on nothing, level k only on < k."""
        depth: dict[str, int] = {}
        for name in self.order():
            depth[name] = 1 + max((depth[d] for d in self.depends_on[name]), default=-1)
        out: list[list[str]] = [[] for _ in range(1 + max(depth.values(), default=-1))]
        for name in self.names:
            out[depth[name]].append(name)
        return out

    def order(self) -> list[str]:
        """A topological order (dependencies first), stable w.r.t. declaration order."""
        remaining = {n: len(self.depends_on[n]) for n in self.names}
        ready = deque(n for n in self.names if remaining[n] == 0)
        out: list[str] = []
        while ready:
            name = ready.popleft()
            out.append(name)
            for child in self.dependents[name]:
                remaining[child] -= 1
                if remaining[child] == 0:
                    ready.append(child)
        return out

    def shutdown_order(self) -> list[str]:
        """Reverse topological order: dependents go down before their dependencies."""
        return list(reversed(self.order()))

    def ready_to_activate(self, name: str, active: Iterable[str]) -> bool:
        """True when every dependency of ``name`` is in ``active`` (pass a set: O(deps))."""
        act = active if isinstance(active, set | frozenset) else set(active)
        return all(d in act for d in self.depends_on[name])

    def ready_to_stop(self, name: str, stopped: Iterable[str]) -> bool:
        """True when every dependent of ``name`` is in ``stopped`` (pass a set)."""
        done = stopped if isinstance(stopped, set | frozenset) else set(stopped)
        return all(d in done for d in self.dependents[name])

    def closure(self, wanted: Iterable[str]) -> set[str]:
        """``wanted`` plus everything it depends on, transitively (compose semantics)."""
        out: set[str] = set()
        stack = list(wanted)
        while stack:
            name = stack.pop()
            if name in out:
                continue
            out.add(name)
            stack.extend(self.depends_on[name])
        return out

    def subset(self, names: Iterable[str]) -> DependencyGraph:
        """The graph restricted to ``names`` (edges to others dropped)."""
        wanted = names if isinstance(names, set | frozenset) else set(names)
        keep = [n for n in self.names if n in wanted]
        kept = set(keep)
        return DependencyGraph(
            keep, {n: [d for d in self.depends_on[n] if d in kept] for n in keep}
        )
