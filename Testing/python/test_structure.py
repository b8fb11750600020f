"""The import structure of the package: no module imports another that (directly or through
others) imports it back, and the sub-commands never reach back into ``raf.cli``. Checked on the
source (every relative import, at module level or inside functions), so a late import that
hides a circle counts too."""

import ast
from pathlib import Path

from conftest import PYTHON_DIR

PACKAGE = PYTHON_DIR / "raf"


def module_name(path):
    parts = list(path.relative_to(PYTHON_DIR).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_package(name):
    return (PYTHON_DIR.joinpath(*name.split(".")) / "__init__.py").is_file()


def exists(name):
    base = PYTHON_DIR.joinpath(*name.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def imports(path):
    """The raf modules that ``path`` imports (relative imports resolved)."""
    name = module_name(path)
    package = name if is_package(name) else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split(".")
            base = base[:len(base) - (node.level - 1)]
            target = ".".join(base + ([node.module] if node.module else []))
            for alias in node.names:  # `from . import store` names a module, not an attribute
                sub = target + "." + alias.name
                found.add(sub if exists(sub) else target)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "raf")
    found.discard(name)
    return found


GRAPH = {module_name(p): imports(p) for p in PACKAGE.rglob("*.py")}


def test_no_import_circles():
    # raf/__init__ gathers the public names and is imported by nothing inside the package.
    assert not [m for m, deps in GRAPH.items() if "raf" in deps], "modules importing raf itself"
    state, circles = {}, []

    def visit(m, stack):
        state[m] = "open"
        for d in sorted(GRAPH.get(m, ())):
            if state.get(d) == "open":
                circles.append(stack[stack.index(d):] + [d] if d in stack else [m, d])
            elif d not in state:
                visit(d, stack + [d])
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m, [m])
    assert not circles, circles


def test_commands_do_not_import_the_cli():
    back = {m: sorted(d) for m, d in GRAPH.items()
            if m.startswith("raf.commands") and "raf.cli" in d}
    assert not back, back
