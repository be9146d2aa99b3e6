"""The house stays cheap to extend: no module of the package over 600 lines, no function over
60 lines of code (docstrings, comments and blank lines aside)."""

import ast
import io
import tokenize
from pathlib import Path

import gluondiag

PACKAGE = Path(gluondiag.__file__).parent
MAX_MODULE_LINES, MAX_FUNCTION_LINES = 600, 60


def _code_lines(text: str, tree: ast.Module) -> set[int]:
    """The lines that hold code: a token other than a comment or a line break, outside a
    docstring."""
    skipped = (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
               tokenize.DEDENT, tokenize.ENDMARKER)
    lines = set()
    for token in tokenize.generate_tokens(io.StringIO(text).readline):
        if token.type not in skipped:
            lines.update(range(token.start[0], token.end[0] + 1))
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        documented = (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                      and isinstance(body[0].value, ast.Constant)
                      and isinstance(body[0].value.value, str))
        if documented and isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                            ast.AsyncFunctionDef)):
            lines.difference_update(range(body[0].lineno, body[0].end_lineno + 1))
    return lines


def test_no_module_or_function_outgrows_its_job():
    too_long = []
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text()
        name = path.relative_to(PACKAGE.parent)
        if len(text.splitlines()) > MAX_MODULE_LINES:
            too_long.append(f"{name}: {len(text.splitlines())} lines")
        tree = ast.parse(text)
        code = _code_lines(text, tree)
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = sum(1 for line in range(node.lineno, node.end_lineno + 1) if line in code)
                if n > MAX_FUNCTION_LINES:
                    too_long.append(f"{name}:{node.lineno} {node.name}: {n} lines of code")
    assert not too_long, "; ".join(too_long)
