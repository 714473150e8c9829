"""Sample logs: every supported file of ``sample_logs_dir``, imported once and listed publicly."""

from __future__ import annotations

import logging
from pathlib import Path

from estimator.errors import DizzyError
from server.config import Settings
from server.errors import RequestInputError
from server.ingest import content_from_sink, ingest
from server.storage import Store
from server.upload import CHUNK, ContentSink

logger = logging.getLogger(__name__)

SAMPLE_SUFFIXES = {".csv", ".gz", ".hdf5", ".h5", ".ulg", ".txt", ".log", ".npz"}


def sample_files(directory: Path) -> list[Path]:
    return sorted(
        p
        for p in directory.iterdir()
        if p.is_file()
        and p.suffix.lower() in SAMPLE_SUFFIXES
        and not p.name.upper().startswith(("LICENSE", "README", "."))
    )


def load_samples(store: Store, settings: Settings) -> int:
    """Import the sample logs not stored yet (idempotent); return how many were added.

    A sample that fails to import is reported in the server log and skipped.
    """
    directory = settings.sample_logs_dir
    if directory is None or not directory.is_dir():
        return 0
    added = 0
    limit, max_line = settings.max_upload_bytes, settings.max_line_kb * 1024
    for path in sample_files(directory):
        tmp = store.temp_path(".sample")
        try:
            sink = ContentSink(tmp, limit=limit, max_line=max_line)
            with open(path, "rb") as fh:
                while chunk := fh.read(CHUNK):
                    sink.write(chunk)
            sink.close()
            content = content_from_sink(
                sink, path.name, tmp=tmp.with_suffix(".gunzip"), limit=limit, max_line=max_line
            )
            result = ingest(
                store, content, name=path.name, public=True, sample=True, mapping=None,
                max_line=max_line, parse_timeout_s=settings.parse_timeout_s,
            )  # fmt: skip
            if result.created:
                added += 1
            elif not result.record.sample:
                store.mark_sample(result.record.id)
        except (DizzyError, RequestInputError) as exc:
            logger.warning("sample log %s skipped: %s", path.name, exc)
        finally:
            for p in (tmp, tmp.with_suffix(".gunzip")):
                p.unlink(missing_ok=True)
    if added:
        logger.info("loaded %d sample log(s) from %s", added, directory)
    return added
