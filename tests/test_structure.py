"""Rules the package's source must keep (issues 15 and 25): public APIs of dependencies only, no process-wide
tricks, no import cycles between our modules and no import from a later layer (function-level imports included)."""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "usd_text2mat"
SOURCES = sorted(p for p in PKG.rglob("*.py"))


def _module(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[str, int]]:
    """Absolute names of every module ``path`` imports (anywhere in the file), with line numbers."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = _module(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    out: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(node, package)
            out.append((base, node.lineno))
            out += [(f"{base}.{a.name}", node.lineno) for a in node.names]
    return out


def _absolute(node: ast.ImportFrom, package: list[str]) -> str:
    """The module a ``from X import ...`` in ``package`` names, made absolute."""
    base = node.module or ""
    if node.level:
        root = package[: len(package) - node.level + 1]
        base = ".".join([*root, base] if base else root)
    return base


def _from_modules(source: str, package: list[str]) -> list[tuple[str, int]]:
    """The module of every ``from X import ...`` in ``source`` (lazy ones too), made absolute for ``package``."""
    tree = ast.parse(source)
    return [(_absolute(n, package), n.lineno) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]


def _unresolved(source: str, package: list[str], where: str) -> list[str]:
    """Our modules a file imports from that do not exist (a lazy import with one dot too few: mypy, which runs
    with ``ignore_missing_imports``, cannot see it, and it fails only when its function runs)."""
    return [
        f"{where}:{line}: {name}"
        for name, line in _from_modules(source, package)
        if name.startswith(PKG.name) and not _exists(name)
    ]


def _exists(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:  # a parent package that does not exist either
        return False


def test_unresolved_import_check_can_fail() -> None:
    lazy = "def f():\n    from ..no_such_module import x\n    from ..cli import main\n    from ..usd.author import y\n"
    assert _unresolved(lazy, ["usd_text2mat", "app", "cli"], "m.py") == [
        "m.py:2: usd_text2mat.app.no_such_module",
        "m.py:4: usd_text2mat.app.usd.author",
    ]


def test_every_import_of_our_modules_resolves() -> None:
    bad = []
    for p in SOURCES:
        here = _module(p).split(".")
        package = here if p.name == "__init__.py" else here[:-1]
        bad += _unresolved(p.read_text(encoding="utf-8"), package, str(p.relative_to(PKG.parent)))
    assert not bad, bad


def test_no_private_modules_of_dependencies_are_imported() -> None:
    bad = []
    for path in SOURCES:
        for name, line in _imports(path):
            if name.startswith("usd_text2mat"):
                continue
            if any(part.startswith("_") and not part.startswith("__") for part in name.split(".")):
                bad.append(f"{path.relative_to(PKG.parent)}:{line}: {name}")
    assert not bad, bad


#: The command-line entry point owns its process; it alone may set environment defaults (PYOPENGL_PLATFORM).
ENTRY_POINTS = {PKG / "app" / "cli" / "main.py"}
#: Processes that are ours alone may cap their memory: the console script's, and the service's worker children.
RLIMIT_OWNERS = {PKG / "app" / "cli" / "main.py", PKG / "app" / "cli" / "service.py", PKG / "app" / "workers.py"}


def test_no_process_wide_tricks_in_library_code() -> None:
    """No ctypes, no writes to sys.modules or os.environ, no umask, no signal handlers, no stdout swaps."""
    bad = []
    for path in SOURCES:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        where = path.relative_to(PKG.parent)
        for name, line in _imports(path):
            if name.split(".")[0] in {"ctypes", "signal"}:
                bad.append(f"{where}:{line}: imports {name}")
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                dotted = f"{node.value.id}.{node.attr}"
                if dotted == "os.umask":
                    bad.append(f"{where}:{node.lineno}: os.umask")
                if dotted in {"sys.stdout", "sys.stderr"} and isinstance(node.ctx, ast.Store):
                    bad.append(f"{where}:{node.lineno}: assigns {dotted}")
            if isinstance(node, ast.Subscript | ast.Attribute) and isinstance(node.ctx, ast.Store | ast.Del):
                target = node.value
                if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name):
                    if f"{target.value.id}.{target.attr}" == "sys.modules":
                        bad.append(f"{where}:{node.lineno}: writes sys.modules")
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                f = node.func
                if isinstance(f.value, ast.Attribute) and isinstance(f.value.value, ast.Name):
                    dotted = f"{f.value.value.id}.{f.value.attr}.{f.attr}"
                    if dotted.startswith("sys.modules.") and f.attr in {"pop", "update", "setdefault", "clear"}:
                        bad.append(f"{where}:{node.lineno}: {dotted}")
                if isinstance(f.value, ast.Name) and f"{f.value.id}.{f.attr}" == "resource.setrlimit":
                    if path not in RLIMIT_OWNERS:
                        bad.append(f"{where}:{node.lineno}: resource.setrlimit")
                env_write = f.attr in {"update", "setdefault", "pop"}
                if isinstance(f.value, ast.Attribute) and f.value.attr == "environ" and env_write:
                    bad.append(f"{where}:{node.lineno}: writes os.environ")
            if isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store):
                v = node.value
                if isinstance(v, ast.Attribute) and v.attr == "environ":
                    bad.append(f"{where}:{node.lineno}: writes os.environ")
    allowed = {f"{p.relative_to(PKG.parent)}" for p in ENTRY_POINTS}
    bad = [b for b in bad if not (b.endswith("writes os.environ") and b.split(":")[0] in allowed)]
    assert not bad, bad


def _graph() -> dict[str, set[str]]:
    ours = {_module(p) for p in SOURCES}
    graph: dict[str, set[str]] = {}
    for path in SOURCES:
        mod = _module(path)
        deps = set()
        for name, _ in _imports(path):
            while name and name not in ours:
                name = name.rpartition(".")[0]
            # a package's __init__ re-exporting lazily is not a dependency of its submodules
            if name and name != mod and name != "usd_text2mat":
                deps.add(name)
        graph[mod] = deps
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    found: list[list[str]] = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                found.append([*stack[stack.index(m) :], m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    return found


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles_between_our_modules() -> None:
    cycles = _cycles(_graph())
    assert not cycles, [" -> ".join(c) for c in cycles]


#: The layers, lowest first: a module may import its own layer and earlier ones, never a later one.
LAYERS = ("core", "materials", "text", "predictors", "usd", "render", "training", "app")


def _layer(module: str) -> int:
    parts = module.split(".")
    assert len(parts) >= 2 and parts[1] in LAYERS, f"{module} is in no layer (expected usd_text2mat.<layer>.*)"
    return LAYERS.index(parts[1])


def test_every_module_sits_in_a_layer() -> None:
    """Only the public front (``usd_text2mat/__init__.py``) lives at the top; everything else is in a layer."""
    loose = [p.name for p in PKG.glob("*.py") if p.name != "__init__.py"]
    assert not loose, f"modules outside the layer subpackages: {loose}"
    assert sorted(p.name for p in PKG.iterdir() if (p / "__init__.py").is_file()) == sorted(LAYERS)


def _upward(graph: dict[str, set[str]]) -> list[str]:
    """Every import from a module to a later layer, as ``importer -> imported``."""
    return [
        f"{mod} -> {dep}"
        for mod, deps in sorted(graph.items())
        if mod != "usd_text2mat"
        for dep in sorted(deps)
        if _layer(dep) > _layer(mod)
    ]


def test_layer_check_finds_an_upward_import() -> None:
    graph = {"usd_text2mat.core.errors": {"usd_text2mat.app.cli"}, "usd_text2mat.app.cli": {"usd_text2mat.core.errors"}}
    assert _upward(graph) == ["usd_text2mat.core.errors -> usd_text2mat.app.cli"]


def test_no_layer_imports_a_later_one() -> None:
    upward = _upward(_graph())
    assert not upward, upward


#: The longest a function of the package may be (issue 25: a function a newcomer can read in one screen).
MAX_FUNCTION_LINES = 80


def _long_functions(source: str, where: str) -> list[str]:
    tree = ast.parse(source)
    return [
        f"{where}:{n.lineno} {n.name} ({n.end_lineno - n.lineno + 1} lines)"
        for n in ast.walk(tree)
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)
        and (n.end_lineno or n.lineno) - n.lineno + 1 > MAX_FUNCTION_LINES
    ]


def test_length_check_finds_a_long_function() -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    assert _long_functions(f"def f():\n{body}\n", "m.py") == [f"m.py:1 f ({MAX_FUNCTION_LINES + 1} lines)"]
    assert _long_functions("def g():\n    return 1\n", "m.py") == []


def test_no_function_is_longer_than_a_screen() -> None:
    long = [x for p in SOURCES for x in _long_functions(p.read_text(encoding="utf-8"), str(p.relative_to(PKG.parent)))]
    assert not long, long


#: Issue 34: a module is one room; past this many lines it holds more than one concept.
MAX_MODULE_LINES = 500


def _room_problems(source: str, where: str) -> list[str]:
    """A module over :data:`MAX_MODULE_LINES` lines, or without a docstring saying what it owns."""
    out = []
    n = source.count("\n") + (not source.endswith("\n") and bool(source))
    if n > MAX_MODULE_LINES:
        out.append(f"{where}: {n} lines (at most {MAX_MODULE_LINES})")
    if not (ast.get_docstring(ast.parse(source)) or "").strip():
        out.append(f"{where}: no docstring saying what it owns")
    return out


def test_room_check_can_fail() -> None:
    big = '"""A room."""\n' + "x = 1\n" * MAX_MODULE_LINES
    assert _room_problems(big, "m.py") == [f"m.py: {MAX_MODULE_LINES + 1} lines (at most {MAX_MODULE_LINES})"]
    assert _room_problems("x = 1\n", "m.py") == ["m.py: no docstring saying what it owns"]
    assert _room_problems('"""A room."""\nx = 1\n', "m.py") == []


def test_every_module_is_one_room_that_says_what_it_owns() -> None:
    bad = [x for p in SOURCES for x in _room_problems(p.read_text(encoding="utf-8"), str(p.relative_to(PKG.parent)))]
    assert not bad, bad


_CLI_LAZY = "each command imports what it runs: --help loads no pxr, torch, chromadb, fastapi"
#: Modules whose function-level imports of the package are there by design, and why (their docstrings say so).
LAZY_BY_DESIGN = {
    "usd_text2mat/app/cli/materials.py": _CLI_LAZY,
    "usd_text2mat/app/cli/scenes.py": _CLI_LAZY,
    "usd_text2mat/app/cli/models.py": _CLI_LAZY,
    "usd_text2mat/app/cli/service.py": _CLI_LAZY,
    "usd_text2mat/app/apply_file.py": "imported when the CLI starts: the USD side loads with the first apply",
}


def _unexplained_lazy_imports(source: str, where: str) -> list[str]:
    """Function-level imports of our package without a reason (a comment on the line or the line above)."""
    lines = source.splitlines()
    tree = ast.parse(source)
    top = {id(n) for n in tree.body} | {id(x) for b in tree.body if isinstance(b, ast.If) for x in b.body}
    out = []
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom) and id(n) not in top and (n.level or (n.module or "").startswith(PKG.name)):
            said = "#" in lines[n.lineno - 1] or lines[n.lineno - 2].strip().startswith("#")
            if not said:
                out.append(f"{where}:{n.lineno}: {lines[n.lineno - 1].strip()}")
    return out


def test_lazy_import_check_wants_a_reason() -> None:
    bare = "def f():\n    from .x import y\n    return y\n"
    said = "def f():\n    from .x import y  # torch: only f needs it\n    return y\n"
    assert _unexplained_lazy_imports(bare, "m.py") == ["m.py:2: from .x import y"]
    assert _unexplained_lazy_imports(said, "m.py") == []


def test_every_lazy_import_says_why() -> None:
    """Issue 25: imports at the top of a module unless their cost says otherwise, and then the reason is there."""
    bad = []
    for p in SOURCES:
        where = str(p.relative_to(PKG.parent))
        if where not in LAZY_BY_DESIGN:
            bad += _unexplained_lazy_imports(p.read_text(encoding="utf-8"), where)
    assert not bad, bad


TESTS = Path(__file__).resolve().parent
#: Test files that cover the whole package rather than one module: its public API and these rules.
WHOLE_PACKAGE_TESTS = {"test_api.py", "test_structure.py"}


def _subjects(pkg: Path) -> dict[str, set[str]]:
    """Each layer of ``pkg`` -> the names a test file there may begin with: its modules and subpackages."""
    return {
        layer.name: {p.stem for p in layer.glob("*.py") if p.stem != "__init__"}
        | {d.name for d in layer.iterdir() if (d / "__init__.py").is_file()}
        for layer in pkg.iterdir()
        if (layer / "__init__.py").is_file()
    }


def _misplaced_tests(tests: list[str], subjects: dict[str, set[str]]) -> list[str]:
    """Test files (paths relative to tests/) outside ``<layer>/test_<module>[_behaviour].py``."""
    bad = []
    for rel in tests:
        parts = rel.split("/")
        if len(parts) == 1:
            if parts[0] not in WHOLE_PACKAGE_TESTS:
                bad.append(f"{rel}: a flat test file (expected tests/<layer>/test_<module>.py)")
            continue
        layer, name = parts[0], parts[-1].removeprefix("test_").removesuffix(".py")
        if len(parts) != 2 or layer not in subjects:
            bad.append(f"{rel}: {layer!r} is no layer of the package")
        elif not any(name == s or name.startswith(s + "_") for s in subjects[layer]):
            bad.append(f"{rel}: names no module of usd_text2mat/{layer}")
    return bad


def test_test_layout_check_can_fail() -> None:
    subjects = {"usd": {"match", "author"}, "core": {"params"}}
    tests = ["test_api.py", "test_parse.py", "usd/test_match_real_stages.py", "usd/test_matching.py", "ui/test_x.py"]
    assert _misplaced_tests(tests, subjects) == [
        "test_parse.py: a flat test file (expected tests/<layer>/test_<module>.py)",
        "usd/test_matching.py: names no module of usd_text2mat/usd",
        "ui/test_x.py: 'ui' is no layer of the package",
    ]


def test_tests_mirror_the_package() -> None:
    """``tests/<layer>/test_<module>.py``, named after the module it tests (a behaviour may follow the name)."""
    tests = sorted(str(p.relative_to(TESTS)) for p in TESTS.rglob("test_*.py"))
    assert _misplaced_tests(tests, _subjects(PKG)) == []


_CLOCKS = {"perf_counter", "time", "monotonic", "perf_counter_ns", "time_ns", "monotonic_ns"}


def _clock_asserts(source: str, where: str) -> list[str]:
    """``assert`` statements that read a clock: a timing is a benchmark's figure (bench/), never a test's pass."""
    bad = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Assert):
            for sub in ast.walk(node.test):
                if isinstance(sub, ast.Call) and isinstance(sub.func, ast.Attribute) and sub.func.attr in _CLOCKS:
                    if isinstance(sub.func.value, ast.Name) and sub.func.value.id == "time":
                        bad.append(f"{where}:{node.lineno}")
                        break
    return bad


def test_clock_assert_check_can_fail() -> None:
    timed = "import time\nt = time.perf_counter()\nassert time.perf_counter() - t < 1.0\n"
    assert _clock_asserts(timed, "t.py") == ["t.py:3"]
    assert _clock_asserts("assert deadline_ok()\n", "t.py") == []


def test_no_test_asserts_on_a_clock() -> None:
    bad = []
    for p in sorted(TESTS.rglob("test_*.py")):
        bad += _clock_asserts(p.read_text(encoding="utf-8"), str(p.relative_to(TESTS)))
    assert bad == []
