"""Rules of the code base that a reviewer would otherwise check by hand (the kernel-interface
issue): small signatures, named kernel results, a self-contained core, and no private name
used outside its module."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "hugsim"
MODULES = sorted(SRC.rglob("*.py"))
NAMEDTUPLE_API = ("_fields", "_replace", "_asdict", "_make")  # public, despite the "_"


def _tree(path: Path) -> ast.Module:
    return ast.parse(path.read_text(), filename=str(path))


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(path: Path, node: ast.ImportFrom) -> str:
    """The absolute module name of a ``from ... import`` in ``path``."""
    if node.level == 0:
        return node.module or ""
    package = _module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    base = package[:len(package) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def test_no_function_takes_more_than_12_parameters():
    wide = []
    for path in MODULES:
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
                names += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
                n = len([x for x in names if x not in ("self", "cls")])
                if n > 12:
                    wide.append(f"{path.relative_to(SRC)}:{node.lineno} {node.name} ({n})")
    assert not wide, wide


def test_no_kernel_returns_a_positional_tuple_of_more_than_3_items():
    long = [f"{path.relative_to(SRC)}:{node.lineno}"
            for path in sorted((SRC / "core").glob("*.py"))
            for node in ast.walk(_tree(path))
            if isinstance(node, ast.Return) and isinstance(node.value, ast.Tuple)
            and len(node.value.elts) > 3]
    assert not long, long


def test_core_imports_nothing_else_of_hugsim():
    found = []
    for path in sorted((SRC / "core").glob("*.py")):
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.ImportFrom):
                target = _imported(path, node)
            elif isinstance(node, ast.Import):
                target = next((a.name for a in node.names if a.name.startswith("hugsim")), "")
            else:
                continue
            if target.startswith("hugsim") and not target.startswith("hugsim.core"):
                found.append(f"{path.name}:{node.lineno} {target}")
    assert not found, found


def test_no_private_name_is_imported_from_another_module():
    found = []
    for path in MODULES:
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.ImportFrom) and _imported(path, node).startswith("hugsim"):
                for alias in node.names:
                    if alias.name.startswith("_") and alias.name != "__version__":
                        found.append(f"{path.relative_to(SRC)}:{node.lineno} {alias.name} from "
                                     f"{_imported(path, node)}")
    assert not found, found


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_private_attribute_of_another_hugsim_module_is_used(path):
    """``module._name`` where ``module`` is an imported hugsim module."""
    tree = _tree(path)
    aliases = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and _imported(path, node).startswith("hugsim"):
            aliases |= {a.asname or a.name for a in node.names}
        elif isinstance(node, ast.Import):
            aliases |= {a.asname or a.name.split(".")[0] for a in node.names
                        if a.name.startswith("hugsim")}
    used = [f"{node.value.id}.{node.attr} (line {node.lineno})" for node in ast.walk(tree)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
            and node.value.id in aliases and node.attr.startswith("_")
            and not node.attr.startswith("__") and node.attr not in NAMEDTUPLE_API]
    assert not used, used
