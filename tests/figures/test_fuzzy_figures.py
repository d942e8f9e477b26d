"""Fuzzy scheduler figures (paper Fig. 3 and 4) are written as PNGs."""

from __future__ import annotations

import pytest

from acc_sumo.figures.fuzzy import plot_membership_functions, plot_output_surfaces

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("plot", "kwargs"),
    [(plot_membership_functions, {}), (plot_output_surfaces, {"grid": 21})],
    ids=["membership", "surfaces"],
)
def test_writes_a_png(tmp_path, plot, kwargs):
    target = tmp_path / "nested" / "figure.png"
    path = plot(target, **kwargs)
    assert path == target
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert 20_000 < len(data) < 5_000_000
    width = int.from_bytes(data[16:20], "big")
    height = int.from_bytes(data[20:24], "big")
    assert width >= 800 and height >= 400, (width, height)
