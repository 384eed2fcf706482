"""Shared fixtures: the repository's root, and the `ergon` binary the results are compared
with (`ERGON_BIN`, else the debug or release build in the cargo target directory)."""

import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def ergon_bin() -> str:
    given = os.environ.get("ERGON_BIN")
    if given:
        return given
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("debug", "release"):
        exe = target / profile / "ergon"
        if exe.exists():
            return str(exe)
    found = shutil.which("ergon")
    if found:
        return found
    pytest.fail("no `ergon` binary: build it with `cargo build -p ergon-cli` or set ERGON_BIN")
