"""The dispatcher ``estimator.importers.read_log``: detection order, errors, no raw exceptions."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from importer_checks import FIXTURES

from estimator.errors import LogFormatError, UnknownFormatError
from estimator.importers import FORMATS, detect_format, dizzy_csv, generic_csv, read_log

DIZZY = b"# gyro_units: rad/s\nt,gx,gy,gz,ax,ay,az\n0,0,0,0,0,0,-1\n0.1,0,0,0,0,0,-1\n"
GENERIC = b"time,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z\n0,0,0,0,0,0,-1\n0.1,0,0,0,0,0,-1\n"


def test_every_format_has_the_one_signature() -> None:
    assert set(FORMATS) == {
        "dizzy_csv",
        "openlog_csv",
        "generic_csv",
        "ulog",
        "broad",
        "matrixpilot_f2",
        "npz",
    }
    for module in FORMATS.values():
        assert callable(module.sniff) and callable(module.read)


@pytest.mark.parametrize(
    ("head", "filename", "expected"),
    [
        (DIZZY, "a.csv", "dizzy_csv"),
        (DIZZY, None, "dizzy_csv"),
        (GENERIC, "a.csv", "generic_csv"),
        (GENERIC, "a.txt", "generic_csv"),
        (b"ULog\x01\x12\x35" + b"\0" * 9, None, "ulog"),
        (b"\x89HDF\r\n\x1a\n" + b"\0" * 8, "x.bin", "broad"),
        (b"F14:X=1:\r\nF2:T1:S000:", "LOG00012.TXT", "matrixpilot_f2"),
        (b"garbage", "x.ulg", "ulog"),  # single binary candidate: its reader reports the problem
    ],
)
def test_detect_format(head: bytes, filename: str | None, expected: str) -> None:
    assert detect_format(head, filename) == expected


def test_unknown_lists_what_was_tried() -> None:
    with pytest.raises(UnknownFormatError) as err:
        detect_format(b"\x00\x01\x02\x03binary", "x.dat")
    message = str(err.value)
    assert all(name in message for name in FORMATS) and "binary data" in message


def test_unknown_csv_extension_lists_candidates() -> None:
    with pytest.raises(UnknownFormatError, match="extension '.csv'.*dizzy_csv, generic_csv"):
        read_log(b"a,b\n1,2\n", filename="x.csv")


def test_sources_path_bytes_fileobj(tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    path.write_bytes(GENERIC)
    for source in (path, str(path), GENERIC, io.BytesIO(GENERIC)):
        log = read_log(source)
        assert log.meta["format"] == "generic_csv" and log.n_samples == 2
    assert read_log(GENERIC, filename="up.csv").meta["name"] == "up.csv"


def test_mapping_forces_generic_csv_for_unrecognised_tables() -> None:
    log = read_log(
        b"a,b,c,d,e,f,g\n0,1,2,3,0,0,-1\n1,1,2,3,0,0,-1\n",
        mapping={
            "t": "a",
            "gyro": ["b", "c", "d"],
            "accel": ["e", "f", "g"],
            "gyro_unit": "rad/s",
            "accel_unit": "g",
            "t_unit": "s",
        },
    )
    assert log.meta["format"] == "generic_csv"


def test_explicit_format_and_openlog_alias() -> None:
    log = read_log(DIZZY, format="openlog_csv")
    assert log.meta["format"] == "openlog_csv" and log.n_samples == 2
    with pytest.raises(UnknownFormatError, match="unknown format 'nope'"):
        read_log(DIZZY, format="nope")


def test_empty_missing_and_junk() -> None:
    with pytest.raises(LogFormatError, match="empty"):
        read_log(b"")
    with pytest.raises(LogFormatError, match="cannot read"):
        read_log(Path("/nonexistent/x.csv"))
    with pytest.raises(UnknownFormatError, match="binary data"):
        read_log(bytes(range(256)) * 8)


def test_raw_parser_exception_becomes_log_format_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def boom(source: object, *, mapping: object = None) -> None:
        raise KeyError("column vanished")

    monkeypatch.setattr(generic_csv, "read", boom)
    with pytest.raises(LogFormatError, match="generic_csv: could not parse.*KeyError"):
        read_log(GENERIC, filename="a.csv")


def test_canonical_file_keeps_format_name() -> None:
    assert read_log(DIZZY, filename="a.csv").meta["format"] == "dizzy_csv"
    assert dizzy_csv.sniff(DIZZY) and not generic_csv.sniff(b"a,b\n")


def test_f2_fixture_dispatches_by_sniff() -> None:
    data = (FIXTURES / "matrixpilot_f2_spin.txt").read_bytes()
    assert read_log(data).meta["format"] == "matrixpilot_f2"
