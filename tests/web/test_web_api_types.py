"""The dashboard's hand-written API types (web/src/api/types.ts) match the server's OpenAPI.

Every TypeScript interface tagged ``/** @schema Name */`` must list exactly the properties of
``components.schemas.Name`` of ``create_app().openapi()``. The TS side may add documented
extras only through ``extends`` (``LogCreated extends LogInfo``), which are followed.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from server.app import create_app
from server.config import Settings

TYPES_TS = Path(__file__).resolve().parents[2] / "web" / "src" / "api" / "types.ts"
_IFACE = re.compile(
    r"/\*\* @schema (\w+) \*/\s*export interface (\w+)(?: extends (\w+))? \{(.*?)\n\}", re.S
)
_ANY_IFACE = re.compile(r"export interface (\w+)(?: extends (\w+))? \{(.*?)\n\}", re.S)
_FIELD = re.compile(r"^\s{2}(\w+)\??:", re.M)


def _ts_interfaces() -> dict[str, tuple[str | None, set[str]]]:
    text = TYPES_TS.read_text()
    return {
        name: (parent, set(_FIELD.findall(body))) for name, parent, body in _ANY_IFACE.findall(text)
    }


def _fields(name: str, ifaces: dict[str, tuple[str | None, set[str]]]) -> set[str]:
    parent, own = ifaces[name]
    return own | (_fields(parent, ifaces) if parent else set())


def _tagged() -> list[tuple[str, str]]:
    return [(schema, iface) for schema, iface, _, _ in _IFACE.findall(TYPES_TS.read_text())]


@pytest.fixture(scope="module")
def schemas(tmp_path_factory: pytest.TempPathFactory) -> dict:
    settings = Settings(data_dir=tmp_path_factory.mktemp("d"), sample_logs_dir=None, web_dist=None)
    return create_app(settings).openapi()["components"]["schemas"]


def test_types_are_tagged() -> None:
    assert len(_tagged()) >= 10


@pytest.mark.parametrize(("schema", "iface"), _tagged())
def test_interface_matches_schema(schema: str, iface: str, schemas: dict) -> None:
    assert schema in schemas, f"server schema {schema} is gone; update web/src/api/types.ts"
    server = set(schemas[schema]["properties"])
    web = _fields(iface, _ts_interfaces())
    assert web == server, (
        f"web/src/api/types.ts {iface} vs server {schema}: "
        f"missing in web {sorted(server - web)}, unknown to server {sorted(web - server)}"
    )
