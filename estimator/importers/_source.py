"""What every importer needs before it parses: the bytes of a source, and a CSV read as
strings whose tokenizer errors name the file line."""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import IO

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pacsv

from estimator.errors import LogFormatError

Source = str | Path | bytes | bytearray | memoryview | IO[bytes]
_FIELDS = re.compile(r"Expected (\d+) fields in line (\d+), saw (\d+)")


def source_bytes(source: Source) -> tuple[bytes, str]:
    """The content of a path, bytes or binary file object, and its file name ("" if none).

    Raises:
        LogFormatError: the path cannot be read.
    """
    if isinstance(source, (str, Path)):
        path = Path(source)
        try:
            return path.read_bytes(), path.name
        except OSError as exc:
            raise LogFormatError(f"cannot read {path.name!r}: {exc.strerror or exc}") from None
    if isinstance(source, (bytes, bytearray, memoryview)):
        return bytes(source), ""
    return source.read(), Path(str(getattr(source, "name", "") or "")).name


def decode_text(data: bytes, what: str = "a CSV log") -> str:
    """UTF-8 text of a text log (a BOM is dropped).

    Raises:
        LogFormatError: invalid UTF-8 or a NUL byte, naming the line where it starts.
    """
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise LogFormatError("not UTF-8 text (binary data?)", line=line) from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise LogFormatError(f"NUL byte: this is binary data, not {what}", line=line)
    return text


def read_string_table(
    text: str, *, skiprows: int, sep: str = ",", skip_blank_lines: bool = True
) -> pd.DataFrame:
    """``text`` after ``skiprows`` lines as a table of strings (empty cells NaN).

    Raises:
        LogFormatError: a row with the wrong number of fields (naming its file line), or
            any other tokenizer failure.
    """
    try:
        return pd.read_csv(
            io.StringIO(text),
            skiprows=skiprows,
            sep=sep,
            dtype=str,
            skipinitialspace=True,
            keep_default_na=False,
            na_values=[""],
            skip_blank_lines=skip_blank_lines,
        )
    except pd.errors.ParserError as exc:
        found = _FIELDS.search(str(exc))
        if found:
            want, line, saw = (int(x) for x in found.groups())
            # pandas counts the file's lines, the skipped ones included
            raise LogFormatError(f"expected {want} fields, found {saw}", line=line) from None
        raise LogFormatError(f"malformed CSV: {exc}".replace("\n", " ")) from None


def read_float_table(
    body: bytes | memoryview, names: list[str], *, sep: str = ","
) -> dict[str, np.ndarray] | None:
    """The fast path of a numeric CSV: the rows after the header (``body``) as float64
    columns named ``names`` (empty cells NaN), parsed by Arrow's multi-threaded reader.

    ``None`` whenever the rows are not plainly well formed (a non-number, a literal NaN, a
    short or long row, padded cells, duplicate or empty names ...), so that the caller's
    string-table path can find the problem and name its line and column.
    """
    if len(set(names)) != len(names) or "" in names:
        return None
    try:
        table = pacsv.read_csv(
            pa.py_buffer(body),
            read_options=pacsv.ReadOptions(column_names=names, block_size=4 << 20),
            parse_options=pacsv.ParseOptions(delimiter=sep),
            convert_options=pacsv.ConvertOptions(
                column_types={n: pa.float64() for n in names}, null_values=[""],
                strings_can_be_null=False, quoted_strings_can_be_null=False,
            ),
        )  # fmt: skip
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        return None
    columns = {}
    for name in names:
        col = table.column(name)
        if pc.any(pc.is_nan(col)).as_py():  # a literal NaN cell: an error, not an empty cell
            return None
        columns[name] = col.to_numpy(zero_copy_only=False).astype(np.float64, copy=False)
    return columns
