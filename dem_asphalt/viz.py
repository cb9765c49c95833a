"""Plotting: pure matplotlib functions, data in, Figure out (no global state, no simulation).

Units on the axes are the teaching units (mm, N, MPa, s); the data passed in are SI.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

__all__ = ["relaxation_modulus_figure", "ramp_figure", "contact_history_figure",
           "speed_vs_error_figure", "regimes_figure", "tangential_figure", "gradation_figure",
           "mass_vs_number_figure", "film_thickness_figure"]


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
                           component: str = "normal") -> Figure:
    """Force against time and against penetration for labelled ContactResults.

    component: "normal" (total), "binder" or "stone" part of the normal force.
    """
    fig, (a1, a2) = _fig(2)
    for k, (label, r) in enumerate(results.items()):
        f = getattr(r, f"{component}_force")
        a1.plot(r.times, f, color=f"C{k}", label=label)
        a2.plot(r.penetration * 1e3, f, color=f"C{k}", label=label)
    for ax in (a1, a2):
        ax.axhline(0.0, color="k", lw=0.5)
    if film_thickness:
        a2.axvline(2e3 * film_thickness, color="grey", ls="--", lw=0.8)
        a2.text(2e3 * film_thickness, a2.get_ylim()[1], " 2t", va="top", color="grey")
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
    a2.semilogy(h[1:], np.maximum(result.normal_force[1:], 1e-12), "k")
    a2.set_ylabel("total force [N] (log)")
    a2.set_title(f"the jump in stiffness at h = {'t' if wall else '2t'}")
    return fig


def tangential_figure(results: dict) -> Figure:
    """|T| against tangential displacement for labelled ContactResults."""
    fig, (ax,) = _fig()
    for k, (label, r) in enumerate(results.items()):
        s = np.linalg.norm(r.tangential_displacement, axis=1) * 1e6
        ax.plot(s, r.tangential_magnitude, color=f"C{k}", label=label)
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
