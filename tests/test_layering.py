"""The one-way arrows: web -> server (HTTP) -> estimator. Checked on the import statements."""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ESTIMATOR_MAY_IMPORT = {
    "numpy",
    "numba",
    "pandas",
    "pydantic",
    "h5py",
    "pyulog",
    "pyarrow",
    "vqf",
    "imufusion",
    "dask",
    "tqdm",
    "matplotlib",
    "estimator",
}
ESTIMATOR_NEVER = {"server", "fastapi", "starlette", "uvicorn", "viser"}


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_estimator_never_imports_the_server_side() -> None:
    import sys

    stdlib = set(sys.stdlib_module_names)
    for path in sorted((REPO / "estimator").rglob("*.py")):
        found = imports_of(path)
        wrong = found & ESTIMATOR_NEVER
        assert not wrong, f"{path.relative_to(REPO)} imports {sorted(wrong)}: estimator must not"
        unexpected = found - stdlib - ESTIMATOR_MAY_IMPORT - {"__future__"}
        assert not unexpected, f"{path.relative_to(REPO)} imports {sorted(unexpected)}"


def test_server_does_not_reimplement_the_kernel() -> None:
    for path in sorted((REPO / "server").rglob("*.py")):
        assert "numba" not in imports_of(path), (
            f"{path.relative_to(REPO)}: estimator math stays in estimator/"
        )
