"""The walls of the package, checked on its source: tests use fefric's public names only."""

import ast
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _private(name):
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _is_module(name):
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def _fefric_modules(tree):
    """The names a test file binds to fefric modules (``import fefric.x as m``, ``from
    fefric.x import m`` where m is a module)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "fefric":
                    names.add(alias.asname or "fefric")
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("fefric"):
            for alias in node.names:
                if _is_module(f"{node.module}.{alias.name}"):
                    names.add(alias.asname or alias.name)
    return names


def _private_uses(path):
    """(line, what) of each private fefric name a test file imports, reads or patches."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules = _fefric_modules(tree)
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("fefric"):
            found += [(node.lineno, a.name) for a in node.names if _private(a.name)]
        elif isinstance(node, ast.Attribute) and _private(node.attr):
            if isinstance(node.value, ast.Name) and node.value.id in modules:
                found.append((node.lineno, f"{node.value.id}.{node.attr}"))
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "setattr":
            for arg in node.args[:2]:
                text = arg.value if isinstance(arg, ast.Constant) else None
                if isinstance(text, str) and any(_private(p) for p in text.split(".")):
                    found.append((node.lineno, text))
    return found


def test_no_test_imports_or_patches_a_private_name_of_fefric():
    uses = {
        f"{path.name}:{line}": what
        for path in sorted((ROOT / "tests").glob("*.py"))
        for line, what in _private_uses(path)
    }
    assert uses == {}
