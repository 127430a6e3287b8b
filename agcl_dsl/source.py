"""Source positions: `Span` (file, 1-based line and column, end exclusive) and source excerpts with carets."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Span:
    file: str
    line: int
    col: int
    end_line: int
    end_col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


def excerpt(text: str, span: Span) -> tuple[str, ...]:
    """The source line of `span` with a caret underline, numbered like a compiler's:

         3 | objective F tre;
           |             ^^^

    A span over several lines is underlined to the end of its first line; () when the line does not exist.
    """
    lines = text.splitlines()
    if not 1 <= span.line <= len(lines):
        return ()
    line = lines[span.line - 1]
    start = min(max(span.col, 1), len(line) + 1)
    end = span.end_col if span.end_line == span.line else len(line) + 1
    width = max(end - start, 1)
    pad = "".join("\t" if ch == "\t" else " " for ch in line[: start - 1])
    number = str(span.line)
    gutter = " " * len(number)
    return (f" {number} | {line}", f" {gutter} | {pad}{'^' * width}")
