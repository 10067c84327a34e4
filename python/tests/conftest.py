# Shared fixtures of the Python tests: where the sources and the maherp tool are, compiled tables
# of the bundled tasks, and a helper that runs the tool.
import os
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("MAHERP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD_DIR = Path(os.environ.get("MAHERP_BUILD_DIR", SOURCE_DIR / "build" / "dev"))
TASKS = SOURCE_DIR / "tasks"

sys.path.insert(0, str(BUILD_DIR / "python"))
import maherp  # noqa: E402


@pytest.fixture(scope="session")
def cli():
    """Runs the maherp tool; skips the test where it is not built."""
    exe = BUILD_DIR / "cli" / "maherp"
    if not exe.exists():
        pytest.skip(f"{exe} is not built")

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"maherp {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def coffee():
    return maherp.compile(TASKS / "coffee.task")


@pytest.fixture(scope="session")
def reaching():
    return maherp.compile(TASKS / "reaching.task")
