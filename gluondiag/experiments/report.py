"""A Markdown report: headings, paragraphs, tables and figures, written in one go."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def markdown_table(header, rows) -> str:
    """A GitHub-flavoured Markdown table; floats are printed with three decimals."""
    def cell(value) -> str:
        return f"{value:.3f}" if isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(map(cell, header)) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(map(cell, row)) + " |" for row in rows]
    return "\n".join(lines)


class Report:
    """Markdown blocks collected in order; figures are PNG files beside the report."""

    def __init__(self, directory, title: str):
        self.directory = Path(directory)
        self.blocks = [f"# {title}"]

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(f"{'#' * level} {text}")

    def text(self, text: str) -> None:
        self.blocks.append(text.strip())

    def table(self, header, rows) -> None:
        self.blocks.append(markdown_table(header, rows))

    def figure(self, path, caption: str) -> None:
        relative = Path(path).resolve().relative_to(self.directory.resolve())
        self.blocks.append(f"![{caption}]({relative.as_posix()})\n\n*{caption}*")

    def write(self, name: str = "report.md") -> Path:
        """Write the report atomically and return its path."""
        path = self.directory / name
        fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=f".{name}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write("\n\n".join(self.blocks) + "\n")
        os.replace(tmp, path)
        return path
