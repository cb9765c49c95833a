"""ipywidgets wiring around viz.py: one line in a notebook, e.g. ``contact_explorer()``.

Widgets hold no physics: each callback builds the law (or the mix), runs the library's own
functions (``simulate_contact``, ``WeibullStrength``, ``MixDesign``) and hands the result to a viz
function; the numbers shown under a figure are those functions' results. The same explorers are
the Voilà app of ``python -m dem_asphalt explore`` (app.py). A value a control cannot take is
refused on the control (the slider's range; a typed force outside its range is put back and the
reason shown), never clipped behind the user's back.
"""

from __future__ import annotations

import numpy as np

__all__ = ["lee_radok_explorer", "explorer_figure", "weibull_explorer", "contact_explorer", "contact_case",
           "mix_explorer", "mix_case", "weibull_case"]

CONTACT_LAWS = ("binder film", "Burgers", "Hertz–Mindlin")
STONE_RADIUS = 4e-3          # the explorers' two stones [m]
PANEL_TITLES = {"binder film": "binder film: Lee–Radok + Hertz, JKR",
                "Burgers": "Burgers (PLACEHOLDER constants)",
                "Hertz–Mindlin": "Hertz–Mindlin, bare stones (touch at δ = 2t)"}


def explorer_figure(temperature_c=150.0, rate_mm_per_s=1.0, film_thickness_mm=0.5,
                    binder_fraction=0.43, hold_s=0.5):
    """The figure the Lee–Radok explorer shows: the binder-film contact of ``contact_case`` (two
    stones of r = 4 mm) through a load-hold-unload cycle to 90 % of the stone-contact threshold."""
    from .viz import contact_history_figure

    _, _, res = contact_case("binder film", temperature_c=temperature_c, rate_mm_per_s=rate_mm_per_s,
                             hold_s=hold_s, film_thickness_mm=film_thickness_mm,
                             binder_fraction=binder_fraction, peak_over_2t=0.9)
    fig = contact_history_figure({f"{temperature_c:.0f} °C, {rate_mm_per_s:g} mm/s": res},
                                 film_thickness_mm * 1e-3)
    broke = "bond broke" if not res.bonded.all() else "bond held"
    fig.suptitle(f"peak {res.normal_force.max():.3g} N, min {res.normal_force.min():.3g} N "
                 f"({broke}), dissipated {res.dissipated_energy * 1e3:.3g} mJ", fontsize=10)
    return fig


def _explorer(rows, make_figure, css_class, readout=None):
    """Rows of controls above an Output that redraws ``make_figure(*values)`` on every change;
    with ``readout`` (an HTML widget) make_figure returns (figure, text) and the text goes there."""
    import ipywidgets as w
    from IPython.display import display

    controls = [c for row in rows for c in row]
    out = w.Output()
    out.add_class(css_class)

    def draw(_change=None):
        made = make_figure(*(c.value for c in controls))
        fig, text = made if readout is not None else (made, None)
        if readout is not None:
            readout.value = text
        with out:
            out.clear_output(wait=True)
            display(fig)

    for c in controls:
        c.observe(draw, names="value")
    draw()
    return w.VBox([w.HBox(list(row)) for row in rows] + ([readout] if readout is not None else []) + [out])


def _readout(css_class):
    import ipywidgets as w

    box = w.HTML()
    box.add_class(css_class)
    return box


def _approach_history(peak: float, rate: float, hold: float, samples: int = 400):
    """Times and approach: load at ``rate`` to ``peak``, hold ``hold`` s, unload at the same
    rate to -5 % of the peak (past first contact); ``samples`` points a segment."""
    t_load = peak / rate
    t_un = 1.05 * peak / rate
    times = np.concatenate([np.linspace(0.0, t_load, samples, endpoint=False),
                            np.linspace(t_load, t_load + hold, samples, endpoint=False) if hold > 0
                            else np.empty(0),
                            np.linspace(t_load + hold, t_load + hold + t_un, samples)])
    approach = np.interp(times, [0.0, t_load, t_load + hold, t_load + hold + t_un],
                         [0.0, peak, peak, -0.05 * peak])
    return times, approach


def contact_case(law: str, *, temperature_c=150.0, rate_mm_per_s=1.0, hold_s=0.5, film_thickness_mm=0.5,
                 binder_fraction=0.43, surface_energy=50.0, peak_over_2t=0.9):
    """One law under the explorer's drawn history, for two stones of radius 4 mm whose films
    just touch at the start: the centres approach by delta(t) (load at the rate to
    ``peak_over_2t`` x 2t, hold, unload to -5 % of the peak). Binder film: delta is the film
    overlap h (stone contact from h = 2t). Burgers: delta is the overlap of the two particles of
    radius r + t (its default PLACEHOLDER constants). Hertz–Mindlin: the bare stones (granite,
    mu = 0.7), whose overlap is delta - 2t. Returns (times, delta, ContactResult)."""
    from . import _validate as v
    from .contacts import BinderFilmContact, BurgersContact, simulate_contact
    from .contacts.hertz_mindlin import HertzMindlin
    from .materials import Binder, Stone

    v.choice("law", law, CONTACT_LAWS)
    t_film = v.positive("film_thickness_mm", film_thickness_mm) * 1e-3
    times, delta = _approach_history(v.positive("peak_over_2t", peak_over_2t) * 2 * t_film,
                                     v.positive("rate_mm_per_s", rate_mm_per_s) * 1e-3,
                                     v.non_negative("hold_s", hold_s))
    r = STONE_RADIUS
    if law == "binder film":
        binder = Binder.at_temperature(temperature_c, interpolate=True).scaled(binder_fraction)
        res = simulate_contact(BinderFilmContact(Stone(), binder, t_film, surface_energy=surface_energy),
                               times, delta, stone_radii=(r, r))
    elif law == "Burgers":
        res = simulate_contact(BurgersContact(), times, delta, stone_radii=(r + t_film, r + t_film))
    else:
        stone = Stone()
        law_hm = HertzMindlin(youngs_modulus=stone.youngs_modulus, poisson_ratio=stone.poisson_ratio,
                              friction=0.7)
        res = simulate_contact(law_hm, times, delta - 2 * t_film, stone_radii=(r, r))
    return times, delta, res


def contact_numbers(res) -> dict:
    """What the contact explorer prints for a law: peak and least normal force [N] and the work
    done on the contact over the history [J] (its dissipated energy)."""
    return {"peak": float(res.normal_force.max()), "min": float(res.normal_force.min()),
            "dissipated": float(res.dissipated_energy)}


def contact_explorer():
    """Choose a law (or all three side by side) and the history: temperature (PLACEHOLDER binder
    sets at 130 and 150 °C, interpolated between them and shifted beyond them, 110-170 °C, §7.5),
    approach rate, hold, film thickness t, binder
    fraction φ_b of the film, JKR surface energy, and the peak approach over 2t (above 1 the
    stones touch)."""
    import ipywidgets as w

    style = {"description_width": "initial"}
    law = w.Dropdown(options=("all three",) + CONTACT_LAWS, value="all three", description="law")
    law.add_class("contact-law")
    temperature = w.FloatSlider(value=150.0, min=110.0, max=170.0, step=5.0, description="T [°C]")
    temperature.add_class("contact-temperature")
    rate = w.FloatLogSlider(value=1.0, base=10, min=-2, max=2, step=0.25, description="rate [mm/s]",
                            style=style)
    rate.add_class("contact-rate")
    hold = w.FloatSlider(value=0.5, min=0.0, max=2.0, step=0.1, description="hold [s]")
    film = w.FloatSlider(value=0.5, min=0.2, max=0.8, step=0.05, description="t [mm]")
    phi = w.FloatSlider(value=0.43, min=0.1, max=0.9, step=0.01, description="φ_b")
    gamma = w.FloatSlider(value=50.0, min=0.0, max=1000.0, step=5.0, description="γ [J/m²]")
    peak = w.FloatSlider(value=0.9, min=0.3, max=1.3, step=0.05, description="peak δ / 2t", style=style)
    readout = _readout("contact-readout")
    for c in (temperature, rate, hold, film, phi, gamma, peak):
        c.continuous_update = False          # three simulations a change: recompute on release

    def make(law_name, temperature_c, rate_v, hold_v, film_v, phi_v, gamma_v, peak_v):
        names = CONTACT_LAWS if law_name == "all three" else (law_name,)
        results, lines, times, delta = {}, [], None, None
        for name in names:
            times, delta, res = contact_case(name, temperature_c=temperature_c, rate_mm_per_s=rate_v,
                                             hold_s=hold_v, film_thickness_mm=film_v, binder_fraction=phi_v,
                                             surface_energy=gamma_v, peak_over_2t=peak_v)
            results[PANEL_TITLES[name]] = res
            q = contact_numbers(res)
            lines.append(f"<b>{name}</b>: peak <span class='value'>{q['peak']:.4g}</span> N, "
                         f"least <span class='value'>{q['min']:.4g}</span> N, dissipated "
                         f"<span class='value'>{q['dissipated'] * 1e3:.4g}</span> mJ")
        from .viz import law_comparison_figure

        return law_comparison_figure(times, delta, results, film_v * 1e-3), "<br>".join(lines)

    return _explorer([(law, temperature, rate), (hold, film, phi), (gamma, peak)], make,
                     "contact-output", readout)


def weibull_case(sigma0_mpa=386.5, modulus=3.87, radius_mm=4.0, force_n=500.0) -> dict:
    """The Weibull explorer's numbers: a stone of radius r pressed by a force F through a contact
    with an equal stone (R0s = r/2, paper Eq 8: the stress is F / R0s^2); its median strength and
    failure probability at that stress (paper Eq 7)."""
    from .fracture import WeibullStrength

    strength = WeibullStrength(sigma0_mpa * 1e6, modulus)
    r = radius_mm * 1e-3
    stress = force_n / (0.5 * r) ** 2
    return {"strength": strength, "radius": r, "stress": stress,
            "median": float(strength.median(r)), "p_f": float(strength.failure_probability(stress, r))}


FORCE_RANGE = (1e-3, 1e5)     # the Weibull explorer's typed force [N]


def weibull_explorer():
    """Sliders for the Weibull scale σ0 and modulus m (paper: 386.5 MPa, 3.87), the stone radius,
    and a typed contact force: the failure probability of that stone at that force."""
    import ipywidgets as w

    from .viz import weibull_figure

    # steps that hold the paper's values (a slider snaps its value to min + k step)
    sigma0 = w.FloatSlider(value=386.5, min=100.0, max=800.0, step=0.5, description="σ0 [MPa]")
    modulus = w.FloatSlider(value=3.87, min=1.0, max=12.0, step=0.01, description="m")
    modulus.add_class("weibull-modulus")
    radius = w.FloatSlider(value=4.0, min=1.0, max=8.0, step=0.5, description="r [mm]")
    force = w.FloatText(value=500.0, description="F [N]")
    force.add_class("weibull-force")
    readout = _readout("weibull-readout")
    note = w.HTML()
    note.add_class("weibull-refused")
    last = {"force": force.value, "restoring": False}

    def refuse(change):
        f = change["new"]
        if last["restoring"]:
            return
        if not FORCE_RANGE[0] <= f <= FORCE_RANGE[1]:
            note.value = (f"<span style='color:#b00'>refused: F = {f:g} N is outside the valid range "
                          f"[{FORCE_RANGE[0]:g}, {FORCE_RANGE[1]:g}] N; kept {last['force']:g} N</span>")
            last["restoring"] = True
            try:
                force.value = last["force"]
            finally:
                last["restoring"] = False
        else:
            note.value = ""
            last["force"] = f

    force.observe(refuse, names="value")

    def make(s0, m, r_mm, f_n):
        if not FORCE_RANGE[0] <= f_n <= FORCE_RANGE[1]:
            f_n = last["force"]
        q = weibull_case(s0, m, r_mm, f_n)
        radii = sorted({1e-3, 2e-3, 4e-3, 8e-3, q["radius"]})
        fig = weibull_figure(q["strength"], radii=tuple(radii), mark=(q["stress"], q["radius"]))
        text = (f"r = {r_mm:g} mm, F = {f_n:g} N: stress F/R0s² = <span class='value'>{q['stress'] / 1e6:.4g}"
                f"</span> MPa, median strength <span class='value'>{q['median'] / 1e6:.4g}</span> MPa, "
                f"failure probability <span class='value'>{q['p_f']:.4g}</span>")
        return fig, text

    box = _explorer([(sigma0, modulus), (radius, force)], make, "weibull-output", readout)
    box.children = box.children[:2] + (note,) + box.children[2:]
    return box


def mix_case(gradation="SMA11", cutoff_mm=2.0, binder_percent=6.0, mass_kg=1.2, height_mm=65.0,
             diameter_mm=100.0, seed=1) -> dict:
    """The mix-design explorer's numbers: the stones above the cut-off in ``mass_kg`` of mix
    (binder content on the mix mass), drawn with ``seed``; t from Eq 1, φ_b, and the paper's air
    voids of that specimen compacted to ``height_mm`` in a mould of ``diameter_mm`` (100 mm:
    PLACEHOLDER, §9.3)."""
    import math

    from .mix import Gradation, MixDesign, air_voids

    mix = MixDesign(Gradation.preset(gradation), binder_percent / 100.0, cutoff=cutoff_mm * 1e-3)
    stone_mass = mass_kg * (1.0 - mix.binder_content) * (1.0 - mix.fines_fraction)
    radii, t, vols = mix.sample(stone_volume=stone_mass / mix.stone.density, rng=seed)
    volume = math.pi / 4.0 * (diameter_mm * 1e-3) ** 2 * height_mm * 1e-3
    return {"mix": mix, "radii": radii, "stones": int(radii.size), "film_thickness": float(t),
            "binder_fraction": float(vols.binder_volume_fraction),
            "air_voids": float(air_voids(radii, t, volume))}


def mix_explorer():
    """A gradation (shipped curves), the fines cut-off, the binder content, the specimen's mix
    mass and compacted height: the stones the DEM model gets, t, φ_b and the air voids."""
    import ipywidgets as w

    from .mix import GRADATION_PRESETS
    from .viz import mix_figure

    style = {"description_width": "initial"}
    grad = w.Dropdown(options=tuple(GRADATION_PRESETS), value="SMA11", description="gradation",
                      style=style)
    grad.add_class("mix-gradation")
    cutoff = w.Dropdown(options=(("1 mm", 1.0), ("2 mm", 2.0), ("4 mm", 4.0)), value=2.0,
                        description="cut-off", style=style)
    binder = w.FloatSlider(value=6.0, min=4.0, max=8.0, step=0.1, description="binder [%]")
    binder.add_class("mix-binder")
    mass = w.FloatSlider(value=1.2, min=0.3, max=3.0, step=0.1, description="mass [kg]")
    height = w.FloatSlider(value=65.0, min=30.0, max=150.0, step=1.0, description="height [mm]",
                           style=style)
    readout = _readout("mix-readout")

    def make(g, c, b, m, h):
        q = mix_case(g, c, b, m, h)
        text = (f"<span class='value'>{q['stones']}</span> stones, t = <span class='value'>"
                f"{q['film_thickness'] * 1e3:.4g}</span> mm, φ_b = <span class='value'>"
                f"{q['binder_fraction']:.4g}</span>, air voids <span class='value'>"
                f"{100 * q['air_voids']:.4g}</span> % (100 mm mould, PLACEHOLDER; seed 1)")
        return mix_figure(q["mix"].gradation, q["mix"].cutoff, q["radii"]), text

    return _explorer([(grad, cutoff, binder), (mass, height)], make, "mix-output", readout)


def lee_radok_explorer():
    """Sliders for temperature, loading rate, film thickness and binder fraction (PLACEHOLDER
    binder sets, interpolated between 130 and 150 °C)."""
    import ipywidgets as w

    temperature = w.FloatSlider(value=150.0, min=110.0, max=170.0, step=5.0, description="T [°C]")
    rate = w.FloatLogSlider(value=1.0, base=10, min=-2, max=2, step=0.25, description="rate [mm/s]")
    film = w.FloatSlider(value=0.5, min=0.2, max=0.8, step=0.05, description="t [mm]")
    phi = w.FloatSlider(value=0.43, min=0.1, max=0.9, step=0.01, description="φ_b")
    return _explorer([(temperature, rate), (film, phi)], explorer_figure, "lee-radok-output")
