"""Shared fixtures of the Python package's tests (run by CTest: PYTHONPATH points at the build's
python/ folder and G2P_CLI at the gesture2path binary)."""
import os
import subprocess

import pytest

import gesture2path as g2p

CLI = os.environ.get("G2P_CLI", "build/release/src/apps/gesture2path")


def run_cli(*args):
    """Runs the gesture2path CLI; fails the test with its output when it exits non-zero."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert p.returncode == 0, f"{' '.join(args)} failed:\n{p.stdout}\n{p.stderr}"
    return p


@pytest.fixture(scope="module")
def env():
    e = g2p.Env()
    yield e
    e.close()
