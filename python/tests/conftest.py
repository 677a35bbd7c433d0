"""Shared paths: the repository's test data and the fsid binary the CLI comparisons run."""

import os
import pathlib
import shutil

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"


@pytest.fixture(scope="session")
def fsid_bin():
    """The CLI to compare with: $FSID_BIN, else target/debug/fsid, else `fsid` on PATH."""
    candidates = [os.environ.get("FSID_BIN")]
    target = os.environ.get("CARGO_TARGET_DIR", str(REPO / "target"))
    candidates.append(os.path.join(target, "debug", "fsid"))
    candidates.append(shutil.which("fsid"))
    for c in candidates:
        if c and os.path.isfile(c):
            return os.path.abspath(c)  # tests run it from their own folders
    pytest.fail("no fsid binary: build it (cargo build) or set FSID_BIN")
