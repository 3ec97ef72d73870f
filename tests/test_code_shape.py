"""The project's shape rule: no function in ``sc_drake/`` is longer than 80 lines or takes more
than 7 parameters.

A function's length runs from its ``def`` line (decorators not counted) to its last line,
nested functions included. Its parameters are the positional-only, ordinary and keyword-only
ones, ``*args`` and ``**kwargs`` one each; the first parameter of a method (``self`` or
``cls``) does not count. Methods that ``@dataclass`` generates are not in the source, so they
are not checked.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "sc_drake"
MAX_LINES = 80
MAX_PARAMS = 7

_Function = ast.FunctionDef | ast.AsyncFunctionDef


def _functions(tree: ast.AST):
    """(function, is a method) for every function in ``tree``, nested ones included."""
    stack: list[tuple[ast.AST, bool]] = [(tree, False)]
    while stack:
        node, in_class = stack.pop()
        for child in ast.iter_child_nodes(node):
            if isinstance(child, _Function):
                yield child, in_class
            stack.append((child, isinstance(child, ast.ClassDef)))


def _is_static(func: _Function) -> bool:
    return any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in func.decorator_list)


def parameter_count(func: _Function, is_method: bool) -> int:
    """The parameters of ``func`` as the rule counts them (``self``/``cls`` excluded)."""
    a = func.args
    count = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
    count += (a.vararg is not None) + (a.kwarg is not None)
    positional = a.posonlyargs + a.args
    if is_method and not _is_static(func) and positional:
        count -= 1  # self, or cls of a classmethod (whatever its name)
    return count


def violations(path: Path) -> list[str]:
    """One line per function of ``path`` that breaks the rule."""
    out = []
    rel = path.relative_to(PACKAGE.parent)
    for func, is_method in _functions(ast.parse(path.read_text(), str(path))):
        lines = func.end_lineno - func.lineno + 1
        params = parameter_count(func, is_method)
        if lines > MAX_LINES:
            out.append(f"{rel}:{func.lineno} {func.name}: {lines} lines (> {MAX_LINES})")
        if params > MAX_PARAMS:
            out.append(f"{rel}:{func.lineno} {func.name}: {params} parameters (> {MAX_PARAMS})")
    return out


def test_the_rule_counts_lines_and_parameters():
    """The counting itself: self/cls excluded, *args/**kwargs one each, nesting seen."""
    src = (
        "def f(a, /, b, *args, c, **kw):\n    pass\n"
        "class C:\n"
        "    def m(self, a):\n        def inner(x, y):\n            pass\n"
        "    @classmethod\n    def k(cls, a, b):\n        pass\n"
        "    @staticmethod\n    def s(a, b):\n        pass\n"
    )
    found = {f.name: parameter_count(f, m) for f, m in _functions(ast.parse(src))}
    assert found == {"f": 5, "m": 1, "inner": 2, "k": 2, "s": 2}


def test_no_function_is_too_long_or_takes_too_many_parameters():
    """Every function in sc_drake/: at most 80 lines (def to last line), at most 7 parameters."""
    files = sorted(PACKAGE.rglob("*.py"))
    assert files
    bad = [v for path in files for v in violations(path)]
    assert not bad, "functions over the shape rule:\n" + "\n".join(bad)
