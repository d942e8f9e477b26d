"""Fixtures of the traffic tests: an X server for the sumo-gui smoke tests."""

from __future__ import annotations

import os
import shutil
import subprocess
import time

import pytest


@pytest.fixture()
def display(monkeypatch):
    """A private Xvfb display for one test (CI installs Xvfb, `.ci/run`); skip without it."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb)")
    number = 80 + os.getpid() % 19
    server = subprocess.Popen(
        [xvfb, f":{number}", "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(1.0)
    monkeypatch.setenv("DISPLAY", f":{number}")
    yield
    server.terminate()
    server.wait(timeout=10)
