"""The walls of the package, checked on its source: tests use fefric's public names only,
no test times the wall clock, each results-folder name has one module, no definition is
long."""

import ast
import importlib.util
import re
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


#: the names of the files in a results folder (a run's, a sweep's), each written in the
#: code of one module only (the others import it; docstrings may name it)
FILE_NAMES = (
    "scene.toml",
    "history.csv",
    "results.pvd",
    "checkpoint.json",
    "mesh.msh",
    "summary.csv",
    "sweep.json",
    "sweep.toml",
    ".tmp-",
)
#: the numbered files: a literal of the name followed by its number's pattern
NUMBERED = re.compile(r"(?<![\w])(step|checkpoint)_[\d{*N(\\]")
#: the folders in a results folder: a literal joined to a path, or ending in "/"
FOLDER_NAMES = ("counterface", "contact_face", ".scratch", ".sweep-token")


def _docstrings(tree):
    """The ids of the docstring constants of a module's definitions."""
    ids = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr):
            value = body[0].value
            if isinstance(value, ast.Constant) and isinstance(value.value, str):
                ids.add(id(value))
    return ids


def _modules():
    return sorted((ROOT / "fefric").rglob("*.py"))


def _folder_names_written(tree, docstrings):
    """The results-folder names a module's code writes."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign | ast.AnnAssign) and isinstance(node.value, ast.Constant):
            if node.value.value in FOLDER_NAMES:  # NAME = "counterface"
                found.add(node.value.value)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            for side in (node.left, node.right):
                if isinstance(side, ast.Constant) and side.value in FOLDER_NAMES:
                    found.add(side.value)
        if not (isinstance(node, ast.Constant) and isinstance(node.value, str)):
            continue
        if id(node) in docstrings:
            continue
        found.update(name for name in FILE_NAMES if name in node.value)
        found.update(f"{m}_N" for m in NUMBERED.findall(node.value))
        found.update(name for name in FOLDER_NAMES if f"{name}/" in node.value)
    return found


def test_each_results_folder_name_is_written_in_one_module():
    where = {}
    for path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for name in _folder_names_written(tree, _docstrings(tree)):
            where.setdefault(name, []).append(str(path.relative_to(ROOT)))
    assert {name: m for name, m in where.items() if len(m) > 1} == {}
    assert {"scene.toml", "step_N", "counterface", ".scratch"} <= set(where)  # it finds them


def _timed(node):
    """True where ``node`` is an elapsed time: a clock's reading minus another value."""
    clocks = {"perf_counter", "monotonic", "time", "process_time"}
    for sub in ast.walk(node):
        if isinstance(sub, ast.BinOp) and isinstance(sub.op, ast.Sub):
            for call in ast.walk(sub.left):
                if isinstance(call, ast.Call) and getattr(call.func, "attr", None) in clocks:
                    return True
    return False


def test_no_test_asserts_a_wall_clock_time():
    """Speed is measured by benchmarks/, not asserted by tests (a deadline that stops a
    wait is not an assertion on speed)."""
    timed = {}
    for path in sorted((ROOT / "tests").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        elapsed = {  # seconds = time.perf_counter() - start
            target.id
            for node in ast.walk(tree)
            if isinstance(node, ast.Assign) and _timed(node.value)
            for target in node.targets
            if isinstance(target, ast.Name)
        }
        for node in ast.walk(tree):
            if not isinstance(node, ast.Assert):
                continue
            names = {n.id for n in ast.walk(node.test) if isinstance(n, ast.Name)}
            if _timed(node.test) or names & elapsed:
                timed.setdefault(path.name, []).append(node.lineno)
    assert timed == {}


#: definitions longer than the limits, each with the reason it stays whole (none now)
LONG_DEFINITIONS = {}
FUNCTION_LINES, CLASS_LINES = 60, 150


def test_no_function_over_60_lines_and_no_class_over_150():
    """Every line of a definition counts, its docstring and comments included."""
    long = {}
    for path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                lines = node.end_lineno - node.lineno + 1
                limit = CLASS_LINES if isinstance(node, ast.ClassDef) else FUNCTION_LINES
                name = f"{path.relative_to(ROOT)}::{node.name}"
                if lines > limit and name not in LONG_DEFINITIONS:
                    long[name] = lines
    assert long == {}
    assert {"fefric/run.py", "fefric/solve/stepping.py"} <= {
        str(p.relative_to(ROOT)) for p in _modules()
    }  # it reads the package
