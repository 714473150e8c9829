"""Server settings (pydantic-settings, environment prefix ``DIZZY_``).

Nothing is read at import time: ``Settings()`` is built by the CLI (or a test) and handed to
``create_app``.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

REPO_ROOT = Path(__file__).resolve().parent.parent


class Settings(BaseSettings):
    """Everything the server can be configured with (``DIZZY_DATA_DIR=...`` etc.)."""

    model_config = SettingsConfigDict(env_prefix="DIZZY_", extra="forbid")

    data_dir: Path = Path(".dizzy-data")
    """Where the SQLite database (dizzy.sqlite3) and the log files (logs/*.arrow) live."""
    max_upload_mb: float = Field(256.0, gt=0)
    """Largest accepted upload (and largest decompressed .gz content), MB; larger -> 413."""
    max_line_kb: int = Field(1024, gt=0)
    """Longest accepted line of a text log, kB; a longer line -> 422 before any parsing."""
    sample_logs_dir: Path | None = REPO_ROOT / "sample_logs"
    """Logs loaded (once, idempotently) at start and listed publicly as samples; None: none."""
    web_dist: Path | None = REPO_ROOT / "web" / "dist"
    """The built dashboard (index.html + assets/); served at / when index.html exists."""
    variants_file: Path | None = None
    """Saved custom variants (``dizzy sweep --save-as``) offered next to the presets; None: the
    estimator's default (``$DIZZY_VARIANTS_FILE``, else ~/.config/dizzy/variants.json)."""
    public_listing: bool = True
    """List logs their owners marked public in GET /api/logs (sample logs are always listed)."""
    run_cache_mb: int = Field(128, ge=0)
    """Byte budget of the in-memory LRU of run series (float32, for plotting). 128 MB holds
    ~44 series of a 1-hour 200 Hz log (the plots of 3 variants); a miss recomputes that run
    (~0.2 s). With the defaults a 1-hour log and 7 runs stay under 1 GB of RSS."""
    log_cache_mb: int = Field(256, ge=0)
    """Byte budget of the in-memory LRU of parsed logs (float64, the kernel's input)."""
    response_cache_mb: int = Field(64, ge=0)
    """Byte budget of the LRU of encoded series responses (ids are content hashes)."""
    max_concurrent_runs: int = Field(2, ge=1)
    """Runs computed at once (each holds its ~28 float32 series while it runs: 80 MB at 720 k
    samples); 2 uses both cores of a 2-core machine and keeps a 1-hour log under 1 GB."""
    parse_timeout_s: float = Field(120.0, gt=0)
    """A parse running longer is killed (its child process) and the upload refused (422)."""
    max_series_points: int = Field(20000, ge=2)
    """Upper bound of the max_points query parameter of the series endpoints."""
    max_ui_state_kb: int = Field(16, gt=0)
    """Size cap of a permalink's free-form ``ui`` object (JSON), kB."""
    viewer: bool = True
    """Run the viser 3D viewer in this process (on loopback, relayed at /viser/); off: the
    3D endpoints answer 503. One uvicorn worker runs viser: scenes live in its memory."""
    viewer_port: int = Field(0, ge=0, le=65535)
    """viser's loopback port (0: a free one); only the app's relay talks to it."""
    warmup: bool = True
    """Run the kernel once on a tiny log at start so the first real run pays no JIT load."""

    @property
    def db_path(self) -> Path:
        return self.data_dir / "dizzy.sqlite3"

    @property
    def max_upload_bytes(self) -> int:
        return int(self.max_upload_mb * 1024 * 1024)
