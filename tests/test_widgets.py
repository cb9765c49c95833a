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


def test_a_figure_shows_as_a_picture_in_a_kernel_without_matplotlib_inline():
    # a fresh IPython shell that never ran %matplotlib inline: a bare Figure has only a text repr
    # until viz registers its PNG formatter (it does so when imported inside IPython)
    from IPython.core.interactiveshell import InteractiveShell

    from dem_asphalt import viz
    from dem_asphalt.fracture import WeibullStrength

    shell = InteractiveShell.instance()
    viz._show_figures_in_ipython()
    data, _ = shell.display_formatter.format(viz.weibull_figure(WeibullStrength()))
    assert "image/png" in data and data["image/png"][:8] == b"\x89PNG\r\n\x1a\n"


def test_every_explorer_starts_at_a_value_its_slider_can_hold():
    """A slider snaps its value to min + k step in the browser: a default off that grid (the
    paper's sigma0 = 386.5 MPa on a 10 MPa grid, seen) would be changed without a word."""
    pytest.importorskip("ipywidgets")
    import math

    import ipywidgets as w

    def sliders(box):
        for c in getattr(box, "children", ()):
            if isinstance(c, w.FloatLogSlider):
                yield c, math.log(c.value, c.base)
            elif isinstance(c, (w.FloatSlider, w.IntSlider)):
                yield c, c.value
            else:
                yield from sliders(c)

    found = 0
    for make in (widgets.contact_explorer, widgets.weibull_explorer, widgets.mix_explorer,
                 widgets.lee_radok_explorer):
        for s, value in sliders(make()):
            k = (value - s.min) / s.step
            assert abs(k - round(k)) < 1e-9, (s.description, s.value, s.min, s.step)
            found += 1
    assert found >= 15
