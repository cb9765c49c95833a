"""Widget wiring: the sliders rebuild the figure from the physics (no browser needed)."""

import re

import matplotlib
import pytest

matplotlib.use("Agg")

from dem_asphalt import widgets  # noqa: E402


def _peak(fig):
    return float(re.search(r"peak ([0-9.eE+-]+) N", fig._suptitle.get_text()).group(1))


def test_explorer_figure_follows_the_loading_rate():
    slow = widgets.explorer_figure(rate_mm_per_s=0.1)
    fast = widgets.explorer_figure(rate_mm_per_s=10.0)
    # faster loading feels more of G0 before relaxation: a larger peak force
    assert _peak(fast) > 1.1 * _peak(slow)


def test_explorers_redraw_on_slider_changes(capsys):
    pytest.importorskip("ipywidgets")
    box = widgets.lee_radok_explorer()
    rate = box.children[0].children[1]
    rate.value = 10.0                        # the observer re-runs the simulation and the figure
    wb = widgets.weibull_explorer()
    wb.children[0].children[1].value = 5.0
    out = capsys.readouterr().out            # outside a kernel the Output prints the figure repr
    assert out.count("Figure") >= 4
