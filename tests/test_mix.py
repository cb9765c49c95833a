"""Mix design: gradations, the truncated-normal fit, sampling, film thickness, air voids."""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.integrate import quad

from dem_asphalt.mix import (
    Gradation,
    MixDesign,
    air_voids,
    film_thickness,
    fit_size_distribution,
    sample_stone_radii,
)


def test_presets_are_labelled():
    for name in ("SMA11", "AC11"):
        for curve in ("lower", "mean", "upper"):
            g = Gradation.preset(name, curve)
            assert g.placeholder and "PLACEHOLDER" in g.source
            assert g.passing[-1] == 100.0
    g = Gradation.preset("SMA11S_DE")
    assert not g.placeholder and "TL Asphalt" in g.source


def test_placeholder_sma_lies_inside_the_sourced_limits():
    # §1.4a: the placeholder SMA11 mean lies inside the TL Asphalt SMA 11 S limits
    g = Gradation.preset("SMA11")
    limits = {0.063: (8, 12), 2: (20, 30), 5.6: (35, 45), 8: (50, 65), 11.2: (90, 100), 16: (100, 100)}
    for d_mm, (lo, hi) in limits.items():
        assert lo <= g.passing_at(d_mm * 1e-3) <= hi


@pytest.mark.parametrize("name, mu, sigma, res", [("SMA11", 8.14, 2.53, 0.05), ("AC11", 5.35, 4.29, 0.02)])
def test_fit_reproduces_the_specified_parameters(name, mu, sigma, res):
    # §1.5 (numbers verified there independently), to the printed precision
    d = fit_size_distribution(Gradation.preset(name))
    assert d.mu * 1e3 == pytest.approx(mu, abs=0.005)
    assert d.sigma * 1e3 == pytest.approx(sigma, abs=0.005)
    assert d.residual == pytest.approx(res, abs=0.005)


def test_number_distribution_of_sma11():
    # §1.5 step 4: number-% passing 4 / 5.6 / 8 / 11.2 mm = 37.5 / 60.7 / 85.9 / 98.5
    d = fit_size_distribution(Gradation.preset("SMA11"))
    got = 100 * d.number_cdf(np.array([4, 5.6, 8, 11.2]) * 1e-3)
    np.testing.assert_allclose(got, [37.5, 60.7, 85.9, 98.5], atol=0.05)
    # independent of the 4000-point grid: quad of pdf/d^3 (the grid's trapezoid error ~1e-6)
    norm = quad(lambda x: d.mass_pdf(x) / x**3, d.lower, d.upper, limit=200)[0]
    for size in (4e-3, 8e-3):
        ref = quad(lambda x: d.mass_pdf(x) / x**3, d.lower, size, limit=200)[0] / norm
        assert d.number_cdf(size) == pytest.approx(ref, abs=1e-6)


def test_sampled_radii_follow_the_number_distribution():
    g = Gradation.preset("SMA11")
    d = fit_size_distribution(g)
    r = sample_stone_radii(g, n=20_000, rng=12345)
    assert r.min() >= 1e-3 and r.max() <= 8e-3
    # Kolmogorov-Smirnov against the fitted number CDF, seeded, alpha = 0.01
    p = stats.kstest(2 * r, d.number_cdf).pvalue
    assert p > 0.01


def test_mass_passing_from_a_large_sample_matches_the_fit():
    g = Gradation.preset("SMA11")
    d = fit_size_distribution(g)
    r = sample_stone_radii(g, n=200_000, rng=2)
    mass = r**3
    for size in (4e-3, 5.6e-3, 8e-3, 11.2e-3):
        share = mass[2 * r <= size].sum() / mass.sum()
        # sampling error of a mass-weighted share with 2e5 stones: ~1e-3 (5 sigma: 5e-3)
        assert share == pytest.approx(float(d.mass_cdf(size)), abs=5e-3)


def test_sampling_by_stone_volume():
    g = Gradation.preset("AC11")
    target = 100e-6   # 100 cm^3
    r = sample_stone_radii(g, stone_volume=target, rng=1)
    vol = np.cumsum(4 / 3 * np.pi * r**3)
    assert vol[-1] >= target > vol[-2]


def test_same_seed_same_stones():
    g = Gradation.preset("SMA11")
    a = sample_stone_radii(g, n=100, rng=5)
    b = sample_stone_radii(g, n=100, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, sample_stone_radii(g, n=100, rng=6))


def test_monodisperse_film_thickness():
    # §11.8: t = r[(1 + V_phase/V_stones)^{1/3} - 1]
    r = 3.3e-3
    radii = np.full(777, r)
    v_s = 777 * 4 / 3 * math.pi * r**3
    for ratio in (1e-3, 0.16, 0.5, 3.0):
        t = film_thickness(radii, ratio * v_s)
        assert t == pytest.approx(r * ((1 + ratio) ** (1 / 3) - 1), rel=1e-12)


def test_film_thickness_solves_eq1_for_a_polydisperse_set(rng):
    radii = rng.uniform(1e-3, 8e-3, 5000)
    phase = 3e-4
    t = film_thickness(radii, phase)
    lhs = 4 / 3 * math.pi * math.fsum((radii + t) ** 3 - radii**3)
    assert lhs == pytest.approx(phase, rel=1e-12)


@pytest.mark.parametrize("name, b, t_mm, phi_b, binder_pct, spread_mm", [
    ("SMA11", 0.06, 0.51, 0.43, 14.1, 0.003),
    ("SMA11", 0.04, 0.45, 0.33, 9.7, 0.003),
    ("AC11", 0.058, 0.59, 0.29, 13.7, 0.009),
])
def test_worked_mix_numbers(name, b, t_mm, phi_b, binder_pct, spread_mm):
    # §1.3, 5000 stones. phi_b and the binder share do not depend on the sample: to the
    # printed digit. t does: half a printed digit plus 3 standard deviations of t over samples of
    # 5000 stones (measured over 30 seeds: 0.003, 0.003, 0.009 mm; AC11's mean is 0.601 mm).
    mix = MixDesign(Gradation.preset(name), b)
    radii, t, vol = mix.sample(n=5000, rng=2019)
    assert vol.binder_volume_fraction == pytest.approx(phi_b, abs=0.005)
    assert vol.binder_percent_of_solids == pytest.approx(binder_pct, abs=0.05)
    assert t * 1e3 == pytest.approx(t_mm, abs=0.005 + 3 * spread_mm)


def test_air_voids_follow_the_papers_definition():
    radii = np.full(10, 2e-3)
    t = 0.5e-3
    v_mat = 10 * 4 / 3 * math.pi * (2.5e-3) ** 3
    assert air_voids(radii, t, 2 * v_mat) == pytest.approx(0.5, rel=1e-14)
    assert air_voids(radii, t, 0.9 * v_mat) < 0      # overlaps are not subtracted


def test_cutoff_moves_the_particle_count_and_the_film():
    g = Gradation.preset("SMA11")
    counts, films = [], []
    for cutoff in (1e-3, 2e-3, 4e-3):
        mix = MixDesign(g, 0.06, cutoff=cutoff)
        r, t, _ = mix.sample(stone_volume=500e-6, rng=3)
        counts.append(r.size)
        films.append(t)
    # a lower cut-off keeps more (small) stones and leaves less fines for the film
    assert counts[0] > counts[1] > counts[2]
    assert films[0] < films[1] < films[2]


@pytest.mark.parametrize("kwargs, name", [
    (dict(sieve_sizes=(1e-3, 2e-3, 2e-3), passing=(10, 50, 100)), "sieve_sizes"),
    (dict(sieve_sizes=(1e-3, 2e-3, 4e-3), passing=(10, 5, 100)), "non-decreasing"),
    (dict(sieve_sizes=(1e-3, 2e-3, 4e-3), passing=(10, 50, 90)), "top sieve"),
    (dict(sieve_sizes=(1e-3, 2e-3, 4e-3), passing=(-1, 50, 100)), r"passing\[0\]"),
    (dict(sieve_sizes=(1e-3, 2e-3), passing=(10, 50, 100)), "must match"),
])
def test_gradation_rejects_bad_curves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Gradation(**kwargs)


def test_mix_rejects_bad_input():
    g = Gradation.preset("SMA11")
    for b in (0.0, 1.0, -0.1):
        with pytest.raises(ValueError, match="binder_content"):
            MixDesign(g, b)
    with pytest.raises(ValueError, match="binder_density"):
        MixDesign(g, 0.06, binder_density=-1.0)
    with pytest.raises(ValueError, match="fines_density"):
        MixDesign(g, 0.06, fines_density=0.0)
    with pytest.raises(ValueError, match="cutoff"):
        MixDesign(g, 0.06, cutoff=20e-3)
    with pytest.raises(ValueError, match="cutoff"):
        fit_size_distribution(g, cutoff=16e-3)
    with pytest.raises(ValueError, match="n = 0"):
        sample_stone_radii(g, n=0, rng=1)
    with pytest.raises(ValueError, match="rng"):
        sample_stone_radii(g, n=10, rng=None)
    with pytest.raises(ValueError, match="phase_volume"):
        film_thickness([1e-3], -1.0)


def test_user_csv(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text("# my lab, 2026\nsieve_mm,passing_percent\n2,20\n4,30\n8,60\n11.2,95\n16,100\n")
    g = Gradation.from_csv(p)
    assert g.source == "my lab, 2026" and g.sieve_sizes[0] == 2e-3
    assert fit_size_distribution(g).mu > 0


def test_log_diameter_fit_is_available():
    # §1.5 alternative (open question Q1): the normal on ln d fits the SMA11 curve too
    g = Gradation.preset("SMA11")
    lin = fit_size_distribution(g)
    log = fit_size_distribution(g, variable="log")
    assert log.variable == "log" and log.residual < 0.1
    assert abs(float(log.mass_cdf(8e-3)) - float(lin.mass_cdf(8e-3))) < 0.05
