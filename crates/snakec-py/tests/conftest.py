"""Shared fixtures: the repository root, the CLI binary to compare against, and the
example designs."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
DESIGNS = ROOT / "designs"


def cli_binary() -> Path:
    """The release `snakec` binary the test command builds before pytest."""
    b = Path(os.environ.get("SNAKEC_BIN", ROOT / "target" / "release" / "snakec"))
    if not b.exists():
        pytest.fail(f"{b} is missing: run `cargo build --release` first (scripts/test.sh does)")
    return b


def run_cli(*args, cwd=None, check=True) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli_binary()), *map(str, args)], cwd=cwd, capture_output=True, text=True, check=check)


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def designs() -> Path:
    return DESIGNS
