"""The compiled kernel against the NumPy reference, and its thread independence."""

import numpy as np
import pytest

from dem_asphalt._core import openmp_enabled
from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.materials import Binder, Stone

BINDER = Binder(0.67e6, (0.99, 0.01), (0.0166, 0.48)).scaled(0.43)


def _random_run(law, rng, m, n_steps, wall, tangential, backend, num_threads=1):
    """Drive m contacts through random histories; return every output and the final history."""
    t = law.film_thickness
    gap = law.stone_gap(wall) if t > 0 else 0.0
    r = rng.uniform(1e-3, 8e-3, size=(m, 2))
    if wall:
        r[:, 1] = 0.0
    psi = rng.uniform(0.05, 1.0, size=(m, 2))
    scale = max(gap, 20e-6)
    h = rng.uniform(-0.2, 1.3, size=m) * scale
    normal = rng.normal(size=(m, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    hist = law.new_history(m, tangential=tangential)
    outs = []
    for _ in range(n_steps):
        h = h + rng.normal(scale=0.08 * scale, size=m)
        dt = rng.choice([1e-5, 1e-3, 0.05])
        if tangential:
            kick = rng.normal(scale=0.02, size=(m, 3))
            normal = normal + kick - np.sum(kick * normal, axis=1)[:, None] * normal
            normal /= np.linalg.norm(normal, axis=1)[:, None]
            ds = rng.normal(scale=2e-6, size=(m, 3))
            f = law.step(hist, h, dt, stone_radii=r, ds=ds, normal=normal, psi=psi, wall=wall,
                         backend=backend, num_threads=num_threads)
        else:
            f = law.step(hist, h, dt, stone_radii=r, psi=psi, wall=wall, backend=backend,
                         num_threads=num_threads)
        outs.append(np.concatenate([f.normal, f.binder, f.stone, f.tangential.ravel()]))
    return np.array(outs), hist


CASES = [
    dict(wall=False, tangential=True),
    dict(wall=True, tangential=True),
    dict(wall=False, tangential=False),
    dict(wall=True, tangential=True, law=dict(binder_tangential="mindlin", wall_stone_gap="two_films",
                                              adhesive_walls=False, wall_youngs_modulus=210e9)),
    dict(wall=False, tangential=True, law=dict(binder_radius="stone", surface_energy=5.0)),
    dict(wall=False, tangential=True, law=dict(film_thickness=0.0)),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_kernel_matches_numpy_reference_on_random_histories(case):
    kw = dict(film_thickness=0.5e-3, surface_energy=50.0)
    kw.update(case.get("law", {}))
    law = BinderFilmContact(Stone(), BINDER, **kw)
    results = {}
    for backend in ("numpy", "cython"):
        rng = np.random.default_rng(7)   # same random history for both
        results[backend] = _random_run(law, rng, 300, 150, case["wall"], case["tangential"], backend)
    a, ha = results["numpy"]
    b, hb = results["cython"]
    assert np.abs(a).max() > 0
    # same operations in the same order; rtol 1e-12 leaves room for libm/vectorised differences
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
    for name in ("q", "h_prev", "t_inf", "t_branch", "t_stone", "normal_prev"):
        x, y = getattr(ha, name), getattr(hb, name)
        np.testing.assert_allclose(y, x, rtol=1e-12, atol=1e-12 * max(np.abs(x).max(initial=0), 1e-300))
    np.testing.assert_array_equal(ha.bonded, hb.bonded)
    np.testing.assert_array_equal(ha.touching, hb.touching)
    # the random histories exercise every regime
    if case["tangential"] and law.has_film and not case["wall"]:
        assert 0 < ha.touching.sum() < ha.touching.size


def test_random_histories_break_bonds():
    law = BinderFilmContact(Stone(), BINDER, film_thickness=0.5e-3, surface_energy=5.0)
    _, hist = _random_run(law, np.random.default_rng(3), 300, 150, False, True, "cython")
    assert 0 < np.count_nonzero(hist.bonded == 0)


@pytest.mark.skipif(not openmp_enabled(), reason="built without OpenMP: one thread only")
def test_one_and_two_threads_are_bitwise_identical():
    law = BinderFilmContact(Stone(), BINDER, film_thickness=0.5e-3, surface_energy=50.0)
    one = _random_run(law, np.random.default_rng(11), 20_000, 20, False, True, "cython", 1)
    two = _random_run(law, np.random.default_rng(11), 20_000, 20, False, True, "cython", 2)
    np.testing.assert_array_equal(one[0], two[0])
    np.testing.assert_array_equal(one[1].q, two[1].q)
    np.testing.assert_array_equal(one[1].t_stone, two[1].t_stone)


def test_step_rejects_bad_arrays():
    law = BinderFilmContact(Stone(), BINDER, film_thickness=0.5e-3)
    hist = law.new_history(2, tangential=False)
    r = np.full((2, 2), 2e-3)
    with pytest.raises(ValueError, match="h"):
        law.step(hist, np.array([1e-4, np.nan]), 1e-3, stone_radii=r)
    with pytest.raises(ValueError, match="h has shape"):
        law.step(hist, np.zeros(3), 1e-3, stone_radii=r)
    with pytest.raises(ValueError, match="dt"):
        law.step(hist, np.zeros(2), 0.0, stone_radii=r)
    with pytest.raises(ValueError, match="psi"):
        law.step(hist, np.zeros(2), 1e-3, stone_radii=r, psi=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="stone_radii"):
        law.step(hist, np.zeros(2), 1e-3, stone_radii=-r)
    th = law.new_history(1)
    with pytest.raises(ValueError, match="normal"):
        law.step(th, np.array([1e-4]), 1e-3, stone_radii=r[:1], ds=np.zeros((1, 3)),
                 normal=np.array([[0.0, 0.0, 2.0]]))


def test_a_normal_flipping_in_one_step_is_refused_with_a_diagnostic(backend):
    law = BinderFilmContact(Stone(), BINDER, film_thickness=0.5e-3)
    hist = law.new_history(3)
    r = np.full((3, 2), 2e-3)
    n = np.tile([0.0, 0.0, 1.0], (3, 1))
    law.step(hist, np.full(3, 1e-4), 1e-3, stone_radii=r, ds=np.zeros((3, 3)), normal=n, backend=backend)
    n2 = n.copy()
    n2[1] = [0.0, 0.0, -1.0]
    with pytest.raises(ValueError, match="contact 1"):
        law.step(hist, np.full(3, 1e-4), 1e-3, stone_radii=r, ds=np.zeros((3, 3)), normal=n2,
                 backend=backend)
