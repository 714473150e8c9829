"""Saved custom variants: named parameter sets (e.g. a sweep's best) in a small JSON file.

The file is ``{"version": 1, "variants": {name: {kind, base, params, description, created,
source}}}``. Its path is, in order: an explicit argument, the ``DIZZY_VARIANTS_FILE``
environment variable (read at call time, never at import), ``~/.config/dizzy/variants.json``.
Writes are atomic (a temporary file in the same folder, then ``os.replace``), so a crash never
leaves half a file; concurrent writers are last-one-wins per file.

Names may not shadow a DCM preset or a peer; this module stores and checks names only, the
parameters are validated by ``estimator.variants`` before they are saved and when they are used.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from estimator.errors import ParamError
from estimator.presets import PRESETS

ENV_VAR = "DIZZY_VARIANTS_FILE"
FILE_VERSION = 1
PEER_NAMES = ("vqf", "vqf_offline", "fusion")
"""The peers' variant names (reserved, as the presets are)."""
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class CustomVariant:
    """One saved variant.

    Attributes:
        name: its name (what ``--variant`` takes).
        kind: ``dcm``, ``vqf``, ``vqf_offline`` or ``fusion``.
        base: the preset or peer it was derived from.
        params: the complete parameter set (name -> JSON value).
        description: one line for the variant list.
        created: ISO 8601 UTC time of saving.
        source: where it came from (e.g. the sweep's command, metric and score).
    """

    name: str
    kind: str
    base: str
    params: dict[str, Any]
    description: str = ""
    created: str = ""
    source: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def variants_path(path: str | Path | None = None) -> Path:
    """The custom variants file: ``path``, else ``$DIZZY_VARIANTS_FILE``, else the default."""
    if path is not None:
        return Path(path)
    env = os.environ.get(ENV_VAR)
    if env:
        return Path(env)
    return Path.home() / ".config" / "dizzy" / "variants.json"


def check_name(name: str) -> None:
    """Raise ``ParamError(field="name")`` unless ``name`` is a fresh, well-formed variant name."""
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ParamError(
            f"variant name must be a letter then up to 63 letters, digits, '_', '.', '-'; got {name!r}",
            field="name",
        )
    if name in PRESETS or name in PEER_NAMES:
        raise ParamError(f"variant name {name!r} is a built-in variant's name", field="name")


def _read(path: Path) -> dict[str, Any]:
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ParamError(
            f"custom variants file {path}: not valid JSON ({exc})", field="variants_file"
        ) from None
    variants = data.get("variants") if isinstance(data, dict) else None
    if not isinstance(variants, dict):
        raise ParamError(
            f"custom variants file {path}: no 'variants' object", field="variants_file"
        )
    return variants


def load_custom_variants(path: str | Path | None = None) -> dict[str, CustomVariant]:
    """Every saved variant by name (empty when the file does not exist).

    Raises:
        ParamError: the file is not a variants file (field ``variants_file``).
    """
    p = variants_path(path)
    out: dict[str, CustomVariant] = {}
    for name, entry in _read(p).items():
        try:
            out[name] = CustomVariant(
                name=name,
                kind=str(entry["kind"]),
                base=str(entry.get("base", entry["kind"])),
                params=dict(entry["params"]),
                description=str(entry.get("description", "")),
                created=str(entry.get("created", "")),
                source=dict(entry.get("source", {})),
            )
        except (KeyError, TypeError, ValueError):
            raise ParamError(
                f"custom variants file {p}: entry {name!r} lacks kind/params", field="variants_file"
            ) from None
    return out


def _write(path: Path, variants: dict[str, CustomVariant]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    body = {
        "version": FILE_VERSION,
        "variants": {name: {k: v for k, v in var.to_dict().items() if k != "name"}
                     for name, var in sorted(variants.items())},
    }  # fmt: skip
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(body, f, indent=2, sort_keys=False)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_custom_variant(
    variant: CustomVariant, *, path: str | Path | None = None, overwrite: bool = True
) -> CustomVariant:
    """Add or replace ``variant`` in the file (atomically); returns it with ``created`` set.

    Raises:
        ParamError: bad or reserved name (field ``name``), or the name exists and not ``overwrite``.
    """
    check_name(variant.name)
    p = variants_path(path)
    current = load_custom_variants(p)
    if variant.name in current and not overwrite:
        raise ParamError(f"custom variant {variant.name!r} already exists", field="name")
    created = variant.created or datetime.now(UTC).isoformat(timespec="seconds")
    saved = CustomVariant(**{**variant.to_dict(), "created": created})
    current[variant.name] = saved
    _write(p, current)
    return saved


def delete_custom_variant(name: str, *, path: str | Path | None = None) -> bool:
    """Remove ``name`` from the file; False when it was not there."""
    p = variants_path(path)
    current = load_custom_variants(p)
    if name not in current:
        return False
    del current[name]
    _write(p, current)
    return True
