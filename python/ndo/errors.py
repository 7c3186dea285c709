"""Errors of the command line and the file readers: each names the file,
line and column it is about."""

from __future__ import annotations


class FileError(Exception):
    """A problem in an input file, located as `path:line:column: message`.

    line and column are 1-based; column may be None when the problem is a
    whole line (a short row) or the whole file (it is empty).
    """

    def __init__(self, path: str, line: int | None, column: int | None, message: str) -> None:
        self.path = path
        self.line = line
        self.column = column
        self.message = message
        where = path
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        super().__init__(f"{where}: {message}")
