"""Golden regressions: key metrics of every shipped scenario and controller (default sensors).

A failure names the scenario, controller, metric, fresh value and allowed band. After an
intended behaviour change, regenerate with ``pytest tests/test_golden.py --update-golden`` and
commit ``tests/golden/metrics.json`` with the change that explains it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from shipped_runs import SHIPPED, shipped_run

GOLDEN = Path(__file__).parent / "golden"
METRICS_FILE = GOLDEN / "metrics.json"
TOLERANCES = {
    key: value
    for key, value in json.loads((GOLDEN / "tolerances.json").read_text()).items()
    if not key.startswith("_")
}
CONTROLLERS = ("lqr", "constant", "dynamic")
CASES = [
    (f"{path.parent.name}/{path.name}", controller)
    for path in SHIPPED
    for controller in CONTROLLERS
]


def _key_metrics(relative: str, controller: str) -> dict:
    metrics = shipped_run(relative, controller, "fusion").metrics
    return {key: metrics[key] for key in TOLERANCES}


def within_band(golden, fresh, band: dict) -> bool:
    """``|fresh - golden| <= abs + rel |golden|``; booleans and None must match exactly."""
    if isinstance(golden, bool) or golden is None or fresh is None:
        return golden == fresh
    return abs(fresh - golden) <= band["abs"] + band["rel"] * abs(golden)


@pytest.mark.parametrize(
    ("relative", "controller"), CASES, ids=[f"{r.split('/')[1][:-5]}-{c}" for r, c in CASES]
)
def test_metrics_match_golden(relative, controller, update_golden):
    fresh = _key_metrics(relative, controller)
    if update_golden:
        stored = json.loads(METRICS_FILE.read_text()) if METRICS_FILE.exists() else {}
        stored.setdefault(relative, {})[controller] = fresh
        METRICS_FILE.write_text(json.dumps(stored, indent=2, sort_keys=True) + "\n")
        pytest.skip("golden metrics updated")
    golden = json.loads(METRICS_FILE.read_text())[relative][controller]
    problems = [
        f"{relative} / {controller} / {key}: {fresh[key]!r}, golden {golden[key]!r} "
        f"+- {band['abs']} + {band['rel']:.1%}"
        for key, band in TOLERANCES.items()
        if not within_band(golden[key], fresh[key], band)
    ]
    assert not problems, "\n".join(problems)


def test_band_logic():
    band = {"abs": 0.05, "rel": 0.01}
    assert within_band(10.0, 10.14, band) and not within_band(10.0, 10.16, band)
    assert within_band(False, False, band) and not within_band(False, True, band)
    assert within_band(None, None, band) and not within_band(None, 1.0, band)
