"""Shared fixtures of the Python suite: paths from CTest's environment, scratch directories in
the build tree (TEST_TMPDIR), the C++ CLI."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("EVADE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BIN_DIR = pathlib.Path(os.environ.get("EVADE_BIN_DIR", SOURCE_DIR / "build" / "bin"))
SHIPPED_POLICY = SOURCE_DIR / "models" / "policy.safetensors"


@pytest.fixture
def tmp_dir(tmp_path_factory, request):
    base = os.environ.get("TEST_TMPDIR")
    if base:
        path = pathlib.Path(base) / ("pytest_" + request.node.name.replace("[", "_").replace("]", ""))
        path.mkdir(parents=True, exist_ok=True)
        for child in path.iterdir():
            if child.is_file():
                child.unlink()
        return path
    return tmp_path_factory.mktemp("evade")


def run_cli(*args, check=True):
    """Runs build/bin/evade with args; returns the CompletedProcess."""
    proc = subprocess.run([str(BIN_DIR / "evade"), *map(str, args)], capture_output=True,
                          text=True, timeout=600)
    if check and proc.returncode != 0:
        raise AssertionError(f"evade {' '.join(map(str, args))} failed: {proc.stderr}")
    return proc
