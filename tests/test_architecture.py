"""The project's floors: which package may import which, no import cycle, no oversized source file.

Read with ``ast`` from the source (nothing is imported): every ``import`` and
``from ... import`` of a module, at any depth (imports inside functions count too),
resolved to the project's modules. The packages stand on floors, arrows pointing
down only:

- ``common`` at the bottom; ``learner``, ``tasks``, ``questionnaires``, ``study_protocol`` on it;
- ``session`` (the one teaching loop) on the learner, the tasks and the store;
- ``data`` (the study store and its analysis) on the protocol and the questionnaires;
- ``experiments`` (simulated-teacher runs) on the session, the learner, the tasks and the store;
- ``app`` on top: the only package with pygame, the keyboard, the screen and the wall clock;
- the benchmarks (``bench/``, scripts) use any package but the app.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

ALLOWED: dict[str, set[str]] = {
    "common": set(),
    "learner": {"common"},
    "tasks": {"common"},
    "questionnaires": {"common"},
    "study_protocol": {"common", "questionnaires"},
    "session": {"common", "learner", "tasks", "data"},
    "data": {"common", "questionnaires", "study_protocol"},
    "experiments": {"common", "session", "learner", "tasks", "data"},
    "app": {"common", "learner", "tasks", "questionnaires", "study_protocol", "session", "data", "experiments"},
    "bench": {"common", "learner", "tasks", "questionnaires", "study_protocol", "session", "data", "experiments"},
}
"""Each package and the project's packages it may import (besides itself)."""

PACKAGES = tuple(name for name in ALLOWED if name != "bench")
"""The packages of the project's code (``bench`` holds scripts)."""

THIRD_PARTY_ONLY_IN = {"pygame": "app"}
"""A library only one package may import."""

MAX_LINES = 600


def module_name(path: Path) -> str:
    """``app/scenes/base.py`` -> ``app.scenes.base``; a package's ``__init__.py`` is the package."""
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def project_modules() -> dict[str, Path]:
    """Every module of the packages and the benchmarks, by dotted name."""
    return {module_name(path): path for top in ALLOWED for path in sorted((ROOT / top).rglob("*.py"))}


def _type_checking_block(node: ast.AST) -> bool:
    """``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``): imports for annotations only, never run."""
    if not isinstance(node, ast.If):
        return False
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def runtime_nodes(tree: ast.AST) -> Iterator[ast.AST]:
    """Every node of a module that can run: ``ast.walk`` without the bodies of ``if TYPE_CHECKING:``."""
    pending = [tree]
    while pending:
        node = pending.pop()
        yield node
        children = list(ast.iter_child_nodes(node))
        if _type_checking_block(node):
            children = [child for child in children if child not in node.body]
        pending.extend(children)


def imported_names(path: Path, name: str) -> Iterator[str]:
    """The dotted names a module imports when it runs (``from a import b`` gives ``a`` and ``a.b``), relative
    ones resolved; imports made for type annotations only (``if TYPE_CHECKING:``) are no arrow."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in runtime_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                origin = ".".join([*base, node.module] if node.module else base)
            else:
                origin = node.module or ""
            yield origin
            yield from (f"{origin}.{alias.name}" for alias in node.names)


def resolve(imported: str, modules: dict[str, Path]) -> str | None:
    """The project module an imported name belongs to (the longest dotted prefix that is one), or None."""
    while imported not in modules and "." in imported:
        imported = imported.rpartition(".")[0]
    return imported if imported in modules else None


def import_graph() -> dict[str, set[str]]:
    """Module -> the other project modules it imports."""
    modules = project_modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets = {resolve(imported, modules) for imported in imported_names(path, name)}
        graph[name] = {target for target in targets if target is not None and target != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, targets = work[-1]
            for target in targets:
                if target not in index:
                    index[target] = low[target] = len(index)
                    stack.append(target)
                    on_stack.add(target)
                    work.append((target, iter(sorted(graph[target]))))
                    break
                if target in on_stack:
                    low[node] = min(low[node], index[target])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    group = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        group.append(member)
                        if member == node:
                            break
                    if len(group) > 1:
                        found.append(sorted(group))
    return found


def top(name: str) -> str:
    return name.partition(".")[0]


def test_the_cycle_finder_finds_a_known_cycle_and_no_false_one():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_relative_imports_resolve_to_the_package(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("from .inner import thing\n")
    (package / "inner.py").write_text("from . import other\nfrom ..elsewhere import x\n")
    assert set(imported_names(package / "__init__.py", "pkg")) == {"pkg.inner", "pkg.inner.thing"}
    assert set(imported_names(package / "inner.py", "pkg.inner")) == {"pkg", "pkg.other", "elsewhere", "elsewhere.x"}


def test_imports_for_annotations_only_are_no_arrow(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        "from typing import TYPE_CHECKING\nimport typing\nif TYPE_CHECKING:\n    from a import A\n"
        "if typing.TYPE_CHECKING:\n    import b\nelse:\n    import c\ndef f():\n    import d\n"
    )
    assert set(imported_names(module, "m")) == {"typing", "typing.TYPE_CHECKING", "c", "d"}


def test_packages_import_only_the_floors_below_them():
    upward = sorted(
        f"{name} imports {target}"
        for name, targets in import_graph().items()
        for target in targets
        if top(target) != top(name) and top(target) not in ALLOWED[top(name)]
    )
    assert upward == []


def test_the_benchmarks_import_no_app_module():
    assert sorted(t for name, ts in import_graph().items() if top(name) == "bench" for t in ts if top(t) == "app") == []


def test_pygame_is_imported_by_the_app_only():
    found = sorted(
        f"{name} imports {library}"
        for name, path in project_modules().items()
        for imported in imported_names(path, name)
        for library, owner in THIRD_PARTY_ONLY_IN.items()
        if top(imported) == library and top(name) != owner
    )
    assert found == []


def test_no_module_import_cycle():
    assert cycles(import_graph()) == []


@pytest.mark.parametrize("package", PACKAGES)
def test_no_source_file_is_over_the_line_limit(package):
    long = sorted(
        f"{path.relative_to(ROOT).as_posix()}: {lines} lines"
        for path in (ROOT / package).rglob("*.py")
        if (lines := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES
    )
    assert long == []
