"""The run folders' CSV files read by their header: every column, whatever is there.

A table is a numpy structured array with one field per column, in the file's order, named as the
header names it (a repeated name gets ".1", ".2", ... as pandas does). A column whose cells are all
numbers (or empty) is float64, an empty cell NaN (pandas' missing value); a column of only
"true"/"false" is bool; any other column is str. ``pandas.DataFrame(table)`` takes it as it is.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ._error import Error


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for name in names:
        if name in seen:
            seen[name] += 1
            candidate = f"{name}.{seen[name]}"
            while candidate in seen:
                seen[name] += 1
                candidate = f"{name}.{seen[name]}"
            seen[candidate] = 0
            out.append(candidate)
        else:
            seen[name] = 0
            out.append(name)
    return out


def _as_float(cell: str) -> float | None:
    if cell == "":
        return math.nan
    try:
        return float(cell)
    except ValueError:
        return None


def parse_table(text: str, source: str = "<text>") -> np.ndarray:
    """A CSV text (header line first) as a structured array; ``source`` names it in errors."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or not rows[0]:
        raise Error.of(source, 1, "header", "expected a header line, the file is empty")
    names = _unique([name.strip() for name in rows[0]])
    body = rows[1:]
    for number, row in enumerate(body, start=2):
        if len(row) != len(names):
            raise Error.of(source, number, "columns", f"expected {len(names)} fields, got {len(row)}")
    columns = list(zip(*body)) if body else [() for _ in names]
    fields, arrays = [], []
    for name, cells in zip(names, columns):
        floats = [_as_float(c) for c in cells]
        if all(v is not None for v in floats):
            fields.append((name, np.float64))
            arrays.append(np.array(floats, dtype=np.float64))
        elif all(c in ("true", "false") for c in cells):
            fields.append((name, np.bool_))
            arrays.append(np.array([c == "true" for c in cells], dtype=np.bool_))
        else:
            width = max([len(c) for c in cells] + [1])
            fields.append((name, f"U{width}"))
            arrays.append(np.array(cells, dtype=f"U{width}"))
    table = np.empty(len(body), dtype=fields)
    for (name, _), values in zip(fields, arrays):
        table[name] = values
    return table


def read_table(file: str | Path) -> np.ndarray:
    """parse_table of a file (UTF-8); a missing or unreadable file is an Error naming it."""
    path = Path(file)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise Error.of(str(path), 0, "", "no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise Error.of(str(path), 0, "", f"cannot read it: {e}") from None
    return parse_table(text, str(path))


def transforms_from_table(table: np.ndarray, source: str) -> tuple[np.ndarray, np.ndarray]:
    """transforms.csv's rows as (steps (n,), matrices (n, 4, 4)), the matrices from columns m00..m33."""
    names = table.dtype.names or ()
    missing = [f"m{r}{c}" for r in range(4) for c in range(4) if f"m{r}{c}" not in names]
    if "step" not in names or missing:
        raise Error.of(source, 1, "header", "expected the columns step, m00 ... m33; missing "
                       + ", ".join((["step"] if "step" not in names else []) + missing))
    n = len(table)
    matrices = np.empty((n, 4, 4), dtype=np.float64)
    for r in range(4):
        for c in range(4):
            matrices[:, r, c] = table[f"m{r}{c}"]
    return np.array(table["step"], dtype=np.float64), matrices
