"""The per-pose table of a sweep as files: ``poses.parquet`` and ``poses.csv``.

Both files are written from one Arrow table made from the sweep's columns,
without a pandas DataFrame.  The Parquet file holds the columns with the
types pandas gives them (int64, float64, bool, large string), NaN stored as
null, snappy compression (text columns dictionary-encoded, the others
plain); ``pandas.read_parquet`` gives back ``SweepResult.table()``.

The CSV file, one header line then one line per pose:

- column names, comma-separated, unquoted;
- integers as integers; floats as the shortest decimal text that reads back
  as the same float64 (``0.1``, ``1534.4340568979758``, ``1e-7``, ``inf``,
  ``-inf``), so that the CSV carries the Parquet table's values exactly;
  NaN as an empty field;
- booleans as ``True`` and ``False``, status labels as they are, unquoted.

``pyarrow.csv.read_csv`` and ``pandas.read_csv`` (pandas 3; with pandas 2,
``float_precision="round_trip"``) read the floats back exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .._files import atomic_path

__all__ = ["arrow_table", "label_codes", "write_parquet", "write_csv"]


def arrow_table(columns: dict[str, np.ndarray]):
    """The per-pose columns as a :class:`pyarrow.Table`, in their order.

    Floats keep NaN as null (as pandas writes a DataFrame to Parquet), text
    columns are large strings (as pandas 3 writes them).  Numbers are shared
    with the numpy arrays, not copied.
    """
    import pyarrow as pa

    names, arrays = [], []
    for name, values in columns.items():
        names.append(name)
        arrays.append(_arrow_array(np.asarray(values)))
    return pa.Table.from_arrays(arrays, names=names)


#: a text column with more distinct labels than this is coded by sorting it
_FEW_LABELS = 16


def label_codes(values: np.ndarray) -> tuple[list[str], np.ndarray]:
    """The distinct labels of a text column, sorted, and the index (int32) of
    each row's label among them: ``np.unique(values, return_inverse=True)``.

    A sweep's status column holds a few labels: it is compared with each
    label (a few passes over the column) rather than sorted, which costs
    ten times as long for 10^5 rows.
    """
    values = np.asarray(values)
    if values.dtype.kind != "U":
        values = values.astype(str)
    found: list = []
    rest = values
    while rest.size and len(found) <= _FEW_LABELS:
        found.append(rest[0])
        rest = rest[rest != rest[0]]
    if rest.size:
        distinct, inverse = np.unique(values, return_inverse=True)
        return [str(w) for w in distinct], inverse.astype(np.int32).reshape(-1)
    labels = sorted(found)
    codes = np.empty(values.shape[0], dtype=np.int32)
    for i, label in enumerate(labels):
        codes[values == label] = i
    return [str(w) for w in labels], codes


# The arrays are made from their buffers: pyarrow.array() imports pandas, to
# look for pandas objects in what it is given, which the report's first run
# would pay for.
def _arrow_array(values: np.ndarray):
    import pyarrow as pa

    n = len(values)
    if values.dtype.kind == "b":
        return pa.Array.from_buffers(pa.bool_(), n, [None, pa.py_buffer(np.packbits(values, bitorder="little"))])
    if values.dtype.kind in "US":
        labels, codes = label_codes(values)
        indices = pa.Array.from_buffers(pa.int32(), n, [None, pa.py_buffer(codes)])
        return pa.DictionaryArray.from_arrays(indices, _strings(labels)).cast(pa.large_string())
    if values.dtype.kind in "iuf":
        values = np.ascontiguousarray(values, dtype=values.dtype.newbyteorder("="))
        validity, nulls = None, 0
        if values.dtype.kind == "f":
            valid = ~np.isnan(values)
            nulls = n - int(np.count_nonzero(valid))
            if nulls:
                validity = pa.py_buffer(np.packbits(valid, bitorder="little"))
        return pa.Array.from_buffers(pa.from_numpy_dtype(values.dtype), n, [validity, pa.py_buffer(values)],
                                     null_count=nulls)
    return pa.array(values)


def _strings(words: list[str]):
    """A small Arrow string array, from its buffers (see above)."""
    import pyarrow as pa

    data = [w.encode("utf-8") for w in words]
    offsets = np.concatenate([[0], np.cumsum([len(d) for d in data])]).astype(np.int32)
    return pa.Array.from_buffers(pa.string(), len(data), [None, pa.py_buffer(offsets), pa.py_buffer(b"".join(data))])


def write_parquet(table, path: str | Path) -> Path:
    """Write an Arrow table to ``path`` as Parquet (snappy), atomically.

    Only text columns are dictionary-encoded: with Arrow's default, every
    column, the sweep's floats (distinct values, which a dictionary does not
    shorten) make a larger file, written more slowly.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    text = [f.name for f in table.schema if pa.types.is_string(f.type) or pa.types.is_large_string(f.type)]
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="snappy", use_dictionary=text)
    return Path(path)


def _csv_view(table):
    """The table as the CSV shows it: booleans as the words ``True``/``False``."""
    import pyarrow as pa
    import pyarrow.compute as pc

    words = _strings(["False", "True"])
    out = table
    for i, field in enumerate(table.schema):
        if pa.types.is_boolean(field.type):
            column = table.column(i).combine_chunks()
            codes = pc.cast(column, pa.int8())
            out = out.set_column(i, field.name, pa.DictionaryArray.from_arrays(codes, words))
    return out


def write_csv(table, path: str | Path) -> Path:
    """Write an Arrow table to ``path`` as CSV (format in the module notes), atomically.

    Raises
    ------
    pyarrow.ArrowInvalid
        A text value holds a comma, a quote or a line break (values are
        written unquoted; the sweep's status labels never hold one).
    """
    import pyarrow as pa
    import pyarrow.csv as pcsv

    header = (",".join(table.column_names) + "\n").encode("utf-8")
    options = pcsv.WriteOptions(include_header=False, quoting_style="none")
    with atomic_path(path) as tmp:
        with pa.OSFile(str(tmp), "wb") as sink:
            # Arrow quotes the names in a header of its own; the file's header is unquoted
            sink.write(header)
            pcsv.write_csv(_csv_view(table), sink, options)
    return Path(path)
