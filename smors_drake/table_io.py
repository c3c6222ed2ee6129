"""The one table format of results: a CSV file, one row per point, written and read here only.

A study's ``results.csv`` and an energy sweep's ``energy.csv`` are both this format, and so
is every reader of them (the study's and the sweep's reports and figures, the command
line's summary table). A cell holds

* a float in full precision (``repr``: ``0.1``, ``nan``, ``inf``; it reads back bit for bit);
* a list as a YAML flow sequence of its cells (``[0.55, 0.6]``, as a ``KEY=VALUE`` override
  writes it);
* '' where a row has no value (``None`` or absent);
* anything else as ``str`` (ints, strings, booleans as ``True``/``False``).

Read back, every cell is a string ('' for none): the readers convert what they use.

Why here, on the top floor beside ``yaml_io`` (the format of the inputs) and not in
``jobs/`` or ``reports/``: ``jobs/`` writes the tables and ``reports/`` reads them, and
``reports/`` sits on a floor above ``jobs/`` (jobs write reports; a report never runs a
job), so the format must sit above both. It is not a computation on results, so not
``evaluation/``; it needs nothing of the package (only ``csv``), so the top floor it is.
"""

import csv
from pathlib import Path


def cell(value) -> str:
    """The text of one value in a table (see the module docstring)."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(float(value))
    if isinstance(value, list | tuple):
        return "[" + ", ".join(cell(v) for v in value) + "]"
    return str(value)


def write_table(path, columns, rows: list[dict]) -> Path:
    """Write ``rows`` (dicts; a missing key is '') under the header ``columns`` to ``path``."""
    path = Path(path)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([cell(row.get(k)) for k in columns])
    return path


class TableError(ValueError):
    """A table that is not one this module wrote whole: cut short, emptied or overwritten (names the file)."""


def read_table(path) -> list[dict]:
    """The rows of a table as dicts of strings (column -> cell text, '' for none). A file without its
    header, not text, or with a row of another length than the header (cut short on the disk) is a
    ``TableError`` naming the file and the line: a table is never read in part."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            header = reader.fieldnames
    except (UnicodeDecodeError, csv.Error) as e:
        raise TableError(f"{path}: not a table ({e})") from None
    if not header:
        raise TableError(f"{path}: empty, without its header line")
    for line, row in enumerate(rows, start=2):
        if None in row or None in row.values():
            n = len([v for k, v in row.items() if k is not None and v is not None]) + len(row.get(None) or [])
            raise TableError(f"{path}: line {line} has {n} cells where the header has {len(header)}: the file "
                             "is cut short or corrupted")
    return rows
