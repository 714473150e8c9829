"""What every importer needs before it parses: the bytes of a source, and a CSV read as
strings whose tokenizer errors name the file line."""

from __future__ import annotations

import io
import re
from pathlib import Path
from typing import IO

import pandas as pd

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
            raise LogFormatError(
                f"expected {want} fields, found {saw}", line=skiprows + line
            ) from None
        raise LogFormatError(f"malformed CSV: {exc}".replace("\n", " ")) from None
