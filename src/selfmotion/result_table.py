"""The one report contract of every result: ``summary()`` and ``table()`` (:class:`Table`).

Every public result type of selfmotion (a curve, a simulation, the kinetics of a
configuration, a fastest self-motion, an atlas, a null-space mode, ...) has

* ``summary() -> dict``: its headline numbers, keyed by ``str``; the values are JSON
  scalars, lists, dicts or NumPy arrays/scalars, so that
  :func:`selfmotion.io.dumps_json` turns it into strict JSON (arrays to lists, NaN and
  inf to ``null``). Units are in the key names' documentation of each type (SI: m,
  rad, s, N m; speeds in rad/s; kinetic quantities "at 1 rad/s" scale with the
  square of the speed).
* ``table() -> Table``: its samples as rows, one named column per scalar series, each
  column with its unit.

A :class:`Table` still unpacks as the old ``(header, values)`` pair
(``header, values = curve.table()``), so code written before it keeps working.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InvalidInputError
from .io import write_csv
from .typing import Array

__all__ = ["Table", "series_columns", "fields_summary", "record_table", "FieldsSummary"]


@dataclass(frozen=True, eq=False)
class Table:
    """Rows of samples with named columns and units.

    Attributes:
        columns: the column names, in order.
        units: one unit per column (``"1"`` for a dimensionless number, ``"rad"``, ``"N m"``, ...).
        values: the rows, a 2-D float array of shape (rows, len(columns)).
    """

    columns: tuple[str, ...]
    units: tuple[str, ...]
    values: Array

    def __post_init__(self) -> None:
        columns, units = tuple(str(name) for name in self.columns), tuple(str(unit) for unit in self.units)
        values = np.asarray(self.values, dtype=float)
        if values.ndim == 1 and values.size == 0:
            values = values.reshape(0, len(columns))
        if values.ndim != 2:
            raise InvalidInputError(f"a table's values must be 2-D (rows, columns), got shape {values.shape}")
        if values.shape[1] != len(columns) or len(units) != len(columns):
            raise InvalidInputError(f"a table needs one name and one unit per column: {values.shape[1]} column(s), "
                                    f"{len(columns)} name(s), {len(units)} unit(s)")
        if len(set(columns)) != len(columns):
            raise InvalidInputError(f"a table's column names must be distinct, got {list(columns)}")
        values.setflags(write=False)
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "values", values)

    def __iter__(self) -> Iterator[Any]:
        """``header, values = table``: the old ``(list of names, array)`` pair."""
        return iter((list(self.columns), self.values))

    def __len__(self) -> int:
        """Number of rows."""
        return int(self.values.shape[0])

    def column(self, name: str) -> Array:
        """The values of column ``name``."""
        if name not in self.columns:
            raise InvalidInputError(f"the table has no column {name!r}; columns: {', '.join(self.columns)}")
        return self.values[:, self.columns.index(name)]

    def unit(self, name: str) -> str:
        """The unit of column ``name``."""
        self.column(name)
        return self.units[self.columns.index(name)]

    def to_dict(self) -> dict[str, Any]:
        """``{"columns": [...], "units": [...], "rows": [[...], ...]}`` (NaN kept: pass it through
        :func:`selfmotion.io.to_jsonable` for strict JSON)."""
        return {"columns": list(self.columns), "units": list(self.units), "rows": self.values.tolist()}

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the table as CSV (a header row of the names, then full-precision floats), atomically:
        the file is written whole or not at all (:func:`selfmotion.io.write_csv`)."""
        return write_csv(path, list(self.columns), self.values.tolist())


def series_columns(parts: Sequence[tuple[str, str, Any]], rows: int | None = None) -> Table:
    """A :class:`Table` from ``(name, unit, values)`` parts, one row per sample.

    ``values`` of shape (rows,) give one column ``name``; of shape (rows, k) give ``k``
    columns ``name1 .. namek`` (joint indices from 1, as the CSV files always had them);
    a scalar is repeated on every row. ``rows`` defaults to the first array part's length.
    """
    arrays = [(name, unit, np.asarray(values, dtype=float)) for name, unit, values in parts]
    if rows is None:
        rows = next((array.shape[0] for _, _, array in arrays if array.ndim >= 1), 1)
    names: list[str] = []
    units: list[str] = []
    blocks: list[Array] = []
    for name, unit, array in arrays:
        if array.ndim == 0:
            array = np.full((rows, 1), float(array))
            names.append(name)
        elif array.ndim == 1:
            array = array.reshape(-1, 1)
            names.append(name)
        elif array.ndim == 2:
            names += [f"{name}{index + 1}" for index in range(array.shape[1])]
        else:
            raise InvalidInputError(f"table part {name!r} has shape {array.shape}; give (rows,) or (rows, k)")
        if array.shape[0] != rows:
            raise InvalidInputError(f"table part {name!r} has {array.shape[0]} rows, the others {rows}")
        units += [unit] * array.shape[1]
        blocks.append(array)
    values = np.hstack(blocks) if blocks else np.empty((rows, 0))
    return Table(tuple(names), tuple(units), values)


def fields_summary(record: Any, skip: Sequence[str] = ()) -> dict[str, Any]:
    """The summary of a result dataclass: its fields by name (units: the class's Attributes), minus ``skip``.

    A field that has its own ``summary()`` gives that; a nested dataclass its fields; a path its text; a
    callable is left out (not data). Arrays stay arrays (:func:`selfmotion.io.dumps_json` makes them lists).
    """
    out: dict[str, Any] = {}
    for item in dataclasses.fields(record):
        if item.name in skip:
            continue
        value = getattr(record, item.name)
        if callable(value) and not hasattr(value, "summary"):
            continue
        out[item.name] = _summary_value(value)
    return out


def _summary_value(value: Any) -> Any:
    if hasattr(value, "summary") and callable(value.summary):
        return value.summary()
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return fields_summary(value)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, Mapping):
        return {str(key): _summary_value(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_summary_value(item) for item in value]
    return value


def record_table(record: Any, units: Mapping[str, str]) -> Table:
    """One row of the fields ``units`` names (field -> unit) of a point result: a scalar (``None`` as NaN,
    a bool as 0/1) gives one column, a vector (k,) the columns ``<field>_1 .. <field>_k``."""
    parts: list[tuple[str, str, Any]] = []
    for name, unit in units.items():
        value = getattr(record, name)
        array = np.asarray(np.nan if value is None else value, dtype=float)
        if array.ndim == 0:
            parts.append((name, unit, array))
        elif array.ndim == 1:
            parts.append((f"{name}_", unit, array.reshape(1, -1)))
        else:
            raise InvalidInputError(f"field {name!r} of shape {array.shape} is no column of a one-row table")
    return series_columns(parts, rows=1)


class FieldsSummary:
    """Mixin of a result dataclass whose summary is its fields by name (:func:`fields_summary`; units in its
    Attributes)."""

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)
