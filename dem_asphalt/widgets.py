"""ipywidgets wiring around viz.py: one line in a notebook, e.g. ``lee_radok_explorer()``.

Widgets hold no physics: each callback builds the law, runs ``simulate_contact`` and hands the
result to a viz function.
"""

from __future__ import annotations

import numpy as np

__all__ = ["lee_radok_explorer", "explorer_figure", "weibull_explorer"]


def explorer_figure(temperature_c=150.0, rate_mm_per_s=1.0, film_thickness_mm=0.5,
                    binder_fraction=0.43, hold_s=0.5):
    """The figure the explorer shows: a load-hold-unload cycle of one pair contact (r = 4 mm)."""
    from .contacts import BinderFilmContact, simulate_contact
    from .materials import Binder, Stone
    from .viz import contact_history_figure

    binder = Binder.at_temperature(temperature_c, interpolate=True).scaled(binder_fraction)
    t_film = film_thickness_mm * 1e-3
    law = BinderFilmContact(Stone(), binder, t_film, surface_energy=50.0)
    h_peak = 1.8 * t_film                      # binder only: 90 % of the stone-contact threshold
    t_load = h_peak / (rate_mm_per_s * 1e-3)
    knots_t = [0.0, t_load, t_load + hold_s, 2 * t_load + hold_s + 0.2 * t_load]
    knots_h = [0.0, h_peak, h_peak, -0.05 * h_peak]
    times = np.linspace(0.0, knots_t[-1], 1500)
    res = simulate_contact(law, times, np.interp(times, knots_t, knots_h), stone_radii=(4e-3, 4e-3))
    fig = contact_history_figure({f"{temperature_c:.0f} °C, {rate_mm_per_s:g} mm/s": res}, t_film)
    broke = "bond broke" if not res.bonded.all() else "bond held"
    fig.suptitle(f"peak {res.normal_force.max():.3g} N, min {res.normal_force.min():.3g} N "
                 f"({broke}), dissipated {res.dissipated_energy * 1e3:.3g} mJ", fontsize=10)
    return fig


def _explorer(rows, make_figure, css_class):
    """Rows of sliders above an Output that redraws ``make_figure(*values)`` on every change."""
    import ipywidgets as w
    from IPython.display import display

    sliders = [s for row in rows for s in row]
    out = w.Output()
    out.add_class(css_class)

    def draw(_change=None):
        with out:
            out.clear_output(wait=True)
            display(make_figure(*(s.value for s in sliders)))

    for s in sliders:
        s.observe(draw, names="value")
    draw()
    return w.VBox([w.HBox(list(row)) for row in rows] + [out])


def lee_radok_explorer():
    """Sliders for temperature, loading rate, film thickness and binder fraction (PLACEHOLDER
    binder sets, interpolated between 130 and 150 °C)."""
    import ipywidgets as w

    temperature = w.FloatSlider(value=150.0, min=130.0, max=150.0, step=5.0, description="T [°C]")
    rate = w.FloatLogSlider(value=1.0, base=10, min=-2, max=2, step=0.25, description="rate [mm/s]")
    film = w.FloatSlider(value=0.5, min=0.2, max=0.8, step=0.05, description="t [mm]")
    phi = w.FloatSlider(value=0.43, min=0.1, max=0.9, step=0.01, description="φ_b")
    return _explorer([(temperature, rate), (film, phi)], explorer_figure, "lee-radok-output")


def weibull_explorer():
    """Sliders for the Weibull scale sigma0 and modulus m (paper: 386.5 MPa, 3.87)."""
    import ipywidgets as w

    from .fracture import WeibullStrength
    from .viz import weibull_figure

    sigma0 = w.FloatSlider(value=386.5, min=100.0, max=800.0, step=10.0, description="σ0 [MPa]")
    modulus = w.FloatSlider(value=3.87, min=1.0, max=12.0, step=0.1, description="m")
    return _explorer([(sigma0, modulus)],
                     lambda s0, m: weibull_figure(WeibullStrength(s0 * 1e6, m)), "weibull-output")
