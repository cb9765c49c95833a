"""The figures of an ensemble (dem_asphalt.viz): what they draw, read back from the artists."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from dem_asphalt import viz  # noqa: E402


def test_a_force_distribution_is_drawn_as_the_cumulative_fraction_of_its_sorted_values():
    # the stone-stone forces followed by the stone-wall ones (each ascending, together not: the
    # order the study's records are joined in): the curve is the empirical CDF of all five
    fig = viz.force_distribution_figure({"film": np.array([1e6, 4e6, 5e6, 2e6, 3e6])})
    (line,) = fig.axes[0].get_lines()
    np.testing.assert_array_equal(line.get_xdata(), [1, 2, 3, 4, 5])
    np.testing.assert_array_equal(line.get_ydata(), [0.2, 0.4, 0.6, 0.8, 1.0])


def test_an_ensemble_figure_draws_each_configuration_in_one_colour_with_one_legend_entry():
    seeds = [np.array([1e6, 2e6]), np.array([3e6, 1e6, 2e6]), np.array([5e6])]
    fig = viz.force_distribution_figure({"film": seeds, "Burgers": [np.array([2e6])] * 2})
    lines = fig.axes[0].get_lines()
    assert len(lines) == 5
    assert len({ln.get_color() for ln in lines[:3]}) == 1 and lines[3].get_color() != lines[0].get_color()
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == \
        ["film (3 samples)", "Burgers (2 samples)"]
    creep = viz.creep_figure({"film": [([0, 1], [0.0, 0.01]), ([0, 1], [0.0, 0.02])],
                              "one": ([0, 1], [0, 0.03])})
    ys = [list(ln.get_ydata()) for ln in creep.axes[0].get_lines()]
    assert ys == [[0.0, 1.0], [0.0, 2.0], [0.0, 3.0]]          # strain in per cent
    assert [t.get_text() for t in creep.axes[0].get_legend().get_texts()] == ["film (2 samples)", "one"]
