"""Widget wiring: the sliders rebuild the figure from the physics (no browser needed)."""

import re

import matplotlib
import numpy as np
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


def test_the_contact_explorers_hertz_mindlin_peak_is_hertz_by_hand():
    """Bare granite stones (r = 4 mm) pressed to delta - 2t = 0.1 x 2t: F = 4/3 E* sqrt(R*) d^1.5,
    E* = E / (2 (1 - nu^2)), R* = r/2 (the history's peak is a sample point)."""
    from dem_asphalt.materials import Stone

    times, delta, res = widgets.contact_case("Hertz–Mindlin", peak_over_2t=1.1, film_thickness_mm=0.5)
    s = Stone()
    d = 0.1 * 1e-3
    f = 4 / 3 * s.youngs_modulus / (2 * (1 - s.poisson_ratio**2)) * (2e-3) ** 0.5 * d**1.5
    assert widgets.contact_numbers(res)["peak"] == pytest.approx(f, rel=1e-9)
    # below first stone contact the bare stones carry nothing
    assert widgets.contact_numbers(widgets.contact_case("Hertz–Mindlin", peak_over_2t=0.9)[2])["peak"] == 0.0


def test_the_weibull_and_mix_explorers_numbers_by_hand():
    import math

    q = widgets.weibull_case(386.5, 3.87, 4.0, 2000.0)
    sigma = 2000 / 2e-3**2
    assert q["stress"] == pytest.approx(sigma, rel=1e-12)
    assert q["p_f"] == pytest.approx(1 - math.exp(-((sigma / 386.5e6) ** 3.87) * 4e-3**3 / 244e-9), rel=1e-12)
    m = widgets.mix_case("SMA11", 2.0, 6.0, 1.2, 65.0)
    mix = m["mix"]
    v_stones = 4 / 3 * math.pi * float((m["radii"] ** 3).sum())
    # the stones' mass is the coarse share of the aggregate in 1.2 kg of mix (the last stone kept)
    target = 1.2 * 0.94 * (1 - mix.fines_fraction) / mix.stone.density
    assert target <= v_stones < target + 4 / 3 * math.pi * m["radii"].max() ** 3
    shells = 4 / 3 * math.pi * float(((m["radii"] + m["film_thickness"]) ** 3).sum())
    va = 1 - shells / (math.pi / 4 * 0.1**2 * 0.065)
    assert m["air_voids"] == pytest.approx(va, rel=1e-12)
    with pytest.raises(ValueError, match="law"):
        widgets.contact_case("Maxwell")


def test_air_voids_of_several_samples_are_drawn_as_their_mean_with_a_min_max_band():
    from dem_asphalt import viz

    g = [0, 1, 2]
    runs = [[0.30, 0.28, 0.27], [0.32, 0.29, 0.26], [0.31, 0.30, 0.28]]     # three seeds
    ax = viz.air_voids_figure({"SMA11 6 %": (g, runs)}).axes[0]
    # changes in %-points: (0, -2, -3), (0, -3, -6), (0, -1, -3): mean (0, -2, -4), band -6..0
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [0.0, -2.0, -4.0], atol=1e-12)
    assert "mean of 3" in ax.lines[0].get_label()
    band = ax.collections[0].get_paths()[0].vertices[:, 1]
    assert band.min() == pytest.approx(-6.0) and band.max() == pytest.approx(0.0)
    # one sample: one line through its own changes, no band
    ax1 = viz.air_voids_figure({"one": (g, runs[0])}).axes[0]
    np.testing.assert_allclose(ax1.lines[0].get_ydata(), [0.0, -2.0, -3.0], atol=1e-12)
    assert not ax1.collections


def test_cft_curves_of_several_samples_share_one_colour_and_one_legend_entry():
    from dem_asphalt import viz

    d = [0.0, 1e-3, 2e-3]
    seeds = [(d, [0.0, 1e3, 2e3], [0.0, 0.0, 1e-4]), (d, [0.0, 3e3, 9e3], [0.0, -1e-4, -2e-4])]
    fig = viz.cft_figure({"4 %": seeds, "6 %": (d, [0.0, 5e2, 1e3], [0.0, 0.0, 0.0])})
    a, b = fig.axes
    assert len(a.lines) == 3 and len(b.lines) == 3
    np.testing.assert_allclose(a.lines[1].get_ydata(), [0.0, 3.0, 9.0])          # kPa
    np.testing.assert_allclose(b.lines[1].get_ydata(), [0.0, -0.1, -0.2])        # mm
    assert a.lines[0].get_color() == a.lines[1].get_color() != a.lines[2].get_color()
    assert [t.get_text() for t in a.get_legend().get_texts()] == ["4 % (2 samples)", "6 %"]
