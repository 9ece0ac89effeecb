"""Reading the CSV tables the plot scripts take: rows with their line numbers, and finite numbers from cells.

Every error is a TableError whose message names the file, and the line and column where there is one.
"""

import csv
import math
import os
import sys


class TableError(ValueError):
    """A missing or malformed table: the message names the file and what is wrong."""


def read_rows(path, needed, hint=""):
    """[(line number, row dict)] of a CSV, checking that the needed columns are there (hint follows a miss)."""
    if not os.path.isfile(path):
        raise TableError(f"{path}: no such file")
    try:
        f = open(path, newline="")
    except OSError as e:
        raise TableError(f"{path}: cannot read: {e.strerror}") from None
    with f:
        reader = csv.DictReader(f)
        missing = [c for c in needed if c not in (reader.fieldnames or [])]
        if missing:
            raise TableError(f"{path}: missing column(s) {', '.join(missing)}{hint}")
        return list(enumerate(reader, start=2))


def number(path, line, column, text):
    """A finite float from a cell's text, or TableError naming the file, line and column."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise TableError(f"{path}:{line}: {column} is {text!r}, not a number") from None
    if not math.isfinite(value):
        raise TableError(f"{path}:{line}: {column} is {text!r}, not finite")
    return value


def density_key(text, path, line):
    """A density cell as canonical text (15.0 -> "15")."""
    return format(number(path, line, "density", text), "g")


def collisions(path, line, row):
    """(collided episodes, episodes) of an eval.csv row, from its episodes and collision_rate in [0, 1]."""
    episodes = number(path, line, "episodes", row["episodes"])
    rate = number(path, line, "collision_rate", row["collision_rate"])
    if not 0 <= rate <= 1:
        raise TableError(f"{path}:{line}: collision_rate is {row['collision_rate']!r}, not in [0, 1]")
    return round(rate * episodes), int(episodes)


def emit(text, out=None):
    """Print a markdown report and, with out, also write it there (through a temporary file, so a reader never
    sees half of it)."""
    sys.stdout.write(text)
    if out:
        tmp = out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, out)
