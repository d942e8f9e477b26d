"""Fixtures shared by the studies' tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def sumo_cache(tmp_path_factory: pytest.TempPathFactory):
    """One road-network cache per test module, seen by every process it starts (environment)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ACC_SUMO_CACHE", str(tmp_path_factory.mktemp("acc_sumo_cache")))
        yield
