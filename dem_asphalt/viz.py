"""Plotting: pure matplotlib functions, data in, Figure out (no global state, no simulation).

Units on the axes are the teaching units (mm, N, MPa, s); the data passed in are SI. In an
IPython kernel a returned Figure shows as a picture without ``%matplotlib inline`` (the module
registers a PNG formatter for Figure when it is imported there).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator, NullFormatter

__all__ = ["relaxation_modulus_figure", "ramp_figure", "contact_history_figure",
           "speed_vs_error_figure", "regimes_figure", "tangential_figure", "gradation_figure",
           "mass_vs_number_figure", "film_thickness_figure", "weibull_figure", "strengths_figure",
           "compression_figure", "air_voids_figure", "force_distribution_figure",
           "cft_figure", "creep_figure", "overlap_creep_figure", "sample_figure",
           "lever_ensemble_figure", "law_comparison_figure", "mix_figure", "animation_frame_figure"]


def _show_figures_in_ipython() -> None:
    """Let IPython draw a bare Figure (these functions never touch pyplot, so the inline
    backend's formatter is not registered until someone imports pyplot)."""
    try:
        from IPython import get_ipython
        from IPython.core.pylabtools import print_figure
    except ImportError:
        return
    ip = get_ipython()
    if ip is None:
        return
    ip.display_formatter.formatters["image/png"].for_type(
        Figure, lambda fig: print_figure(fig, "png", bbox_inches="tight"))


_show_figures_in_ipython()


def _fig(ncols=1, width=5.0, height=3.6):
    fig = Figure(figsize=(width * ncols, height), layout="constrained")
    axes = fig.subplots(1, ncols)
    return fig, np.atleast_1d(axes)


def relaxation_modulus_figure(binders: dict, t_min=1e-4, t_max=1e3) -> Figure:
    """G(t) of each binder (label -> Binder) with its Prony terms, log-log."""
    fig, (ax,) = _fig()
    t = np.logspace(np.log10(t_min), np.log10(t_max), 400)
    for k, (label, b) in enumerate(binders.items()):
        color = f"C{k}"
        ax.loglog(t, b.relaxation_modulus(t) / 1e6, color=color, lw=2, label=f"{label}: G(t)")
        for gi, ti in zip(b.branch_moduli, b.taus, strict=True):
            ax.loglog(t, gi * np.exp(-t / ti) / 1e6, color=color, lw=0.8, ls="--")
        if b.long_time_modulus > 0:
            ax.axhline(b.long_time_modulus / 1e6, color=color, lw=0.8, ls=":")
    top = max(b.shear_modulus_0 for b in binders.values()) / 1e6
    ax.set_ylim(1e-3 * top, 3 * top)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("shear relaxation modulus [MPa]")
    ax.set_title("G(t) (solid), Prony terms (dashed), G$_\\infty$ (dotted)")
    ax.legend(fontsize=8)
    return fig


def ramp_figure(times, simulated: dict, closed_form: dict) -> Figure:
    """Constant-rate ramps: simulated force (markers) against the closed form (lines)."""
    fig, (ax,) = _fig()
    for k, label in enumerate(simulated):
        ax.plot(times[label] if isinstance(times, dict) else times, closed_form[label], color=f"C{k}",
                lw=1.5, label=f"{label} (closed form)")
        t = times[label] if isinstance(times, dict) else times
        step = max(1, len(t) // 25)
        ax.plot(t[::step], simulated[label][::step], "o", ms=3.5, color=f"C{k}", mfc="none")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("binder force [N]")
    ax.set_title("Lee-Radok ramps: recursion (o) vs Dawson closed form (-)")
    ax.legend(fontsize=8)
    return fig


def contact_history_figure(results: dict, film_thickness: float | None = None, *,
                           component: str = "normal", wall: bool = False) -> Figure:
    """Force against time and against penetration for labelled ContactResults.

    component: "normal" (total), "binder" or "stone" part of the normal force; the overlap at
    which the stones meet is marked: 2t between two stones, t for a stone and a wall (wall=True).
    """
    fig, (a1, a2) = _fig(2)
    for k, (label, r) in enumerate(results.items()):
        f = getattr(r, f"{component}_force")
        a1.plot(r.times, f, color=f"C{k}", label=label)
        a2.plot(r.penetration * 1e3, f, color=f"C{k}", label=label)
    for ax in (a1, a2):
        ax.axhline(0.0, color="k", lw=0.5)
    if film_thickness:
        gap = (1 if wall else 2) * film_thickness
        a2.axvline(1e3 * gap, color="grey", ls="--", lw=0.8)
        # in axes height: the label stays inside the panel whatever the force range
        a2.text(1e3 * gap, 0.97, " t" if wall else " 2t", va="top", color="grey",
                transform=a2.get_xaxis_transform())
    name = {"normal": "normal force", "binder": "binder force", "stone": "stone force"}[component]
    a1.set_xlabel("time [s]")
    a1.set_ylabel(f"{name} [N]")
    a2.set_xlabel("film overlap h [mm]")
    a2.set_ylabel(f"{name} [N]")
    a1.legend(fontsize=8)
    return fig


def speed_vs_error_figure(rows: list[dict]) -> Figure:
    """Error against step size and against cost per contact-step, one line per scheme."""
    fig, (a1, a2) = _fig(2)
    schemes = list(dict.fromkeys(r["scheme"] for r in rows))
    for k, name in enumerate(schemes):
        rs = [r for r in rows if r["scheme"] == name and np.isfinite(r["max_rel_error"])]
        if not rs:
            continue
        dt = np.array([r["dt"] for r in rs])
        err = np.array([r["max_rel_error"] for r in rs])
        cost = np.array([r["seconds_per_contact_step"] * r["steps"] for r in rs]) * 1e6
        a1.loglog(dt, err, "o-", color=f"C{k}", label=name)
        a2.loglog(cost, err, "o-", color=f"C{k}", label=name)
        bad = [r for r in rows if r["scheme"] == name and not np.isfinite(r["max_rel_error"])]
        for r in bad:
            a1.axvline(r["dt"], color=f"C{k}", ls=":", lw=1)
    for ax in (a1, a2):
        ax.xaxis.set_minor_formatter(NullFormatter())
    a1.set_xlabel("time step dt [s]")
    a1.set_ylabel("max relative error")
    a1.set_title("error vs dt (dotted: unstable)")
    a2.set_xlabel("cost per contact for the whole history [µs]")
    a2.set_ylabel("max relative error")
    a2.set_title("error vs cost")
    a1.legend(fontsize=8)
    return fig


def regimes_figure(result, film_thickness: float, *, wall=False) -> Figure:
    """Binder and stone parts of the normal force against h, with the stone-contact threshold."""
    fig, (a1, a2) = _fig(2)
    h = result.penetration * 1e3
    a1.plot(h, result.binder_force, label="binder (Lee-Radok)")
    a1.plot(h, result.stone_force, label="stone (Hertz)")
    a1.plot(h, result.normal_force, "k--", lw=1, label="total")
    gap = (1 if wall else 2) * film_thickness * 1e3
    for ax in (a1, a2):
        ax.axvline(gap, color="grey", ls=":", lw=1)
        ax.set_xlabel("film overlap h [mm]")
    bmax = max(float(np.max(np.abs(result.binder_force))), 1e-12)
    a1.set_ylim(-0.2 * bmax, 4.0 * bmax)
    a1.set_ylabel("force [N] (zoomed on the binder scale)")
    a1.legend(fontsize=8)
    f = result.normal_force[1:]
    a2.semilogy(h[1:], np.where(f > 0.0, f, np.nan), "k")      # no force (h <= 0) is not drawn
    a2.set_ylabel("total force [N] (log)")
    a2.set_title(f"the jump in stiffness at h = {'t' if wall else '2t'}")
    return fig


def tangential_figure(results: dict) -> Figure:
    """|T| against tangential displacement for labelled ContactResults (each curve its own dash
    and width, so that curves lying on each other stay visible)."""
    fig, (ax,) = _fig()
    for k, (label, r) in enumerate(results.items()):
        s = np.linalg.norm(r.tangential_displacement, axis=1) * 1e6
        ax.plot(s, r.tangential_magnitude, color=f"C{k}", label=label, ls=("-", "--", ":", "-.")[k % 4],
                lw=2.5 - 0.6 * (k % 3))
    ax.set_xlabel("tangential displacement |s| [µm]")
    ax.set_ylabel("tangential force |T| [N]")
    ax.legend(fontsize=8)
    return fig


def gradation_figure(envelope: dict, fit=None, *, title: str = "") -> Figure:
    """Mass-% passing on a log sieve axis: curves (label -> Gradation), and the fitted mass CDF
    rescaled to the whole aggregate (dashed) when ``fit`` = (SizeDistribution, Gradation)."""
    fig, (ax,) = _fig()
    for label, g in envelope.items():
        ls = "-" if "mean" in label or len(envelope) == 1 else "--"
        ax.semilogx(g.sieve_mm, g.passing, ls, marker="o", ms=3, color="k" if ls == "-" else "grey",
                    label=label)
    if fit is not None:
        dist, g = fit
        d = np.linspace(dist.lower, dist.upper, 300)
        p_cut = float(g.passing_at(dist.lower))
        ax.semilogx(d * 1e3, p_cut + (100 - p_cut) * dist.mass_cdf(d), color="C3", lw=2,
                    label=f"truncated normal fit (mu = {dist.mu * 1e3:.2f} mm, "
                          f"sigma = {dist.sigma * 1e3:.2f} mm)")
        ax.axvline(dist.lower * 1e3, color="C0", ls=":", lw=1)
        ax.text(dist.lower * 1e3, 95, " cut-off", color="C0", fontsize=8, va="top")
    ax.set_xlabel("sieve size [mm]")
    ax.set_ylabel("mass-% passing")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return fig


def mass_vs_number_figure(dist, stone_diameters=None) -> Figure:
    """Mass-% and number-% passing of the simulated fraction (and a sample's histogram)."""
    fig, (a1, a2) = _fig(2)
    d = np.linspace(dist.lower, dist.upper, 400)
    a1.plot(d * 1e3, 100 * dist.mass_cdf(d), label="mass-% passing")
    a1.plot(d * 1e3, 100 * dist.number_cdf(d), label="number-% passing")
    a1.set_xlabel("stone diameter d [mm]")
    a1.set_ylabel("% passing (stones above the cut-off)")
    a1.legend(fontsize=8)
    if stone_diameters is not None:
        a2.hist(np.asarray(stone_diameters) * 1e3, bins=40, density=True, color="0.7",
                label=f"{len(stone_diameters)} sampled stones")
        f_n = np.gradient(dist.number_cdf(d), d) * 1e-3
        a2.plot(d * 1e3, f_n, color="C1", label="number density")
        a2.plot(d * 1e3, dist.mass_pdf(d) * 1e-3, color="C0", label="mass density")
        a2.set_xlabel("stone diameter d [mm]")
        a2.set_ylabel("density [1/mm]")
        a2.legend(fontsize=8)
    return fig


def film_thickness_figure(series: dict, *, xlabel="binder content [mass-% of mix]") -> Figure:
    """Film thickness [mm] against a swept quantity, one line per label: (x, t [m])."""
    fig, (ax,) = _fig()
    for k, (label, (x, t)) in enumerate(series.items()):
        ax.plot(x, np.asarray(t) * 1e3, "o-", color=f"C{k}", label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("binder-phase film thickness t [mm]")
    ax.legend(fontsize=8)
    return fig


def weibull_figure(strength, radii=(1e-3, 2e-3, 4e-3, 8e-3), *, mark=None) -> Figure:
    """Failure probability against stress for several stone radii, and the size effect of the
    median strength (∝ r^{-3/m}). ``mark``: (stress [Pa], radius [m]) drawn as a point on its
    curve (the explorer's stone under a force)."""
    fig, (a1, a2) = _fig(2)
    s = np.logspace(6, 10, 400)
    for k, r in enumerate(radii):
        a1.semilogx(s / 1e6, strength.failure_probability(s, r), color=f"C{k}", label=f"r = {r * 1e3:g} mm")
    if mark is not None:
        sm, rm = mark
        pf = float(strength.failure_probability(sm, rm))
        a1.semilogx([sm / 1e6], [pf], "o", color="k", ms=7, mfc="none",
                    label=f"σ = {sm / 1e6:.3g} MPa: P_f = {pf:.3g}")
    a1.set_xlabel("stress σ_F [MPa]")
    a1.set_ylabel("failure probability P_f")
    a1.set_title(f"Weibull: σ0 = {strength.sigma0 / 1e6:.4g} MPa, m = {strength.modulus:.3g}")
    a1.legend(fontsize=8)
    r = np.logspace(-3, np.log10(8e-3), 50)
    a2.loglog(r * 1e3, strength.median(r) / 1e6, label="median")
    a2.loglog(r * 1e3, strength.mean(r) / 1e6, "--", label="mean")
    a2.set_xlabel("stone radius r [mm]")
    a2.set_ylabel("strength [MPa]")
    a2.set_title(f"size effect: median ∝ r^(-3/m) = r^{-3 / strength.modulus:.3f}")
    for axis in (a2.xaxis, a2.yaxis):
        axis.set_minor_formatter(NullFormatter())
    a2.legend(fontsize=8)
    return fig


def strengths_figure(radii, strengths, level=35e6) -> Figure:
    """Sampled strength against stone radius, with a stress level (default the paper's 35 MPa)."""
    fig, (ax,) = _fig()
    ax.semilogy(np.asarray(radii) * 1e3, np.asarray(strengths) / 1e6, ".", ms=2, alpha=0.5,
                label=f"{len(radii)} stones")
    ax.axhline(level / 1e6, color="C3", lw=1, label=f"{level / 1e6:g} MPa")
    ax.set_xlabel("stone radius r [mm]")
    ax.set_ylabel("strength σ_F [MPa]")
    ax.legend(fontsize=8)
    return fig


def compression_figure(result, radius: float, neighbour_radius: float, film_thickness: float,
                       intact=None) -> Figure:
    """One stone crushed between two others: force against the stone overlap h - 2t (with the
    unbroken response for comparison), and a sketch in the plane of the load axis and the fracture
    normal, where the fracture plane is seen edge-on."""
    from matplotlib.patches import Circle

    fig, (a1, a2) = _fig(2)
    delta = (result.penetration - 2 * film_thickness) * 1e6
    keep = delta > -2.0
    if intact is not None:
        a1.plot(delta[keep], intact.normal_force[keep], color="0.6", ls="--", label="unbreakable stone")
    a1.plot(delta[keep], result.normal_force[keep], color="C0", label="normal force at one contact")
    a1.axhline(result.critical_force, color="C3", ls=":", lw=1, label="F_max = σ_F R0s²")
    if result.fractured.any():
        k = int(np.argmax(result.fractured))
        a1.plot(delta[k], result.normal_force[k], "kx", ms=8, label="fracture")
    a1.set_xlabel("stone overlap h - 2t of each contact [µm]")
    a1.set_ylabel("force [N]")
    a1.legend(fontsize=8)
    r, rn = radius * 1e3, neighbour_radius * 1e3
    a2.add_patch(Circle((0, 0), r, color="0.6"))
    for s in (-1, 1):
        a2.add_patch(Circle((s * (r + rn), 0), rn, color="0.85"))
        a2.annotate("", xy=(s * r, 0), xytext=(s * (r + 2 * rn), 0),
                    arrowprops=dict(arrowstyle="->", color="C0"))
    if np.any(result.fracture_normal):
        a2.plot([-r, r], [0, 0], color="C3", lw=2.5, label="fracture plane (edge-on)")
        a2.annotate("", xy=(0, 0.8 * r), xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="C3"))
        a2.text(0.05 * r, 0.6 * r, "n_f", color="C3")
        a2.legend(fontsize=8, loc="upper right")
    a2.set_xlim(-(r + 2 * rn) * 1.05, (r + 2 * rn) * 1.05)
    a2.set_ylim(-1.3 * max(r, rn), 1.3 * max(r, rn))
    a2.set_aspect("equal")
    a2.set_xlabel("load axis x [mm]")
    a2.set_ylabel("along the plane normal n_f [mm]")
    return fig


def air_voids_figure(curves: dict, *, change: bool = True, title: str = "gyratory compaction") -> Figure:
    """Air voids per gyration: label -> (gyrations, air voids); change=True plots Va - Va(0)
    in percentage points, as the paper does. Air voids of several samples (one row each, e.g.
    seeds) are drawn as their mean with the band from the lowest to the highest."""
    fig, (ax,) = _fig()
    for label, (g, va) in curves.items():
        va = np.asarray(va, dtype=float)
        y = 100 * (va - va[..., :1]) if change else 100 * va
        if y.ndim == 2:
            line, = ax.plot(g, y.mean(axis=0), "o-", ms=3,
                            label=f"{label} (mean of {y.shape[0]}, band min-max)")
            ax.fill_between(g, y.min(axis=0), y.max(axis=0), color=line.get_color(), alpha=0.15, lw=0)
        else:
            ax.plot(g, y, "o-", ms=3, label=label)
    ax.set_xlabel("gyration")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("change of air voids [%-points]" if change else "air voids [%]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _samples(label, value, several):
    """(the samples, line width, legend name) of one entry of an ensemble figure: ``several``
    (a list of samples, e.g. seeds) -> thin lines of one colour and one legend entry."""
    if several:
        return value, 0.8, f"{label} ({len(value)} samples)"
    return [value], None, label


def force_distribution_figure(distributions: dict, *, title: str = "") -> Figure:
    """Cumulative distributions of F/R0s^2 (label -> values [Pa], in any order), log x. Several
    samples of one configuration (label -> a list of such arrays, e.g. seeds) are drawn as thin
    lines of one colour with one legend entry."""
    fig, (ax,) = _fig()
    if title:
        ax.set_title(title, fontsize=9)
    for label, value in distributions.items():
        several = isinstance(value, list) and len(value) > 0 and np.ndim(value[0]) == 1
        samples, lw, name = _samples(label, value, several)
        colour = None
        for f in samples:
            f = np.sort(np.asarray(f, dtype=float))
            if f.size == 0:
                continue
            line, = ax.semilogx(f / 1e6, np.arange(1, f.size + 1) / f.size, color=colour, lw=lw,
                                label=name if colour is None else None)
            colour = line.get_color()
    ax.set_xlabel("normalised contact force F / R$_{0s}^2$ [MPa]")
    ax.set_ylabel("cumulative fraction of contacts")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def cft_figure(curves: dict, *, title: str = "") -> Figure:
    """Compaction flow test: label -> (displacement, pressure, uplift) [m, Pa, m]; pressure and
    uplift against the strip displacement, side by side. Several samples of one configuration
    (label -> a list of such triples, e.g. seeds) are drawn as thin lines of one colour with one
    legend entry, so that an ensemble's spread is seen without a legend per sample."""
    fig, (a, b) = _fig(2)
    if title:
        fig.suptitle(title, fontsize=9)
    for label, value in curves.items():
        samples, lw, name = _samples(label, value, isinstance(value, list))
        colour = None
        for k, (d, p, u) in enumerate(samples):
            line, = a.plot(np.asarray(d) * 1e3, np.asarray(p) / 1e3, color=colour, lw=lw,
                           label=name if k == 0 else None)
            colour = line.get_color()
            b.plot(np.asarray(d) * 1e3, np.asarray(u) * 1e3, color=colour, lw=lw,
                   label=name if k == 0 else None)
    a.set_xlabel("strip displacement [mm]")
    a.set_ylabel("strip pressure [kPa]")
    b.set_xlabel("strip displacement [mm]")
    b.set_ylabel("uplift of the free surface [mm]")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def creep_figure(curves: dict, *, title: str = "") -> Figure:
    """Constant-load creep: label -> (time [s], vertical strain); several samples of one
    configuration (label -> a list of such pairs, e.g. seeds): thin lines of one colour, one
    legend entry."""
    fig, (ax,) = _fig()
    if title:
        ax.set_title(title, fontsize=9)
    for label, value in curves.items():
        samples, lw, name = _samples(label, value, isinstance(value, list))
        colour = None
        for t, e in samples:
            line, = ax.plot(t, 100 * np.asarray(e), color=colour, lw=lw,
                            label=name if colour is None else None)
            colour = line.get_color()
    ax.set_xlabel("time from the start of loading [s]")
    ax.set_ylabel("vertical strain [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def overlap_creep_figure(curves: dict, closed_form: dict | None = None) -> Figure:
    """One contact under a held force: label -> (time [s], overlap [m]); closed_form: label ->
    (time, overlap) drawn dashed."""
    fig, (ax,) = _fig()
    for label, (t, h) in curves.items():
        ax.plot(t, 1e3 * np.asarray(h), label=label)
    for label, (t, h) in (closed_form or {}).items():
        ax.plot(t, 1e3 * np.asarray(h), "k--", lw=1, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("overlap [mm]")
    ax.set_title("one contact under a held force")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def sample_figure(x, radius, *, color=None, title: str = "", clabel: str = "", strips=()) -> Figure:
    """A side view (x-z) and a top view (x-y) of the particles drawn as circles to scale [mm];
    ``strips``: rectangular loading strips to draw, each {"x0", "x1", "y0", "y1", "z"} [m] (the
    CFT's strip: its loaded face at height z), grey, in both views."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    x = np.asarray(x) * 1e3
    r = np.asarray(radius) * 1e3
    fig, axes = _fig(2, width=4.2, height=4.2)
    for ax, (c0, c1), name in zip(axes, ((0, 2), (0, 1)), ("side view (x-z)", "top view (x-y)"),
                                  strict=True):
        order = np.argsort(x[:, 3 - c1 - c0 if c1 == 2 else 2])
        patches = [Circle((x[k, c0], x[k, c1]), r[k]) for k in order]
        coll = PatchCollection(patches, edgecolor="k", linewidth=0.2, cmap="viridis")
        if color is not None:
            coll.set_array(np.asarray(color, dtype=float)[order])
        else:
            coll.set_facecolor("0.7")
        ax.add_collection(coll)
        lo_y, hi_y = x[:, c1].min() - r.max(), x[:, c1].max() + r.max()
        for sp in strips:
            from matplotlib.patches import Rectangle

            x0, x1 = 1e3 * sp["x0"], 1e3 * sp["x1"]
            if c1 == 2:         # side view: the strip as a block standing on its face z
                z = 1e3 * sp["z"]
                ax.add_patch(Rectangle((x0, z), x1 - x0, 2.0 * r.max(), facecolor="0.5", alpha=0.8,
                                       edgecolor="k", label="strip"))
                hi_y = max(hi_y, z + 2.0 * r.max())
            else:
                ax.add_patch(Rectangle((x0, 1e3 * sp["y0"]), x1 - x0, 1e3 * (sp["y1"] - sp["y0"]),
                                       facecolor="0.5", alpha=0.35, edgecolor="k"))
        ax.set_xlim(x[:, c0].min() - r.max(), x[:, c0].max() + r.max())
        ax.set_ylim(lo_y, hi_y)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm]" if c1 == 2 else "y [mm]")
        ax.set_title(name, fontsize=9)
    if color is not None:
        fig.colorbar(coll, ax=axes[-1], label=clabel, shrink=0.8)
    if title:
        fig.suptitle(title)
    return fig


def lever_ensemble_figure(runs: dict, reference: str, floor_pair: tuple[str, str],
                          quantities=(("voids_start", "air voids after the ramp"),
                                      ("voids_end", "air voids after the gyrations")),
                          wall_times: bool = True) -> Figure:
    """Levers judged on an ensemble: for each quantity, every seed's paired difference to the
    reference run of the same sample [%-points] (dots), their mean ± standard error (bar), and the
    chaos floor (grey band: the rms difference between the two runs of ``floor_pair``, which
    differ only by a last-bit perturbation); the x labels carry each lever's wall time relative
    to the reference (wall_times False: not, for runs gathered from runs made on different thread
    counts). runs: {lever: [{"seed", quantity..., "wall"}, ...]} in the same seed order."""
    fig, axes = _fig(len(quantities), width=5.6, height=4.2)
    ref = runs[reference]
    names = [k for k in runs if k != reference]
    wall = {k: sum(q["wall"] for q in runs[k]) / sum(q["wall"] for q in ref) for k in names}
    for ax, (key, title) in zip(axes, quantities, strict=True):
        a, b = runs[floor_pair[0]], runs[floor_pair[1]]
        floor = 100 * np.sqrt(np.mean([(p[key] - q[key]) ** 2 for p, q in zip(a, b, strict=True)]))
        ax.axhspan(-floor, floor, color="0.85", label=f"chaos floor ±{floor:.2f}")
        ax.axhline(0.0, color="k", lw=0.8)
        for j, name in enumerate(names):
            d = 100 * np.array([p[key] - q[key] for p, q in zip(runs[name], ref, strict=True)])
            ax.plot(np.full(d.size, j) + np.linspace(-0.15, 0.15, d.size), d, "o", ms=4, color=f"C{j}",
                    alpha=0.6)
            se = d.std(ddof=1) / np.sqrt(d.size) if d.size > 1 else 0.0
            ax.errorbar(j + 0.3, d.mean(), yerr=se, fmt="s", color=f"C{j}", capsize=3)
        labels = [f"{k}\n{wall[k]:.2f}x time" if wall_times else k for k in names]
        ax.set_xticks(range(len(names)), labels, fontsize=7, rotation=20)
        ax.set_ylabel(f"minus {reference} [%-points]")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7, loc="best")
    return fig


def law_comparison_figure(times, approach, results: dict, film_thickness: float) -> Figure:
    """One prescribed approach history (top, [mm]) and each law's normal force under it, one
    panel a law side by side (bottom): label -> ContactResult."""
    k = len(results)
    fig = Figure(figsize=(3.6 * k + 0.6, 5.2), layout="constrained")
    axd = fig.subplot_mosaic([["h"] * k, [f"f{i}" for i in range(k)]], height_ratios=[1, 1.6])
    ah = axd["h"]
    ah.plot(times, np.asarray(approach) * 1e3, color="k")
    ah.axhline(2e3 * film_thickness, color="grey", ls="--", lw=0.8)
    ah.annotate("2t: the stones touch", (times[0], 2e3 * film_thickness), xytext=(2, 3),
                textcoords="offset points", color="grey", fontsize=8, va="bottom")
    ah.set_ylabel("approach δ [mm]")
    ah.set_title("the drawn history: load at the rate, hold, unload past first contact", fontsize=9)
    for i, (label, r) in enumerate(results.items()):
        ax = axd[f"f{i}"]
        ax.plot(r.times, r.normal_force, color=f"C{i}")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel("time [s]")
        if i == 0:
            ax.set_ylabel("normal force [N]")
    return fig


def mix_figure(gradation, cutoff: float, stone_radii) -> Figure:
    """The sieve curve with the fines cut-off (below it: the binder phase), and the sampled
    stones' diameters."""
    fig, (a1, a2) = _fig(2, width=4.4, height=3.4)
    d = np.asarray(gradation.sieve_sizes) * 1e3
    a1.semilogx(d, gradation.passing, "o-", ms=3, color="C0")
    a1.axvspan(d[0], cutoff * 1e3, color="C1", alpha=0.15)
    a1.axvline(cutoff * 1e3, color="C1", lw=1)
    a1.text(cutoff * 1e3, 95, " cut-off", color="C1", fontsize=8, va="top")
    a1.text(d[0], 50, " fines +\n binder", color="C1", fontsize=8)
    a1.set_xlabel("sieve size [mm]")
    a1.set_ylabel("passing [%]")
    a1.set_title(gradation.name + (" (PLACEHOLDER)" if gradation.placeholder else ""), fontsize=9)
    dia = 2e3 * np.asarray(stone_radii)
    a2.hist(dia, bins=np.geomspace(dia.min(), dia.max() * 1.0001, 20), color="C0", alpha=0.8)
    a2.set_xscale("log")
    ticks = [q for q in (1, 2, 4, 8, 16, 32) if dia.min() / 1.5 <= q <= dia.max() * 1.5]
    a2.set_xticks(ticks, [f"{q:g}" for q in ticks])
    a2.xaxis.set_minor_formatter(NullFormatter())
    a2.set_xlabel("stone diameter [mm]")
    a2.set_ylabel("stones")
    a2.set_title(f"{dia.size} stones drawn", fontsize=9)
    return fig


def animation_frame_figure(frame: dict, *, vmax: float, title: str = "",
                           clabel: str = "largest contact force F/R0s² [MPa]") -> Figure:
    """One frame of a results folder's animation: a side view (x-z) of the stones whose centres
    lie in the slab |y - y_centre| < slab_half_width, coloured by ``frame["color"]`` (fractured
    stones drawn with a thick red edge), the walls of ``frame["walls"]`` (a plane wall: its
    trace in the x-z plane; a strip: a grey block). Keys: x, radius, color, fractured, walls,
    x_range, z_range, y_centre, slab_half_width (SI)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle

    x = np.asarray(frame["x"]) * 1e3
    r = np.asarray(frame["radius"]) * 1e3
    keep = np.abs(x[:, 1] - frame["y_centre"] * 1e3) < frame["slab_half_width"] * 1e3
    fig, (ax,) = _fig(1, width=5.4, height=4.2)
    order = np.flatnonzero(keep)[np.argsort(x[keep, 1])]
    patches = [Circle((x[k, 0], x[k, 2]), r[k]) for k in order]
    coll = PatchCollection(patches, cmap="inferno_r", edgecolor="0.3", linewidth=0.2)
    coll.set_array(np.asarray(frame["color"], dtype=float)[order])
    coll.set_clim(0.0, vmax)
    frac = np.asarray(frame.get("fractured", np.zeros(x.shape[0], bool)), dtype=bool)[order]
    coll.set_edgecolor(np.where(frac[:, None], [[0.85, 0.0, 0.0, 1.0]], [[0.3, 0.3, 0.3, 1.0]]))
    coll.set_linewidth(np.where(frac, 1.6, 0.2))
    ax.add_collection(coll)
    x_lo, x_hi = frame["x_range"][0] * 1e3, frame["x_range"][1] * 1e3
    for wall in frame.get("walls", []):
        if wall["kind"] == "plane":
            p, n = np.asarray(wall["point"]) * 1e3, np.asarray(wall["normal"])
            xs = np.array([x_lo, x_hi])
            ax.plot(xs, p[2] - n[0] * (xs - p[0]) / n[2], color="C0", lw=2.5)
            tilt = math.hypot(n[0], n[1])
            if tilt > 0:      # a tilted plate: where it leans, seen from above
                ins = ax.inset_axes([0.74, 0.80, 0.18, 0.18])
                ins.add_patch(Circle((0, 0), 1.0, fill=False, color="0.4"))
                ins.annotate("", xy=(-n[0] / tilt, -n[1] / tilt), xytext=(0, 0),
                             arrowprops={"arrowstyle": "->", "color": "C0", "lw": 1.5})
                ins.set_xlim(-1.2, 1.2)
                ins.set_ylim(-1.2, 1.2)
                ins.set_aspect("equal")
                ins.axis("off")
                ins.set_title(f"tilt {math.degrees(math.asin(tilt)):.1f}°", fontsize=7)
        elif wall["kind"] == "strip":
            lo, hi, z = (q * 1e3 for q in (wall["x0"], wall["x1"], wall["z"]))
            ax.add_patch(Rectangle((lo, z), hi - lo, 0.15 * (x_hi - x_lo), color="0.5"))
    z_top = frame["z_range"][1] * 1e3
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(frame["z_range"][0] * 1e3, z_top)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(title, fontsize=9)
    fig.colorbar(coll, ax=ax, label=clabel, shrink=0.8)
    return fig
