"""Write the teaching notebooks from their cell sources (run, then execute them to store outputs).

    python notebooks/build_notebooks.py [01 05 ...]     (all, or only these)
    jupyter nbconvert --to notebook --execute --inplace notebooks/0*.ipynb

Cells whose printed numbers nbval checks start with ``# NBVAL_CHECK_OUTPUT``; the others only have
to run (the suite runs with --nbval-lax).
"""

from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent


def md(s):
    return nbf.v4.new_markdown_cell(s.strip())


def code(s):
    return nbf.v4.new_code_cell(s.strip())


SETUP = """
%matplotlib inline
import numpy as np
import dem_asphalt as da
from dem_asphalt import viz
from dem_asphalt.contacts import BinderFilmContact, simulate_contact, lee_radok
from dem_asphalt.materials import Binder, Stone
"""

NB01 = [
    md("""
# 01 — The Lee–Radok binder film: one contact

A particle in the model of Olsson, Jelagin & Partl (2019) is an elastic stone of radius $r$ in a
viscoelastic *binder-phase* film of thickness $t$. While only the films overlap ($0 < h < 2t$) the
contact force is the Lee–Radok solution for a sphere pressed into a viscoelastic body:

$$F_\\text{binder}(t) = C\\sqrt{R_{0b}} \\int_0^t G(t-s)\\, \\mathrm{d}\\big(h(s)^{3/2}\\big),
\\qquad C = \\tfrac83 \\text{ (two films)},\\; \\tfrac{16}{3} \\text{ (film on a rigid wall)}$$

with the generalised Maxwell (Prony) relaxation modulus
$G(t) = G_0\\,[1 - \\sum_i \\alpha_i (1 - e^{-t/\\tau_i})]$.

This notebook walks through $G(t)$, constant-rate loading against the closed form, hold and
relaxation, unloading into tension, and how fast and how accurate three ways of evaluating the
integral are. No DEM engine is built: `simulate_contact` drives one contact through a prescribed
history $h(t)$.

> **Placeholder data.** The binder sets used here (150 °C and 130 °C) are **PLACEHOLDER** test
> values: the paper's Table 1 is not available. They exercise the code; they are not measurements.
"""),
    code(SETUP),
    md("""
## 0. Try it first

The explorer of the app (`python -m dem_asphalt explore`): two stones of radius 4 mm whose films
just touch; their centres approach along the drawn history, and each law answers in its own panel
— the binder film of this notebook, the Burgers law most asphalt DEM uses (PLACEHOLDER constants)
and bare Hertz–Mindlin stones (which touch only at δ = 2t). Move the rate: the binder film's peak
grows with it, Hertz does not care. The sections below build each piece.
"""),
    code("""
from dem_asphalt.widgets import contact_explorer
contact_explorer()
"""),
    md("""
## 1. The relaxation modulus and its Prony terms

The paper multiplies the $\\alpha_i$ by the binder volume fraction $\\varphi_b$ of the binder phase
(binder + fines < 2 mm), so that $G_\\infty = G_0(1-\\varphi_b)$ stays positive. $\\varphi_b = 0.43$
is the SMA11, 6 % binder value of the mix-design worked example (§1.3).
"""),
    code("""
# NBVAL_CHECK_OUTPUT
phi_b = 0.43
binders = {f"{T:.0f} °C": Binder.at_temperature(T).scaled(phi_b) for T in (150, 130)}
for label, b in binders.items():
    print(f"{label}: G0 = {b.shear_modulus_0/1e6:.3g} MPa, G_inf = {b.long_time_modulus/1e6:.3g} MPa, "
          f"tau = {b.taus} s, placeholder = {b.placeholder}")
"""),
    code("""viz.relaxation_modulus_figure(binders)"""),
    md("""
## 2. Constant-rate loading against the closed form

For $h = v t$ the integral has a closed form with the Dawson integral $D$ (§11.2):
$\\Phi(t) = v^{3/2}[G_\\infty t^{3/2} + \\sum_i G_i \\tfrac32 \\tau_i^{3/2}(y_i - D(y_i))]$,
$y_i = \\sqrt{t/\\tau_i}$. The code never uses it: it advances the exact recursion
$q_i \\leftarrow e^{-\\Delta t/\\tau_i} q_i + G_i \\varphi_i \\Delta u$ step by step, which is exact
when $u = h^{3/2}$ is linear within a step. Fast loading feels $G_0$, slow loading $G_\\infty$.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
binder = binders["150 °C"]
t_film, r = 0.5e-3, 4e-3
law = BinderFilmContact(Stone(), binder, t_film)
R0b = 1 / (2 / (r + t_film))
C = 8 / 3 * np.sqrt(R0b)
h_end = 0.9e-3                                    # binder only: below 2t = 1 mm
times, sim, ref = {}, {}, {}
for rate in (1e-1, 1e-2, 1e-3):                   # m/s: 100, 10, 1 mm/s
    label = f"{rate*1e3:g} mm/s"
    t = np.linspace(0, h_end / rate, 801)
    res = simulate_contact(law, t, rate * t, stone_radii=(r, r))
    times[label], sim[label] = t, res.normal_force
    ref[label] = C * lee_radok.constant_rate_response(t, rate, binder)
    err = np.abs(sim[label][1:] - ref[label][1:]).max() / ref[label].max()
    print(f"{label:>9}: F(h = 0.9 mm) = {res.normal_force[-1]:.4f} N, max rel. error {err:.0e}")
"""),
    code("""viz.ramp_figure(times, sim, ref)"""),
    md("""
## 3. Hold and relaxation

Load in 10 ms to $h_0$ and hold: the force relaxes to the long-time share
$G_\\infty/G_0 = 1-\\varphi_b\\sum\\alpha_i$ of its instantaneous value.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
h0 = 0.8e-3
t = np.concatenate([np.linspace(0, 0.01, 101), np.linspace(0.0101, 5.0, 2000)])
res = simulate_contact(law, t, np.minimum(t / 0.01, 1) * h0, stone_radii=(r, r))
F_inst = C * binder.shear_modulus_0 * h0**1.5
print(f"F / F_instantaneous after 5 s: {res.normal_force[-1] / F_inst:.4f}  "
      f"(G_inf / G0 = {binder.long_time_modulus / binder.shear_modulus_0:.4f})")
viz.contact_history_figure({"ramp 10 ms, hold": res}, t_film)
"""),
    md("""
## 4. Unloading and tension

The recursion runs with the signed $\\Delta u$ on unloading too (D4). Relaxed branches then
pull: the binder force turns **tensile** before $h$ reaches 0. A bonded contact carries tension down
to the JKR pull-off force $F_c = 1.5\\pi w R_{0b}$; beyond it the bond breaks and the binder can only
push. The paper's $w$ = 0.01 J/mm² (10⁴ J/m²) is flagged in §3 as about five orders above a
physical bitumen surface energy; with it no binder contact here would ever break, so this cell uses
$w$ = 20 J/m² to show the mechanism.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
weak = BinderFilmContact(Stone(), binder, t_film, surface_energy=20.0)
t = np.linspace(0, 0.4, 8001)
h = np.interp(t, [0, 0.01, 0.2, 0.22, 0.4], [0, h0, h0, -0.05e-3, -0.05e-3])
res = simulate_contact(weak, t, h, stone_radii=(r, r))
F_c = weak.pull_off_force((r, r))
print(f"F_c = {F_c:.3f} N; most tensile force carried {res.normal_force.min():.3f} N; "
      f"bond broke at t = {t[np.argmax(~res.bonded)]:.4f} s")
viz.contact_history_figure({"load, hold, fast unload": res}, t_film)
"""),
    md("""
## 5. Speed against error

Three ways to evaluate the same integral, on a constant-rate and a load–hold–unload history,
against an adaptive-quadrature reference: the exact recursion (what the law uses), a direct
$O(n^2)$ quadrature of the convolution, and an explicit-Euler update of each Maxwell branch, which
is unstable once $\\Delta t > 2\\tau_i$. Cost is per contact and step, 50 contacts advanced together.
This is a small run; `python benchmarks/lee_radok_speed_error.py` is the full-size one.
"""),
    code("""
from dem_asphalt.benchmarking import lee_radok_speed_vs_error
rows = []
for history in ("constant_rate", "load_hold_unload"):
    rows += lee_radok_speed_vs_error(binder, history, steps=(25, 50, 100, 200, 400, 800),
                                     n_contacts=50, repeats=1)
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for row in rows:
    if row["steps"] in (25, 800):
        err = "unstable" if not np.isfinite(row["max_rel_error"]) else f"{row['max_rel_error']:.1e}"
        print(f"{row['history']:>16} | {row['scheme']:<24} | dt = {row['dt']:.5f} s | error {err}")
"""),
    code("""viz.speed_vs_error_figure([r for r in rows if r["history"] == "load_hold_unload"])"""),
    md("""
The recursion is second order and ~10× more accurate than the quadrature at the same step, at a
fraction of its cost (the quadrature's cost per step grows with the history length); explicit
Euler is first order and fails outright for $\\Delta t > 2\\tau_1$ = 33 ms.

## 6. Explore

Temperature (interpolated between the two PLACEHOLDER sets), loading rate, film thickness and
$\\varphi_b$ for a load–hold–unload cycle of one contact.
"""),
    code("""
from dem_asphalt.widgets import lee_radok_explorer
lee_radok_explorer()
"""),
]

NB02 = [
    md("""
# 02 — Binder film and stone: the full contact law

Once the films are pierced ($h > 2t$ between two particles, $h > t$ against a rigid wall) the stones
touch and a Hertz force adds to the binder force (paper Eq 6):

$$F = F_\\text{binder}(h, t) + F_\\text{stone}(h)\\,H(h - 2t),\\qquad
F_\\text{stone} = \\tfrac43 E^* \\sqrt{R_{0s}}\\,(h-2t)^{3/2}$$

with granite $E$ = 74 GPa, $\\nu$ = 0.15 (paper). Tangentially the binder sticks (viscoelastic, no
slip) and the stones follow Mindlin with Coulomb slip at $\\mu F_\\text{stone}$, $\\mu$ = 0.7.

Choices the paper leaves open are options with defaults (§0): binder radius from the film
surfaces (D2, placeholder), stone–wall contact at $h > t$ (D5, placeholder), binder tangential
stiffness proportional to the contact area with $c_t = 4$ (D6, placeholder). The binder set is the
**PLACEHOLDER** 150 °C set.
"""),
    code(SETUP),
    code("""
binder = Binder.at_temperature(150).scaled(0.43)
t_film, r = 0.5e-3, 4e-3
law = BinderFilmContact(Stone(), binder, t_film)
"""),
    md("""
## 1. Two regimes and the stiffness jump at 2t

Slow loading (1 mm/s) through $h = 2t$: the force is continuous (Hertz starts at zero force and
zero stiffness) but its slope jumps by orders of magnitude.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
t = np.linspace(0, 1.03e-3 / 1e-3, 4001)            # 1 mm/s to h = 1.03 mm
res = simulate_contact(law, t, 1e-3 * t, stone_radii=(r, r))
for h_mm in (0.5, 0.99, 1.01, 1.03):
    k = np.argmin(np.abs(res.penetration - h_mm * 1e-3))
    print(f"h = {h_mm:4.2f} mm: binder {res.binder_force[k]:8.3f} N, stone {res.stone_force[k]:8.2f} N")
"""),
    code("""viz.regimes_figure(res, t_film)"""),
    md("""
## 2. Pair against wall

A rigid wall carries no film: one film deforms ($C = 16/3$, radius $r + t$) and the stone touches
the wall once $h > t$, with the rigid-wall $E^* = E/(1-\\nu^2)$.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
t = np.linspace(0, 0.6, 3001)
h = 1e-3 * t                                         # to 0.6 mm: past t, below 2t
pair = simulate_contact(law, t, h, stone_radii=(r, r))
wall = simulate_contact(law, t, h, stone_radii=(r, None), wall=True)
k = np.argmin(np.abs(h - 0.45e-3))
print(f"binder force at h = 0.45 mm: wall / pair = {wall.binder_force[k] / pair.binder_force[k]:.3f} "
      f"(= 2 sqrt((r+t) / R0b) = {2 * np.sqrt((r + t_film) / ((r + t_film) / 2)):.3f})")
print(f"stones touching at h = 0.6 mm: pair {pair.stones_touching[-1]}, wall {wall.stones_touching[-1]}")
viz.contact_history_figure({"pair": pair, "wall": wall}, t_film)
"""),
    md("""
## 3. Cohesion: JKR pull-off and bond breaking

Load, hold, then pull apart at different speeds. The bond breaks at the same tensile force
$-F_c = -1.5\\pi w R_{0b}$ whatever the rate or the binder stiffness; once broken the binder can
only push, until the films separate and the contact is forgotten. ($w$ = 20 J/m² here instead of
the paper's 10⁴ J/m², which no binder contact reaches; see notebook 01.)
"""),
    code("""
# NBVAL_CHECK_OUTPUT
weak = BinderFilmContact(Stone(), binder, t_film, surface_energy=20.0)
F_c = weak.pull_off_force((r, r))
runs = {}
for speed in (0.02, 0.1):                            # unloading speed [m/s]
    t3 = 0.21 + 0.9e-3 / speed
    t = np.linspace(0, t3, 40001)
    h = np.interp(t, [0, 0.01, 0.21, t3], [0, 0.8e-3, 0.8e-3, -0.1e-3])
    res = simulate_contact(weak, t, h, stone_radii=(r, r))
    runs[f"pull at {speed * 1e3:g} mm/s"] = res
    print(f"{speed * 1e3:5.0f} mm/s: most tensile force {res.normal_force.min():.4f} N (-F_c = {-F_c:.4f} N)")
viz.contact_history_figure(runs, t_film)
"""),
    md("""
## 4. Tangential: stick in the binder, Coulomb slip between stones

Shear at fixed $h$. In the binder regime the force grows without limit (the binder sticks, with a
stiffness $c_t G(t) \\pi a^2/(2t)$ that relaxes). With the stones touching, the Mindlin spring
$8G^*a_s$ saturates at $\\mu F_\\text{stone}$ and the contact slips.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
t = np.linspace(0, 0.1, 2001)
s = 20e-6 * t / t[-1]                                  # 20 um of shear in 0.1 s
films = simulate_contact(law, t, np.full_like(t, 0.8e-3), stone_radii=(r, r), tangential=s)
stones = simulate_contact(law, t, np.full_like(t, 1.005e-3), stone_radii=(r, r), tangential=s)
print(f"binder only  (h = 0.800 mm): |T| at 20 um = {films.tangential_magnitude[-1]:.4f} N")
print(f"stones touch (h = 1.005 mm): |T| at 20 um = {stones.tangential_magnitude[-1]:.3f} N, "
      f"0.7 F_stone = {0.7 * stones.stone_force[-1]:.3f} N")
viz.tangential_figure({"binder only": films, "stones touching": stones})
"""),
    md("""
The binder part is added to the stone part in the stone regime, so the total exceeds
$\\mu F_\\text{stone}$ by the (small) binder shear force: the Coulomb cap acts on the stone part only
(D7).
"""),
]


NB04 = [
    md("""
# 04 — Mix design and packing

The paper builds its particles from a mix design: a sieve curve (mass-% passing), a binder content,
and a cut-off (2 mm) below which the fines are folded into the binder phase. All stones get one
binder-phase film thickness $t$ from Eq (1):

$$\\frac{4\\pi}{3}\\sum_i\\left[(r_i+t)^3 - r_i^3\\right] = V_\\text{fines} + V_\\text{binder}$$

The first half goes from the sieve curve to a set of stones and their film; the second packs the
stones into a container with the DEM engine.

> **Placeholder data.** The AC11 and SMA11 envelopes are **PLACEHOLDER** curves (§1.4):
> the paper's tables were not available. `SMA11S_DE` is a sourced German SMA 11 S mix design.
"""),
    code(SETUP + """
from dem_asphalt.mix import Gradation, MixDesign, fit_size_distribution, sample_stone_radii, film_thickness
"""),
    md("""
## 1. The sieve curve and its envelope
"""),
    code("""
sma = {f"SMA11 {c}": Gradation.preset("SMA11", c) for c in ("lower", "mean", "upper")}
sma_fit = fit_size_distribution(sma["SMA11 mean"])
viz.gradation_figure(sma, (sma_fit, sma["SMA11 mean"]), title="SMA11 (PLACEHOLDER envelope)")
"""),
    md("""
## 2. The fit

Only stones above the cut-off are simulated. The mass CDF of their diameter is modelled as a normal
distribution truncated to [2 mm, $d_{100}$] and fitted by least squares (§1.5).
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for name in ("SMA11", "AC11", "SMA11S_DE"):
    dist = fit_size_distribution(Gradation.preset(name))
    print(f"{name:>9}: mu = {dist.mu*1e3:.2f} mm, sigma = {dist.sigma*1e3:.2f} mm, "
          f"max residual {dist.residual:.3f}")
"""),
    md("""
## 3. Mass-% against number-%: why DEM needs the number distribution

A sieve curve counts **mass**. A DEM sample is built stone by stone, so it needs the **number**
distribution: one stone of diameter $d$ weighs $\\propto d^3$, hence $f_n(d) \\propto f_m(d)/d^3$.
Small stones dominate the count even where they are a small share of the mass.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for d_mm in (4, 5.6, 8, 11.2):
    print(f"d = {d_mm:4} mm: mass-% passing {100*sma_fit.mass_cdf(d_mm*1e-3):5.1f}, "
          f"number-% passing {100*sma_fit.number_cdf(d_mm*1e-3):5.1f}")
"""),
    md("""
## 4. A sampled set of stones

Inverse-CDF sampling of the number distribution, seeded: the same seed gives the same stones.
The paper uses about 5000 stones; this cell draws 5000.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
mix = MixDesign(sma["SMA11 mean"], binder_content=0.06)
radii, t, vol = mix.sample(n=5000, rng=2019)
print(f"{radii.size} stones, r = {radii.min()*1e3:.2f} ... {radii.max()*1e3:.2f} mm")
print(f"stone volume {vol.stone_volume*1e6:.0f} cm3, fines {vol.fines_volume*1e6:.0f} cm3, "
      f"binder {vol.binder_volume*1e6:.0f} cm3")
print(f"phi_b = {vol.binder_volume_fraction:.3f}, binder = {vol.binder_percent_of_solids:.1f} vol-% of solids, "
      f"film t = {t*1e3:.3f} mm")
"""),
    code("""viz.mass_vs_number_figure(sma_fit, 2 * radii)"""),
    md("""
## 5. Film thickness against binder content

More binder, thicker films; AC11 has more fines below 2 mm (38 % against 22 %), which also go into
the binder phase, so its films are thicker at the same binder content.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
contents = np.array([0.04, 0.05, 0.06, 0.07])
series = {}
for name in ("SMA11", "AC11"):
    films = [MixDesign(Gradation.preset(name), b).sample(n=5000, rng=2019)[1] for b in contents]
    series[name] = (100 * contents, films)
    print(name, " ".join(f"{x*1e3:.3f}" for x in films), "mm")
"""),
    code("""viz.film_thickness_figure(series)"""),
    md("""
## 6. The cut-off: the paper's main open question

Moving the cut-off from 2 mm to 1 mm or 4 mm changes what is a stone and what is binder phase.
For the same stone volume (here 500 cm³, a fifth of a CFT box) a lower cut-off means many more,
smaller particles (a smaller time step too) and a thinner film; a higher one fewer particles and
a thicker, more fines-rich film.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
rows = []
for cutoff in (1e-3, 2e-3, 4e-3):
    m = MixDesign(sma["SMA11 mean"], 0.06, cutoff=cutoff)
    r, t_c, v_c = m.sample(stone_volume=500e-6, rng=3)
    rows.append((cutoff, r.size, t_c, v_c.binder_volume_fraction))
    print(f"cut-off {cutoff*1e3:.0f} mm: {r.size:6d} stones, t = {t_c*1e3:.3f} mm, phi_b = {v_c.binder_volume_fraction:.3f}")
"""),
    code("""
viz.film_thickness_figure({"SMA11, 6 % binder": ([c * 1e3 for c, *_ in rows], [t for _, _, t, _ in rows])},
                          xlabel="cut-off size [mm]")
"""),
    md("""
The number of particles grows steeply as the cut-off falls: the count, not the mass, is what a
DEM run pays for. The full-size sample of the paper is `MixDesign(...).sample(n=5000, rng=...)`.

## 7. Packing: gas → settled bed

The paper builds its samples as a random "gas" at 30 % packing density that settles under
gravity. Here 80 SMA11 stones with their films (DEM radius $r + t$) in a 30 mm box, the binder-film
law with the **PLACEHOLDER** 150 °C binder scaled by $\\varphi_b$, mass scaling $S = 100$ (inertia
only) and local damping 0.2 while settling (a settling aid, **PLACEHOLDER**), until the kinetic
energy is below $10^{-5}\\sum m g z$. A full-size sample: `n=5000` in the CFT box or the gyratory
mould (the scenes that come next).
"""),
    code("""
# NBVAL_CHECK_OUTPUT
from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.engine import ParticleState, Simulation, open_box
from dem_asphalt.scenes import random_gas, settle
stones, t_p, v_p = MixDesign(sma["SMA11 mean"], 0.06).sample(n=80, rng=1)
law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(v_p.binder_volume_fraction), t_p)
gas, gas_height = random_gas(stones + t_p, 0.03, rng=1, packing_fraction=0.3)
bed = Simulation(ParticleState.from_stones(gas.copy(), stones, t_p, density=2650, mass_scaling=100),
                 law, dt=5e-6, walls=open_box(0.03), skin=5e-4)
result = settle(bed, threshold=1e-5, check_every=2000, max_steps=800_000, progress=False)
print(f"gas height {gas_height*1e3:.0f} mm; settled: {result.settled}")
"""),
    code("""
# how long and how high: a settling bed is chaotic, so these move with any change of arithmetic
# (another CPU, another contact rule) and are not checked
top = float(np.max(bed.state.x[:, 2] + bed.state.radius))
print(f"bed height {top*1e3:.0f} mm after {result.time:.2f} s")
"""),
    code("""
from matplotlib.figure import Figure
fig = Figure(figsize=(9, 4.5), layout="constrained")
for k, (pos, title) in enumerate(((gas, "gas at 30 %"), (bed.state.x, "settled bed"))):
    ax = fig.add_subplot(1, 2, k + 1, projection="3d")
    p = pos * 1e3
    ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=((stones + t_p) * 1e3 * 5.5) ** 2, c=stones * 1e3, cmap="viridis",
               alpha=0.85, edgecolors="k", linewidths=0.3)
    ax.set_zlim(0, gas_height * 1e3)
    ax.set_title(title); ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")
fig
"""),
]


NB03 = [
    md("""
# 03 — Weibull stone fracture

Stones fracture when the **stone part** of a contact force exceeds a critical force (paper Eq 8)

$$F_\\text{max} = \\sigma_{F,i}\\,R_{0s}^2,$$

with one strength $\\sigma_{F,i}$ per stone from a Weibull law (paper Eq 7) fitted to granite
indentation tests (Celma Cervera et al. 2017):

$$P_f(\\sigma_F) = 1 - \\exp\\!\\left[-\\left(\\frac{\\sigma_F}{\\sigma_0}\\right)^m \\frac{V}{V_\\text{ref}}\\right],
\\quad V = r^3,\\; \\sigma_0 = 386.5\\text{ MPa},\\; m = 3.87,\\; V_\\text{ref} = 244\\text{ mm}^3.$$

A fractured stone gets a fracture plane with its normal in a direction that carries no compression,
and loses stiffness for loads parallel to that plane: $\\psi = \\cos^p\\theta$ (p = 2,
**PLACEHOLDER**), with $\\theta$ the angle between the contact direction and the plane normal.
"""),
    code(SETUP + """
from dem_asphalt.fracture import WeibullStrength, StoneFracture, diametral_compression, critical_force
from dem_asphalt.mix import Gradation, sample_stone_radii
weibull = WeibullStrength()
"""),
    md("""
## 0. Try it first

The Weibull explorer of the app (`python -m dem_asphalt explore`): the failure probability of a
stone against stress for a few radii, and of your stone (radius r) under a force F that you type,
pressed against an equal stone (R0s = r/2, Eq 8). A force outside its range is refused on the
control. The sections below take Eq 7 and Eq 8 apart.
"""),
    code("""
from dem_asphalt.widgets import weibull_explorer
weibull_explorer()
"""),
    md("""
## 1. The Weibull law and its size effect

Bigger stones are weaker: the chance of containing a critical flaw grows with the volume, so the
median strength falls like $r^{-3/m} = r^{-0.775}$.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for r_mm in (1, 2, 4, 5.6, 8):
    r = r_mm * 1e-3
    print(f"r = {r_mm:3} mm: mean {weibull.mean(r)/1e6:6.0f} MPa, median {weibull.median(r)/1e6:6.0f} MPa")
"""),
    code("""viz.weibull_figure(weibull)"""),
    md("""
## 2. Strengths across an SMA11 gradation

One strength per stone, drawn once when the stone is created (D8), for 5000 stones of the
**PLACEHOLDER** SMA11 mean curve.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
radii = sample_stone_radii(Gradation.preset("SMA11"), n=5000, rng=2019)
strengths = weibull.sample(radii, rng=2019)
print(f"weakest stone {strengths.min()/1e6:.1f} MPa (r = {radii[strengths.argmin()]*1e3:.2f} mm), "
      f"median {np.median(strengths)/1e6:.0f} MPa")
"""),
    code("""viz.strengths_figure(radii, strengths)"""),
    md("""
## 3. Failure probability at the paper's 35 MPa·R² level

The paper reports a largest normalised contact force $F_\\text{max}/R^2$ of 35 MPa at gyration 100
and 0–4 fractured stones out of 5000. The Weibull law agrees: even if every stone reached that
level, only a few would be weaker than 35 MPa.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for r_mm in (4, 8):
    print(f"P(sigma_F < 35 MPa) at r = {r_mm} mm: {weibull.failure_probability(35e6, r_mm*1e-3):.2e}")
print(f"expected number of the 5000 stones weaker than 35 MPa: "
      f"{weibull.failure_probability(35e6, radii).sum():.2f}")
"""),
    md("""
## 4. One stone crushed between two others

A 4 mm stone between two 4 mm neighbours, squeezed along $x$ through the films and into stone
contact. Its stress is $\\sigma = -(2rF/V)\\,e_x e_x$: the $y$ and $z$ directions carry no
compression, so once $F_\\text{stone} > F_\\text{max}$ the stone splits with a plane that contains
the load axis (Brazilian-type splitting), and its stiffness for the loads along $x$ (parallel to the
plane) drops to ~0. Here its strength is set to 35 MPa so that it breaks within the plot.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), film_thickness=0.5e-3)
h = np.concatenate([np.linspace(0, 1e-3, 200, endpoint=False), 1e-3 + np.linspace(0, 40e-6, 2001)])
t = np.linspace(0, 1.2, h.size)
crush = diametral_compression(law, t, h, radius=4e-3, neighbour_radius=4e-3, strength=35e6)
k = int(np.argmax(crush.fractured))
print(f"F_max = {crush.critical_force:.1f} N; fractured at h = {h[k]*1e3:.4f} mm with F_stone = "
      f"{crush.stone_force[k]:.1f} N; plane normal {np.round(crush.fracture_normal, 6)}; "
      f"force one step later {crush.normal_force[k+1]:.3f} N")
"""),
    code("""
unbreakable = diametral_compression(law, t, h, radius=4e-3, neighbour_radius=4e-3, strength=1e12)
viz.compression_figure(crush, 4e-3, 4e-3, 0.5e-3, intact=unbreakable)
"""),
    md("""
A stone compressed from all sides (hydrostatic confinement) has no direction without compression
and does not fracture at any load until one opens (tested in `tests/test_fracture.py`).

The explorer at the top of this notebook lets you move σ0, m and the radius and see where a
stone under a given force sits on its curve.
"""),
]


NB05 = [
    md("""
# 05 — The DEM engine: time step, stability, energy

The engine advances particles with **velocity Verlet**: half kick, drift, forces at the new
positions, half kick. Forces are computed pair by pair (each pair independent, in parallel), then
summed per particle in a fixed order, so one and two threads give bitwise the same result. The
Python loop calls one compiled `advance(k)` per recorder interval, never once per step.

Sections 1–4 use the plain **Hertz–Mindlin** law of the peers' benchmark; section 5 runs the
paper's binder-film law in the engine and asks what mass scaling does to a slow compression.
"""),
    code("""
%matplotlib inline
import math
import time
import numpy as np
from matplotlib.figure import Figure
from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import InstabilityError, ParticleState, PlaneWall, Simulation, critical_time_step, open_box
R = 2e-3
def two_spheres(v0, law, dt):
    st = ParticleState(np.array([[0, 0, 0], [2 * R + 1e-5, 0, 0.0]]), np.array([R, R]), density=2700,
                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0, 0]]))
    return Simulation(st, law, dt=dt, gravity=(0, 0, 0), skin=1e-4)
"""),
    md("""
## 1. Two particles, step by step

Two 2 mm spheres (Y = 100 MPa, ν = 0.3) meet at 0.5 m/s. For an elastic Hertz contact the
duration is $2.87\\,(m^{*2}/(R^* Y^{*2} v))^{1/5}$; with damping the spheres leave at $e\\,v$.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
dt = 1e-7
records = {}
for e in (1.0, 0.5):
    law = HertzMindlin(restitution=e, friction=0.0)
    sim = two_spheres(0.5, law, dt)
    rec = sim.run(steps=4000, record_every=10, progress=False, recorders={
        "overlap": lambda s: 2 * R - np.linalg.norm(s.state.x[0] - s.state.x[1]),
        "force": lambda s: -s.force[0, 0],          # normal force, > 0 pushing apart
        "v_rel": lambda s: s.state.v[1, 0] - s.state.v[0, 0]})
    records[e] = rec
    touching = np.flatnonzero(rec["overlap"] > 0)
    print(f"e = {e}: contact lasted {(touching[-1] - touching[0] + 1) * 10 * dt * 1e6:.1f} us "
          f"(formula {law.contact_duration(sim.state.mass[0] / 2, R / 2, 0.5) * 1e6:.1f} us for e = 1), "
          f"exit speed / entry speed = {rec['v_rel'][-1] / 0.5:.4f}")
"""),
    code("""
fig = Figure(figsize=(10, 3.5), layout="constrained")
a1, a2 = fig.subplots(1, 2)
for e, rec in records.items():
    a1.plot(rec["time"] * 1e6, np.maximum(rec["overlap"], 0) * 1e6, label=f"e = {e}")
    a2.plot(np.maximum(rec["overlap"], 0) * 1e6, rec["force"], label=f"e = {e}")
a1.set_xlabel("time [µs]"); a1.set_ylabel("overlap [µm]"); a1.legend()
a2.axhline(0, color="k", lw=0.5)
a2.set_xlabel("overlap [µm]"); a2.set_ylabel("normal force [N]")
a2.set_title("damping: a loop (a small pull at the end)")
fig
"""),
    md("""
## 2. The critical time step, and beyond it

An explicit scheme is stable only while $\\Delta t < 2\\sqrt{m^*/k}$ for the stiffest contact,
with the Hertz tangent stiffness $k = 2Y^*\\sqrt{R^*\\delta}$. The engine refuses a time step above
its estimate for the stiffest expected contact, and a run whose actual contact gets stiffer than
that stops with a diagnostic instead of writing NaN. Two spheres resting on a floor:
"""),
    code("""
# NBVAL_CHECK_OUTPUT
law = HertzMindlin(restitution=0.5, friction=0.5)
st = ParticleState(np.array([[0, 0, R], [0, 0, 3 * R]]) * 0.9999, np.array([R, R]), density=2700)
print({k: f"{v:.3g} s" for k, v in critical_time_step(st, law).items()})
sim = Simulation(st, law, dt=1e-6, walls=[PlaneWall()], skin=1e-4)
sim.advance(50_000)
d = 2 * R - np.linalg.norm(sim.state.x[0] - sim.state.x[1])
crit = 2 * math.sqrt(sim.state.mass[0] / 2 / (2 * law.y_star * math.sqrt(R / 2 * d)))
print(f"resting pair overlap {d * 1e6:.2f} um, critical dt of that contact {crit:.3g} s")
sim.dt = 2 * crit
try:
    sim.advance(10)
except InstabilityError as err:
    print("stopped:", str(err).split(": dt")[0], "...")
print("positions finite:", bool(np.isfinite(sim.state.x).all()))
"""),
    md("""
## 3. Speed against error: the time step

The elastic collision conserves energy exactly in the continuum; the scheme's energy error during
the contact falls as $\\Delta t^2$ while the cost grows as $1/\\Delta t$.
"""),
    code("""
rows = []
for dt in (8e-7, 4e-7, 2e-7, 1e-7, 5e-8):
    sim = two_spheres(0.5, HertzMindlin(restitution=1.0, friction=0.0), dt)
    e0 = sim.energy()["total"]
    rec = sim.run(steps=int(4e-4 / dt), record_every=max(1, int(2e-6 / dt)), progress=False,
                  recorders={"E": lambda s: s.energy()["total"]})
    # the cost: the same run without the energy recorder (which would dominate), best of 3
    walls = []
    for _ in range(3):
        plain = two_spheres(0.5, HertzMindlin(restitution=1.0, friction=0.0), dt)
        t0 = time.perf_counter()
        plain.advance(int(4e-4 / dt))
        walls.append(time.perf_counter() - t0)
    rows.append((dt, np.abs(rec["E"] - e0).max() / e0, min(walls)))
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for dt, err, _ in rows:
    print(f"dt = {dt:.0e} s: max relative energy error during the contact {err:.1e}")
"""),
    code("""
fig = Figure(figsize=(5, 3.5), layout="constrained")
ax = fig.subplots()
ax.loglog([r[2] for r in rows], [r[1] for r in rows], "o-")
ax.tick_params(axis="x", which="minor", labelbottom=False)
for dt, err, wall in rows:
    ax.annotate(f"{dt:.0e} s", (wall, err), fontsize=7)
ax.set_xlabel("wall time [s]"); ax.set_ylabel("max relative energy error")
ax.set_title("velocity Verlet: error ∝ dt², cost ∝ 1/dt")
fig
"""),
    md("""
## 4. A small pour

300 spheres (2–4 mm) dropped into an open box, the peers' benchmark scene in miniature
(`python benchmarks/peers_pour.py` runs the full-size one against LIGGGHTS).
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
rng = np.random.default_rng(3)
n, side = 300, 7
grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
x = (grid + 0.5) * 8.4e-3 + rng.uniform(-2e-4, 2e-4, (n, 3))
r = rng.uniform(2e-3, 4e-3, n)
width = side * 8.4e-3
pour = Simulation(ParticleState(x, r, density=2700), HertzMindlin(), dt=1e-5, walls=open_box(width), skin=8e-4)
h0 = pour.state.x[:, 2].mean()
pour.run(steps=20_000, record_every=1000, progress=False)
print(f"mean height of the centres {h0 * 1e3:.0f} mm -> {pour.state.x[:, 2].mean() * 1e3:.0f} mm, "
      f"all inside the box: "
      f"{bool(((pour.state.x[:, :2] > 0) & (pour.state.x[:, :2] < width)).all() and (pour.state.x[:, 2] > 0).all())}")
"""),
    code("""
fig = Figure(figsize=(5, 4.5), layout="constrained")
ax = fig.add_subplot(projection="3d")
p = pour.state.x * 1e3
ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=(pour.state.radius * 1e3 * 4) ** 2, c=p[:, 2], cmap="viridis",
           edgecolors="k", linewidths=0.3)
ax.set_xlabel("x [mm]"); ax.set_ylabel("y [mm]"); ax.set_zlabel("z [mm]")
ax.set_title("settled bed after 0.2 s")
fig
"""),
    md("""
## 5. Mass scaling against a slow compression (binder-film law)

The laboratory tests last 100–200 s while the stone contacts need $\\Delta t \\sim 10^{-6}$ s.
Scaling the inertia (mass and moment of inertia, **not** the weight) by $S$ lets the time step grow
as $\\sqrt{S}$. It is harmless while inertia does not matter: the inertial number
$I = \\dot\\gamma\\, d\\sqrt{S\\rho/P}$ stays below about $10^{-3}$ (§10.2). The binder's
relaxation times are *not* scaled: loading rates stay physical.

Here: 60 stones of an SMA11 mix (6 % binder, 150 °C PLACEHOLDER binder) settled in a
30 × 30 mm box at S = 100, then, on copies of that one settled bed (`copy_sample`: positions,
velocities and every contact's film history carried bit for bit), a lid moved down at 2 mm/s
(quasi-static for this bed) for 1.5 mm, with S from 1 to 10⁴ set on the copy
(`set_mass_scaling`: $\\Delta t$ scaled with the critical step). The lid force is compared with the
S = 1 run at the same lid travel.
"""),
    code("""
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import copy_sample, prepare_sample
mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
lid = PlaneWall((0, 0, 1.0), (0, 0, -1))
bed = prepare_sample(mix, temperature_c=150, n_stones=60, container=("box", 0.03, 0.03), mass_scaling=100,
                     seed=4, extra_walls=[lid], fracture=False, progress=False)
k_lid, top = bed.extra_walls[0], bed.top()
curves = {}
for S in (1, 10, 100, 1000, 10000):
    sim = copy_sample(bed).sim        # the settled bed with its contact history, bit for bit
    sim.set_mass_scaling(S)           # dt scaled with the critical step: x sqrt(S / 100)
    sim.place_wall(k_lid, (0, 0, top))
    sim.set_wall_velocity(k_lid, (0, 0, -2e-3))
    t_lid, dt = sim.time, sim.dt
    t0 = time.perf_counter()
    rec = sim.run(duration=0.75, record_every=max(1, int(0.005 / dt)), progress=False,
                  recorders={"f": lambda s: s.wall_force(k_lid)[2]})
    curves[S] = ((rec["time"] - t_lid) * 2e-3, rec["f"], time.perf_counter() - t0, dt)
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
d_ref, f_ref, wall_ref, _ = curves[1]
work_ref = np.trapezoid(f_ref, d_ref)
rows5 = {}
for S, (d, f, wall, dt) in curves.items():
    f_on_ref = np.interp(d_ref, d, f)
    rms = np.sqrt(np.mean((f_on_ref - f_ref) ** 2)) / np.sqrt(np.mean(f_ref ** 2))
    work = np.trapezoid(f, d) / work_ref - 1
    rows5[S] = (rms, work, wall / wall_ref)
    print(f"S = {S:>5}: dt = {dt:.1e} s, lid work {100 * work:+5.1f} %, rms force deviation {100 * rms:5.1f} % "
          "(both against S = 1)")
"""),
    code("""
for S, (rms, work, wall) in rows5.items():
    print(f"S = {S:>5}: wall time / wall time at S = 1: {wall:.2f}")
"""),
    code("""
fig = Figure(figsize=(10, 3.5), layout="constrained")
a1, a2 = fig.subplots(1, 2)
for S, (d, f, wall, dt) in curves.items():
    a1.plot(d * 1e3, f, label=f"S = {S}")
S_list = [S for S in rows5 if S > 1]
a2.semilogx([rows5[S][2] for S in S_list], [100 * abs(rows5[S][1]) for S in S_list], "o-",
             label="|lid work deviation|")
a2.semilogx([rows5[S][2] for S in S_list], [100 * rows5[S][0] for S in S_list], "s--", label="rms force deviation")
for S in S_list:
    a2.annotate(f"S={S}", (rows5[S][2], 100 * rows5[S][0]), fontsize=8)
a1.set_xlabel("lid travel [mm]"); a1.set_ylabel("lid force [N]"); a1.legend(fontsize=8)
a2.set_xlabel("wall time / wall time at S = 1"); a2.set_ylabel("deviation from S = 1 [%]"); a2.legend(fontsize=8)
from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter
a2.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0))); a2.xaxis.set_major_formatter(FormatStrFormatter("%g"))
a2.xaxis.set_minor_formatter(NullFormatter())
a2.set_title("mass scaling: speed against error")
fig
"""),
    md("""
What the table and the figure show, read honestly (every run starts from the same settled bed,
its films carrying their history, so no run starts with a jolt):

* S = 10, 100 and 1000 give nearly the same lid force (S = 100 is the bed's own S, run
  unchanged); their works against S = 1 are +28, +24 and +22 %, within a few per cent of each
  other.
* S = 10⁴ shows inertia: a bump of the lid force in the first 0.4 mm, while the bed is
  accelerated, and +35 % of work.
* The price: S = 10, 100, 1000 and 10⁴ took about 0.33, 0.08, 0.03 and 0.01 of the S = 1 run's wall
  time here (one quiet run; the step grows as √S).
* S = 1, the true masses, lies 18–27 % (rms) below all the others over the whole travel. Not the
  time step: the same copy at S = 100 and a tenth of its step moved the lid work by 5e-5. Runs
  at S = 2 and 4 (made once beside this notebook, on the same copies) gave −9 % and −0.6 % of
  work against S = 100: the change sits between S = 1 and 4. Why the unscaled bed is softer is not
  resolved here (one sample of 60 stones, one seed: no chaos floor is measured in this notebook).
* So "S is harmless" is not a property of S alone: it has to be checked on the quantity a test
  reports, on a sample large enough to average over stones. The scenes do this with the inertial
  number; `benchmarks/gyratory_levers.py` runs the gyratory test at S, S/4 and S/16 (and with
  graded scaling) on an ensemble of settled samples and reports the air voids against the chaos
  floor.
"""),
    md("""
The scenes choose S from the inertial number of their own loading (`quasi_static_mass_scaling`)
and report it with the results.
"""),
    md("""
## 6. Hard cases: where an explicit step breaks

**The stiffness jump at 2t.** Below h = 2t only the film carries the load; once the films are
pierced the stones' Hertz contact adds a spring three to four orders stiffer. The critical step
2√(m*/k) of the contact therefore falls by orders at h = 2t, and the time step has to be chosen
for the stones, not the film — unless the binder is glassy: at G0 = 1 GPa (a cold binder) the
film's own instantaneous stiffness is in the same range as the stones', and
`critical_time_step` adds it (docs/physics.md §10.1). Below: k = dF/dh of the law's own force at
its instantaneous modulus (one step of 1e-12 s from a fresh contact), for two 0.5 mm stones with
t = 50 µm, and the step a scene would take (0.2 of the normal estimate, dashed).
"""),
    code("""
import dataclasses
from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.contacts.binder_film import ContactHistory
from dem_asphalt.materials import Binder, Stone

r6, t6 = 0.5e-3, 0.05e-3
st6 = ParticleState.from_stones(np.array([[0.0, 0, 0], [0.01, 0, 0]]), np.full(2, r6), t6, density=2650,
                                mass_scaling=1)
m6 = 0.5 * st6.inertial_mass[0]

def f_instant(law, h):
    hist = ContactHistory.empty(1, law.binder.n_branches, tangential=False)
    return float(law.step(hist, np.array([h]), 1e-12, stone_radii=np.array([[r6, r6]])).normal[0])

binders6 = {"placeholder binder, 150 °C": Binder.at_temperature(150),
            "glassy binder, G0 = 1 GPa": dataclasses.replace(Binder.at_temperature(150), shear_modulus_0=1e9)}
h6 = np.linspace(0.25 * t6, 2 * t6 + 0.012 * r6, 300)
fig = Figure(figsize=(7, 3.8), layout="constrained")
ax = fig.subplots()
for (name, binder), colour in zip(binders6.items(), ("C0", "C3")):
    law6 = BinderFilmContact(Stone(), binder, t6)
    eps = 1e-10
    k6 = np.array([(f_instant(law6, h + eps) - f_instant(law6, h - eps)) / (2 * eps) for h in h6])
    est6 = critical_time_step(st6, law6)
    ax.semilogy(h6 / t6, 2 * np.sqrt(m6 / k6), color=colour, label=f"{name}: 2 sqrt(m*/k(h))")
    ax.axhline(0.2 * est6["normal"], color=colour, ls="--", lw=1, label=f"{name}: the scene's dt")
    print(f"{name}: normal estimate {est6['normal']:.3g} s, tangential {est6['tangential']:.3g} s")
ax.axvline(2.0, color="0.5", lw=0.8)
ax.text(2.02, ax.get_ylim()[1] / 3, "h = 2t: stones touch", fontsize=8)
ax.set_xlabel("film overlap h / t"); ax.set_ylabel("critical time step [s]")
ax.set_title("Two 0.5 mm stones, t = 50 µm: the step the contact allows")
ax.legend(fontsize=7, loc="center left")
fig
"""),
    md("""
The placeholder binder's film allows about 1e-4 s until the stones touch, a hundred times what the
stones allow after; the glassy film allows 2–4e-6 s, already close to the stones', and its
estimate (the stones' Hertz and the film in parallel) is 11 % shorter than the stones' alone. The
scenes' dashed steps stay well below both curves up to the 1 % overlap the estimate assumes.

**The film's shear at a contact's end (D17).** The paper's film shear spring (D6) is incremental:
T grows with the shear displacement and keeps its value when the contact shrinks, so a sheared
film that opens still carries its whole shear force until h reaches 0, where the contact resets
and the force drops to zero in one step. With D17 (the default) the stored film shear falls with
the film's stiffness, k ∝ h, and reaches zero with the contact. Below: one pair contact pressed to
h = t, sheared by 2 µm, then opened to h = 0 with no further shear, in steps of 10 µs.
"""),
    code("""
def open_a_sheared_contact(in_series, steps=100, dt=1e-5):
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), t6, shear_in_series=in_series)
    hist = ContactHistory.empty(1, law.binder.n_branches)
    rad, nrm = np.array([[r6, r6]]), np.array([[0.0, 0.0, 1.0]])
    h_path = np.concatenate([np.full(steps, t6), np.linspace(t6, -0.05 * t6, steps)])
    ds = np.concatenate([np.full(steps, 2e-6 / steps), np.zeros(steps)])
    shear = []
    for h, d in zip(h_path, ds):
        out = law.step(hist, np.array([h]), dt, stone_radii=rad, ds=np.array([[d, 0.0, 0.0]]), normal=nrm)
        shear.append(out.tangential[0, 0])
    return h_path[steps:], np.array(shear[steps:])

fig = Figure(figsize=(7, 3.5), layout="constrained")
ax = fig.subplots()
for in_series, label in ((False, "D6 alone (the paper's wording)"), (True, "D17: scaled with the film stiffness")):
    h_open, t_open = open_a_sheared_contact(in_series)
    ax.plot(h_open / t6, t_open * 1e3, "o-", ms=2, label=label)
    last = int(np.flatnonzero(h_open > 0)[-1])        # the last step with the films in contact
    print(f"{label}: shear force at h = {h_open[last] / t6:.3f} t: {t_open[last] * 1e3:.3g} mN, "
          f"one step later (h <= 0): {t_open[last + 1] * 1e3:.3g} mN")
ax.set_xlabel("film overlap h / t (opening: right to left)"); ax.set_ylabel("film shear force [mN]")
ax.set_title("A sheared binder contact opens")
ax.invert_xaxis(); ax.legend(fontsize=8)
fig
"""),
    md("""
With D6 alone the shear force (relaxing slowly through the binder's branches) is still there at the
last step before the contact opens and vanishes in one step; with D17 it goes to zero with h. On
the quick gyratory run this one rule changed the result a lot: the air-void change over five
gyrations is −1.1 %-points with `shear_in_series=False` and −4.5 with D17, on the same seeded
sample (one sample: the locked-in shear of shrinking contacts had acted as extra friction).

**The normal force at a bonded contact's end (D19).** A bonded film unloaded faster than it relaxes
is in tension when its surfaces part (h = 0). The paper's rule (D4) then resets the contact: the
tension drops to zero in one step. The default now lets the film stretch into a *neck*: for
−h_s < h ≤ 0 its Prony branches go on relaxing at u = 0 and the force fades linearly with the
stretch, F = (1 + h/h_s) F_LR, h_s = `film_stretch` × t (default t, a PLACEHOLDER); the JKR break
still applies. Below: one pair contact pressed to h = 0.8 t in 10 ms, held 20 ms, then pulled
apart to −1.5 t in 5 ms (steps of 10 µs), with both rules; the work is ∫F dh done on the contact
from the last step before the surfaces part, taken from the separating bodies.
"""),
    code("""
from dem_asphalt.contacts import simulate_contact
t_path = np.arange(0.0, 0.035 + 1e-9, 1e-5)
h_path = np.interp(t_path, [0.0, 0.010, 0.030, 0.035], [0.0, 0.8 * t6, 0.8 * t6, -1.5 * t6])
fig = Figure(figsize=(7, 3.5), layout="constrained")
ax = fig.subplots()
for stretch, label in ((0.0, "D4: reset at h = 0 (film_stretch = 0)"), (1.0, "D19: a neck to h = -t (default)")):
    law = BinderFilmContact(Stone(), Binder.at_temperature(150), t6, film_stretch=stretch)
    res = simulate_contact(law, t_path, h_path, stone_radii=(r6, r6))
    opening = t_path >= 0.030
    ax.plot(h_path[opening] / t6, res.normal_force[opening] * 1e3, "o-", ms=2, label=label)
    k = int(np.argmax(opening & (h_path <= 0)))
    jump = np.abs(np.diff(res.normal_force[opening])).max()
    work = res.work[-1] - res.work[k - 1]
    print(f"{label}: F at the last h > 0 {res.normal_force[k - 1] * 1e3:.3g} mN, largest one-step change "
          f"{jump * 1e3:.3g} mN, work from that step on {work * 1e9:.3g} nJ")
ax.axvline(0.0, color="0.5", lw=0.8)
ax.set_xlabel("film overlap h / t (opening: right to left)"); ax.set_ylabel("normal force [mN]")
ax.set_title("A bonded binder contact pulled apart")
ax.invert_xaxis(); ax.legend(fontsize=8)
fig
"""),
    md("""
With the reset the tension at h = 0 vanishes in one step; the neck carries it on and lets it fall
to zero by h = −t, so the largest change per step is the path's own rate, and the separating
bodies pay the neck's work (a test pulls a bonded pair apart in the engine and finds the kinetic
energy lost equal to that work). A neck can outlast the Verlet skin: the engine keeps a pair whose
rows are live in its list at every rebuild.

On the quick gyratory test (300 stones, five gyrations, three seeds 2019/7/11, the same settled
gas each) the neck is not a detail: after the ramp the sample is 1.5 %-points looser (45.4 against
43.9 % air voids, looser in all three), over the five gyrations it compacts by 5.6 instead of 5.0
%-points (mixed signs between seeds: +0.2, −0.8, −1.2), the median F/R0² at the last gyration is
14 % lower (in all three), and the largest F/R0² falls from 42–102 MPa to 14–30 MPa: the reset's
one-step drop of the tension had acted as an impulse on the stones. Three seeds are not an
ensemble; benchmarks/gyratory_levers.py measured the levers with the reset rule.
"""),
]


SCENE_SETUP = """
%matplotlib inline
import numpy as np
from dem_asphalt import viz
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CompactionFlowTest, GyratoryCompaction
"""

NB06 = [
    md("""
# 06 — The compaction flow test (CFT)

The CFT of Ghafoori Roozbahany et al. squeezes loose hot mix out from under a loading strip: a
box of 150 × 100 mm holds the sample, a 50 × 100 mm strip at one end moves down at 15 mm/min, and
the test records the **strip pressure** against the strip displacement and the **uplift** of the
free surface (the rise of the mean of the 10 highest material points). The paper simulates it
with about 5000 particles and reports a maximum uplift of 9 mm (4 % binder) and 6 mm (6 %), with
an initial compression before any uplift.

Here: a **quick** run (300 stones in a 60 × 40 mm box with a 20 mm strip, 5 mm of travel — the
start of the test only) at 4 % and 6 % binder. Everything runs from the mix design: stones drawn
from the gradation, film thickness from Eq (1), a gas at 30 % settled under gravity, then the
strip. The mass scaling is chosen by the scene from the inertial number (§10.2).

> **Placeholders.** The binder data (150 °C set), the SMA11 grading envelope and the quick-size
> box are PLACEHOLDERs; the fines cut-off is 4 mm here instead of 2 mm to keep the run short.
"""),
    code(SCENE_SETUP),
    code("""
# one run a cell, each about two minutes (run(progress=True) draws progress bars; they are off
# here because the notebook checker times out on the stream of bar updates of this cell)
results = {}
mix = MixDesign(Gradation.preset("SMA11"), 0.04, cutoff=4e-3)
print("compaction flow test, 4 % binder: settling, then 5 mm of strip travel ...")
results[0.04] = CompactionFlowTest(mix, 150.0, size="quick").run(progress=False)
print(f"done in {results[0.04].wall_time:.0f} s")
"""),
    code("""
mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
print("compaction flow test, 6 % binder: settling, then 5 mm of strip travel ...")
results[0.06] = CompactionFlowTest(mix, 150.0, size="quick").run(progress=False)
print(f"done in {results[0.06].wall_time:.0f} s")
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
for b, r in results.items():
    p = r.parameters
    print(f"binder {100 * b:.0f} %: t = {p['film_thickness_m'] * 1e3:.3f} mm, S = {p['mass_scaling']:.0f}, "
          f"I = {r.checks['inertial_number_early']:.1e}, "
          f"pressure at 5 mm {r.pressure[-1] / 1e3:.0f} kPa")
"""),
    code("""
viz.cft_figure({f"{100 * b:.0f} % binder": (r.displacement, r.pressure, r.uplift) for b, r in results.items()})
"""),
    md("""
Both samples first **compress** — the free surface goes down, not up — as the paper's simulation
does in the first millimetres. In the run stored in this notebook the 6 % mix came out the stiffer
one (the pressures printed above), against the paper's direction (more binder, a more compliant
response) — but one quick run cannot show that trend either way: under a 20 × 40 mm strip sit only a handful of stones, and whether one of them
reaches stone contact with the strip decides the
pressure. Which mix comes out stiffer changes with the seed at this size; the trend needs the
larger box of the slow test `test_more_binder_gives_a_more_compliant_cft_and_less_uplift` or the
paper size. The deformed 6 % sample after 5 mm (colour: height; red: the strip):
"""),
    code("""
r6 = results[0.06]
st = r6.sample.sim.state
fig = viz.sample_figure(st.x, st.radius, color=st.x[:, 2] * 1e3, clabel="z [mm]", title="6 % binder after 5 mm")
z_strip = (r6.parameters["strip_start_height_m"] - r6.displacement[-1]) * 1e3
fig.axes[0].plot([0, r6.parameters["strip_length_m"] * 1e3], [z_strip, z_strip], "r-", lw=3)
fig
"""),
    md("""
The whole test as a film: the stones in a slab through the middle of the box, coloured by each
stone's largest contact force F/R0s² (one colour scale for the run), the strip in grey. The same
picture comes from the command line for any results folder: `python -m dem_asphalt animate DIR`.
"""),
    code("""
import tempfile
from IPython.display import Image
from dem_asphalt.frames import write_animation

folder = r6.save(tempfile.mkdtemp(prefix="cft-"))
gif = write_animation(folder, every=2, mp4=False)[0]
Image(filename=gif)
"""),
    md("""
## The full-size test

`python -m dem_asphalt cft --size paper` runs the paper's box (5000 stones, 40 mm of travel, a
PLACEHOLDER range) and writes pressure, uplift, plots and VTK snapshots to `results/`. On two
cores this is a long run (hours); see the README for measured costs.
"""),
]

NB07 = [
    md("""
# 07 — Gyratory compaction

The gyratory compactor presses the sample in a cylindrical mould with a plate tilted 1° while the
tilt turns at 0.5 rev/s (30 rpm). The paper ramps 600 kPa over 1 s, then gyrates with the plate
force-controlled, and reports the change of air voids per gyration, the few stones that fracture
(0–4 of 5000) and the distribution of the normalised contact forces F/R² (largest 35 MPa at
gyration 100 with the new model).

Here: **quick** runs (200 stones in a 50 mm mould, 3 gyrations) for two temperatures and two
gradations. The full-size run is `python -m dem_asphalt gyratory --size paper` (5000 stones,
100 mm mould, 100 gyrations).

> **Placeholders.** Mould diameter (the paper does not state it), binder data at 130/150 °C,
> the SMA11/AC11 envelopes, the plate mass and the fines cut-off of 4 mm (instead of 2 mm, to keep
> the run short) are PLACEHOLDERs.
"""),
    code(SCENE_SETUP),
    code("""
runs = {}
for grading in ("SMA11", "AC11"):
    for temp in (150.0, 130.0):
        mix = MixDesign(Gradation.preset(grading), 0.06, cutoff=4e-3)
        runs[grading, temp] = GyratoryCompaction(mix, temp, n_stones=200, gyrations=3).run(progress=False)
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
for (grading, temp), r in runs.items():
    print(f"{grading} at {temp:.0f} °C: voids {100 * r.air_voids[0]:.1f} % -> {100 * r.air_voids[-1]:.1f} %, "
          f"fractured {r.fractured[-1]}, plate pressure {600 * (1 + r.checks['pressure_mean_deviation']):.0f} kPa")
"""),
    code("""
viz.air_voids_figure({f"{g} {t:.0f} °C": (r.gyration, r.air_voids) for (g, t), r in runs.items()})
"""),
    md("""
For each gradation the 130 °C sample ends the 1 s ramp looser (its stiffer binder resists the
load) and loses its voids more slowly in the first gyrations — the paper's trend. How large the
gap is varies from sample to sample at this size (a few hundred stones are a handful of stone
chains): `tests/test_scenes.py` averages four seeds
per temperature. No stone fractures in these short runs. The contact forces at the last gyration
(cumulative distribution of F/R0s², R0s the stone radius of the contact — the quantity that
Eq (8) compares with the Weibull strength):
"""),
    code("""
viz.force_distribution_figure({f"{g} {t:.0f} °C": r.force_distributions[3] for (g, t), r in runs.items()})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
r = runs["SMA11", 150.0]
f = r.force_distributions[3]
print(f"SMA11 150 °C, gyration 3: {f.size} compressive contacts, median F/R0s^2 {np.median(f) / 1e6:.2f} MPa, "
      f"max {f[-1] / 1e6:.1f} MPa; the weakest of the {r.sample.sim.state.n} stones has "
      f"sigma_F = {r.sample.sim.strength.min() / 1e6:.0f} MPa (Eq 7)")
"""),
    md("""
The SMA11 run at 150 °C as a film: the stones in a slab through the mould's axis, coloured by each
stone's largest contact force F/R0s² (one colour scale for the run; a fractured stone would be
edged red), the plate in blue and, top right, the direction it leans as the tilt turns. The
command line makes the same for any results folder: `python -m dem_asphalt animate DIR`.
"""),
    code("""
import tempfile
from IPython.display import Image
from dem_asphalt.frames import write_animation

folder = r.save(tempfile.mkdtemp(prefix="gyratory-"))
gif = write_animation(folder, every=2, mp4=False)[0]
Image(filename=gif)
"""),
    md("""
## How far one sample's answer moves by rounding alone

A packing of stones is chaotic: a change in the last bit of one number grows through the
contacts until the sample takes another path. So a difference between two runs means something
only when it exceeds what such a change does to the same sample — its *chaos floor*.
`perturb=True` (command line `--perturb`) measures it: the same seed settles the same sample, and
when the test begins every stone's coordinates move to the next double above them. The SMA11
run at 150 °C made again that way:
"""),
    code("""
from dem_asphalt.compare import compare, table

mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
moved = GyratoryCompaction(mix, 150.0, n_stones=200, gyrations=3, perturb=True).run(progress=False)
warm_dir = runs["SMA11", 150.0].save(tempfile.mkdtemp(prefix="gyratory-"))
cold_dir = runs["SMA11", 130.0].save(tempfile.mkdtemp(prefix="gyratory-"))
moved_dir = moved.save(tempfile.mkdtemp(prefix="gyratory-perturbed-"))
viz.air_voids_figure({"SMA11 150 °C": (r.gyration, r.air_voids),
                      "the same, every stone moved one unit in the last place": (moved.gyration, moved.air_voids),
                      "SMA11 130 °C": (runs["SMA11", 130.0].gyration, runs["SMA11", 130.0].air_voids)})
"""),
    md("""
The two SMA11 150 °C curves start from one settled sample and still part. `compare` sets the
results folders side by side: here 150 °C (RUN) against 130 °C (REFERENCE), of one seed, with
the perturbed 150 °C run giving the floor beside each difference and the ratio of the two
(`python -m dem_asphalt compare --run A --reference B --perturbed P` does the same from the
command line):
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_compare.py checks the comparison
print(table(compare([warm_dir], [cold_dir], [moved_dir])))
"""),
    md("""
On this run (the numbers are not checked, they move with the arithmetic) the temperature moves
the change of air voids by a few %-points, many times the floor, so one sample resolves it; the
median contact force moved by ten to twenty per cent from the perturbation alone, so a force
difference of that size between two single runs says nothing. A floor from one pair is one draw;
an ensemble of seeds bounds it (`--run A1 A2 --reference B1 B2 --perturbed P1 P2` gives the mean
difference with its standard error beside the rms floor). Notebook 09 judges the mass-scaling
and time-step levers this way, where the differences sought are near the floor.
"""),
    md("""
## The full-size run and its cost

`python -m dem_asphalt gyratory --size paper` writes the air voids per gyration, fractured
stones, contact-force distributions, plots and VTK snapshots. The mass scaling S is chosen from
the inertial number (§10.2) and reported; `benchmarks/gyratory_levers.py` shows how the air
voids move with S and with graded mass scaling, on an ensemble of samples.
"""),
]


NB08 = [
    md("""
# 08 — Creep, and the Burgers comparison

Most asphalt DEM uses the **Burgers contact law** (Itasca PFC, the paper's comparison model, its
Eq. 9): a Maxwell unit (spring $K_m$, dashpot $C_m$) in series with a Kelvin unit ($K_k \\parallel
C_k$), acting on the overlap $u$ of two particles,

$$F + \\Big[\\frac{C_k}{K_k} + C_m\\Big(\\frac1{K_k} + \\frac1{K_m}\\Big)\\Big]\\dot F
+ \\frac{C_k C_m}{K_k K_m}\\ddot F = C_m \\dot u + \\frac{C_k C_m}{K_k}\\ddot u ,
\\qquad K = E\\,\\bar R,\\; C = \\eta\\,\\bar R,$$

$\\bar R$ the mean radius of the pair (a wall: $R$), stepped with the trapezoidal (PFC) update; the
shear direction has the same form with shear moduli and a Coulomb slider (μ = 0.7). No tension
(the PFC option without bonds). This notebook puts it beside the paper's binder-film law: one
contact under a held force, a two-particle impact, then the constant-load creep test and the
gyratory compactor on the same samples.

> **Placeholders.** The paper takes its Burgers values from Chen, Jelagin & Partl (2019), which
> we could not read: every Burgers value here is a **PLACEHOLDER**. Section 1 uses the test set of
> §7.3 ($E_m$ = 2 MPa, $\\eta_m$ = 4·10⁴ Pa s, $E_k$ = 0.5 MPa, $\\eta_k$ = 2·10⁵ Pa s) —
> the same set from which the 150 °C binder placeholder was converted — so both laws describe
> one material. The length factor $\\bar R$ (Aspherix uses $2r$), the Poisson ratio of the shear
> moduli and the no-tension choice are PLACEHOLDERs too (all parameters of `BurgersContact`).
"""),
    code("""
%matplotlib inline
import time
import numpy as np
from dem_asphalt import viz
from dem_asphalt.contacts import BinderFilmContact, BurgersContact, simulate_contact_under_load
from dem_asphalt.engine import ParticleState, Simulation
from dem_asphalt.materials import Binder, Stone
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CreepTest, GyratoryCompaction
"""),
    md("""
## 1. One contact under a held force

Two stones of 4 mm radius in films of 0.5 mm carry a force switched on at t = 0 and held. The
film law's binder phase has a long-time modulus $G_\\infty = G_0(1-\\varphi_b) > 0$: the film
creeps to a finite overlap and stops (or, under a larger force, creeps until the stones touch at
$h = 2t$ and the Hertz contact holds). The Burgers contact on the same particles ($\\bar R$ =
4.5 mm) has no long-time stiffness: after its springs have taken up the load, the Maxwell dashpot
flows at $F/C_m$ for ever. Its closed form (dashed) is
$u(t) = F\\,[1/K_m + t/C_m + (1 - e^{-K_k t/C_k})/K_k]$.
"""),
    code("""
t = np.linspace(0.0, 3.0, 3001)
burgers = BurgersContact()                      # the PLACEHOLDER test set of §7.3
film = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), 0.5e-3)
curves, exact = {}, {}
for force in (0.2, 1.0):
    f = np.where(t > 0, force, 0.0)
    rb = simulate_contact_under_load(burgers, t, f, stone_radii=(4.5e-3, 4.5e-3))
    rf = simulate_contact_under_load(film, t, f, stone_radii=(4e-3, 4e-3))
    curves[f"Burgers, {force:g} N"] = (t, rb.penetration)
    curves[f"binder film, {force:g} N"] = (t, rf.penetration)
    km, cm, kk, ck = burgers.contact_parameters(4.5e-3)
    exact[f"closed form, {force:g} N"] = (t[1:], force * (1 / km + t[1:] / cm + (1 - np.exp(-kk * t[1:] / ck)) / kk))
viz.overlap_creep_figure(curves, exact)
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for label, (tt, h) in curves.items():
    print(f"{label:20s}: overlap at 1 s {h[1000] * 1e3:.3f} mm, at 3 s {h[-1] * 1e3:.3f} mm")
tt, h = curves["Burgers, 1 N"]
print(f"Burgers against its closed form: max deviation {np.max(np.abs(h[1:] - exact['closed form, 1 N'][1])) * 1e6:.2f} µm "
      f"(the first step's ramp: F dt/2 (1/C_m + 1/C_k) = {1.0 * 1e-3 / 2 * (1 / cm + 1 / ck) * 1e6:.2f} µm)")
"""),
    md("""
## 2. An impact: a linear law has one restitution

The Burgers law is linear in $u$, so two particles meeting at any speed part with the same
coefficient of restitution and after the same contact time (§11.6(c): $m^*$ = 1 g and
$K_m$ = 2·10⁴ N/m, $C_m$ = 50 N s/m, $K_k$ = 5·10³ N/m, $C_k$ = 20 N s/m give e = 0.625 and
0.716 ms); a Hertz-type contact, whose stiffness grows with the overlap, does not behave so.
Here the engine runs the impact (its compiled Burgers kernel) at three speeds.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
R = 0.01
rho = 2e-3 / (4 / 3 * np.pi * R**3)          # m = 2 g each: m* = 1 g
law = BurgersContact(maxwell_modulus=2e4 / R, maxwell_viscosity=50 / R, kelvin_modulus=5e3 / R,
                     kelvin_viscosity=20 / R, friction=0.0)
for v0 in (0.02, 0.2, 2.0):
    st = ParticleState(np.array([[0, 0, 0], [2 * R + 1e-6, 0, 0.0]]), np.array([R, R]), density=rho,
                       v=np.array([[v0 / 2, 0, 0], [-v0 / 2, 0, 0]]))
    sim = Simulation(st, law, dt=1e-6, gravity=(0, 0, 0), skin=1e-3)
    t_in = None
    for _ in range(3000):
        sim.advance(1)
        loaded = bool(sim.contacts["xi"][:, 0].any())
        t_in = sim.time if loaded and t_in is None else t_in
        if t_in is not None and not loaded:
            break
    e = -(sim.state.v[0, 0] - sim.state.v[1, 0]) / v0
    print(f"v0 = {v0:4.2f} m/s: e = {e:.3f}, contact time {(sim.time - t_in) * 1e3:.3f} ms")
"""),
    md("""
## 3. Constant-load creep: the paper's comparison

The creep test holds 600 kPa on the sample in the gyratory mould (ramped over 1 s, PLACEHOLDER).
The paper: with the new model the sample deforms quickly in the first ~2 s and then hardly at all
(the stones touch and carry the load); with Burgers contacts it deforms quickly and then keeps
creeping nearly linearly (the viscous term). Both runs below start from the same 200 stones
(same seed) in a 50 mm mould: the new model's particles are the stones wrapped in their films,
the Burgers law acts on the bare stones, as in the paper (D16). The scene Burgers values are a stiffer PLACEHOLDER set
($E_m$ = 50 MPa, $\\eta_m$ = 5·10⁸ Pa s, $E_k$ = 20 MPa, $\\eta_k$ = 2·10⁷ Pa s: a Kelvin time
of 1 s): the binder-phase set of section 1 would let the particles pass through each other under
600 kPa (the Burgers law has no stone contact to stop them).
"""),
    code("""
mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
scene_burgers = BurgersContact(maxwell_modulus=5e7, maxwell_viscosity=5e8, kelvin_modulus=2e7,
                               kelvin_viscosity=2e7)
creep, walls = {}, {}
for name, kw in (("binder-film model", {}), ("Burgers model", {"law": scene_burgers})):
    t0 = time.perf_counter()
    creep[name] = CreepTest(mix, 150.0, n_stones=200, hold_time=3.0, **kw).run(progress=False)
    walls[name] = time.perf_counter() - t0
viz.creep_figure({name: (r.time, r.strain) for name, r in creep.items()})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
for name, r in creep.items():
    e2 = np.interp(2.0, r.time, r.strain)
    print(f"{name:9s}: strain at 2 s {100 * e2:.1f} %, at 4 s {100 * r.strain[-1]:.1f} %, "
          f"growth after 2 s {100 * (r.strain[-1] - e2):.2f} %-points, dt = {r.parameters['dt'] * 1e6:.0f} µs")
"""),
    code("""
print({name: f"{w:.1f} s" for name, w in walls.items()})   # wall time: the Burgers run needs no stiff stone contact
"""),
    md("""
The binder-film model stops where the stones meet; the Burgers sample keeps flowing after the ramp. The
Burgers run is also several times cheaper: without the stiff stone (Hertz) contact its step is
set by $K_m$, about four times longer here (90 against 21 µs) even though it is chosen to give
the shortest Burgers contact at least 13 steps (`BurgersContact.steps_per_contact`: with fewer,
a nearly elastic rebound can gain energy, docs/physics.md §10.1). What this costs is the physics of the stone
skeleton: a Burgers sample has no stones to carry a load, only dashpots that eventually yield.

## 4. Gyratory compaction with both laws

The paper: the air-void curves of the two models are similar over the first 50 gyrations, and
with Burgers the voids go *negative* at long times (the overlaps are not subtracted from the
material volume, and Burgers contacts keep flowing into each other). Three quick gyrations on
the same 200 stones:
"""),
    code("""
gyr = {}
for name, kw in (("binder-film model", {}), ("Burgers model", {"law": scene_burgers})):
    gyr[name] = GyratoryCompaction(mix, 150.0, n_stones=200, gyrations=3, **kw).run(progress=False)
viz.air_voids_figure({name: (r.gyration, r.air_voids) for name, r in gyr.items()})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
for name, r in gyr.items():
    print(f"{name:9s}: voids {100 * r.air_voids[0]:.1f} % -> {100 * r.air_voids[-1]:.1f} % after 3 gyrations")
"""),
    md("""
The air voids of the Burgers run count the bare stones alone (D16: the binder content does not
enter its curve). After the ramp the two samples hold 42.3 % (binder film) and 43.6 % (Burgers); over
these three gyrations the Burgers sample loses more (6.4 against 4.8 %-points), most of it in the
first gyration (4.4 against 1.7), after which its curve flattens (1.2 and 0.8 against about 1.6
%-points a gyration, read from the figure). So the paper's
"similar for the first 50 gyrations" is seen here in direction only: one sample, three gyrations. Three gyrations are not the paper's 100, and the stiffness of the
PLACEHOLDER Burgers set decides how close the curves start: the run sizes are for teaching. For the full-size comparison build the scene with
`GyratoryCompaction(mix, 150, size="paper", law=BurgersContact(...))` (or `CreepTest(...,
size="paper", law=...)`): 5000 stones, 100 gyrations or 200 s of creep. The Burgers values
must come from the user: the paper's are not available (PLACEHOLDER).
"""),
]


NB09 = [
    md("""
# 09 — Speed against error: what each lever buys

Every run here trades wall time against some error. For one contact the yardstick is a closed
form (notebook 01: three ways to evaluate the Lee–Radok integral; notebook 08: the Burgers
update against its creep and impact solutions); for the engine it is the energy error of a
collision (notebook 05). For a **granular scene** there is no closed form, and a second
difficulty: a packing is chaotic — a nanometre-per-second change of the velocities sends the
stones' rearrangements down another path. So this notebook measures three things on the creep
test (quick size, 200 SMA11 stones, 600 kPa):

1. the **numerical error** of a lever (time step, mass scaling S), against a run at a finer
   setting from the *same settled sample*;
2. the **chaos floor**: the spread of runs from the same sample whose velocities differ by
   1 nm/s (a numerical error below it cannot be seen, let alone matter);
3. the **sample-to-sample spread** of three seeds: the statistical error of a 200-stone sample,
   the yardstick a study has to beat with more stones or more samples.

A lever is worth turning while its error is above the larger of the two floors.

> **Placeholders.** The binder data, the mould diameter, the plate mass and the fines cut-off
> (4 mm) are PLACEHOLDERs, as in notebooks 06–08; the conclusions are about this quick scene.
"""),
    code("""
%matplotlib inline
import time
import numpy as np
from dem_asphalt import viz
from dem_asphalt.mix import Gradation, MixDesign
from dem_asphalt.scenes import CreepTest, copy_sample

mix = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=4e-3)
test = CreepTest(mix, 150.0, n_stones=200, hold_time=2.0)
sample = test.prepare(progress=False)
dt0, s0 = sample.sim.dt, sample.sim.state.mass_scaling


def run(dt_factor=1.0, s_factor=1.0, kick=None):
    # one creep run from a copy of the settled sample; kick: a seed for a 1 nm/s velocity change
    smp = copy_sample(sample)
    smp.sim.set_mass_scaling(s0 * s_factor, dt=dt0 * dt_factor * np.sqrt(s_factor))
    if kick is not None:
        smp.sim.state.v[:] += np.random.default_rng(kick).normal(scale=1e-9, size=smp.sim.state.v.shape)
    t0 = time.perf_counter()
    r = test.run(progress=False, sample=smp)
    return r, time.perf_counter() - t0
"""),
    md("""
## 1. The time step

The default step is 0.2 of the stiffness estimate of `critical_time_step` (the stiffest stone
contact expected). Four runs from the same sample, at 2, 1, ½ and ¼ of it; the ¼ run is the
reference.
"""),
    code("""
runs = {f: run(dt_factor=f) for f in (2.0, 1.0, 0.5, 0.25)}
ref = runs[0.25][0]


def deviation(r):
    # the largest difference of the strain curves over the test [%-points]
    return 100 * np.max(np.abs(np.interp(ref.time, r.time, r.strain) - ref.strain))


viz.creep_figure({f"dt x {f:g}": (r.time, r.strain) for f, (r, w) in runs.items()})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
print(f"default dt = {dt0 * 1e6:.1f} µs, S = {s0:.0f}")
for f, (r, w) in runs.items():
    print(f"dt x {f:4.2f}: final strain {100 * r.strain[-1]:.1f} %, largest deviation from dt x 0.25 "
          f"{deviation(r):.1f} %-points")
"""),
    code("""
base = runs[1.0][1]
print({f"dt x {f:g}": f"{w / base:.2f} x the wall time of the default" for f, (r, w) in runs.items()})
"""),
    md("""
## 2. The chaos floor and the sample-to-sample spread

Three more runs at the default step, each with the velocities changed by about 1 nm/s, and
three fresh samples (seeds 1–3, each settled anew):
"""),
    code("""
kicked = [run(kick=k)[0] for k in (1, 2, 3)]
seeds = [CreepTest(mix, 150.0, n_stones=200, hold_time=2.0, seed=k).run(progress=False) for k in (1, 2, 3)]
viz.creep_figure({**{f"1 nm/s change {k}": (r.time, r.strain) for k, r in enumerate(kicked, 1)},
                  **{f"seed {k}": (r.time, r.strain) for k, r in enumerate(seeds, 1)}})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
default = runs[1.0][0]
floor = [100 * abs(r.strain[-1] - default.strain[-1]) for r in kicked]
spread = 100 * np.std([r.strain[-1] for r in seeds], ddof=1)
print(f"chaos floor: final strains differ by {min(floor):.1f}-{max(floor):.1f} %-points from the unperturbed run")
print(f"sample-to-sample: final strain {100 * np.mean([r.strain[-1] for r in seeds]):.1f} % "
      f"± {spread:.1f} %-points (standard deviation of 3 seeds)")
"""),
    md("""
## 3. Mass scaling

S multiplies the inertia of every particle (not its weight), so the stable step grows as
$\\sqrt S$: here S × 4 (twice the step) and S / 4 (half the step) against the default, each at
its own default step. Unlike the time step, S changes the physics (the inertial number,
§10.2), so the finer run is not closer to a converged answer of the same equations: it is closer
to the quasi-static test.
"""),
    code("""
mass = {q: run(s_factor=q) for q in (4.0, 1.0, 0.25)}
viz.creep_figure({f"S x {q:g}": (r.time, r.strain) for q, (r, w) in mass.items()})
"""),
    code("""
# not checked by nbval: a run of many particles is chaotic, its numbers move with any change
# of arithmetic (another CPU, another contact rule); tests/test_scenes.py checks the scenes
for q, (r, w) in mass.items():
    print(f"S x {q:4.2f} (S = {r.parameters['mass_scaling']:.0f}, dt = {r.parameters['dt'] * 1e6:.1f} µs): "
          f"final strain {100 * r.strain[-1]:.1f} %")
"""),
    code("""
print({f"S x {q:g}": f"{w / mass[1.0][1]:.2f} x the wall time" for q, (r, w) in mass.items()})
"""),
    md("""
## 4. Mass scaling on an ensemble, and graded mass scaling

One sample cannot judge S: the answer jumps with any perturbation. `benchmarks/gyratory_levers.py`
settles one gyratory sample per seed (300 stones, 50 mm mould, the paper's 2 mm cut-off, ten
seeds), copies it, and runs three gyrations on each copy with each lever; every difference is
*paired* (the lever minus the reference run on the same sample), and the chaos floor is measured
beside it (the same run with every position moved by one unit in the last place).

The levers: uniform S at the scene's choice, S/4 and S/16 (the reference), and **graded mass
scaling** (D21, `mass_scaling_radius="mean"`): with uniform S the smallest stones set the time
step (2√(m*/k) ∝ r√S), so stones below a reference radius r_ref are scaled by S (r_ref/r)² — each
gets the inertial number of an r_ref stone, and the step is set by r_ref instead of the smallest
stone. What it does to the stones of a quick 2 mm cut-off sample:
"""),
    code("""
from matplotlib.figure import Figure
from dem_asphalt.contacts import BinderFilmContact
from dem_asphalt.engine import ParticleState
from dem_asphalt.materials import Binder, Stone

mix2 = MixDesign(Gradation.preset("SMA11"), 0.06, cutoff=2e-3)
r2, t2, _ = mix2.sample(n=300, rng=np.random.default_rng(2019))
x2 = np.zeros((r2.size, 3))
law2 = BinderFilmContact(Stone(), Binder.at_temperature(150), t2)
uniform = ParticleState.from_stones(x2, r2, t2, mass_scaling=600.0)
graded = ParticleState.from_stones(x2, r2, t2, mass_scaling=600.0, mass_scaling_radius=float(np.mean(r2)))
fig = Figure(figsize=(5, 3.4), layout="constrained")
ax = fig.subplots()
order = np.argsort(r2)
ax.loglog(1e3 * r2[order], uniform.mass_scaling_factor[order], label="uniform S")
ax.loglog(1e3 * r2[order], graded.mass_scaling_factor[order], label="graded below the mean radius")
ax.set_xlabel("stone radius [mm]")
ax.set_ylabel("mass scaling of the stone S_i")
ax.legend()
fig
"""),
    code("""
# NBVAL_CHECK_OUTPUT
step_u = law2.critical_time_step(uniform)["normal"]
step_g = law2.critical_time_step(graded)["normal"]
print(f"critical step: uniform {step_u * 1e6:.1f} µs, graded {step_g * 1e6:.1f} µs "
      f"({step_g / step_u:.2f}x; mean / smallest stone radius {np.mean(r2) / r2.min():.2f})")
"""),
    md("""
The ensemble (the benchmark's stored runs, `data/levers/gyratory_levers_runs.json`; re-run with
`python benchmarks/gyratory_levers.py` and `--first-seed 2024 --append`, about 65 minutes on two
cores). Dots: one seed each;
squares: the mean ± its standard error; grey: the chaos floor; under each lever its wall time
relative to the reference.
"""),
    code("""
import json
from pathlib import Path

stored = json.loads((Path("..") / "data" / "levers" / "gyratory_levers_runs.json").read_text())
runs = stored["runs"]
names = list(runs)
viz.lever_ensemble_figure(runs, names[0], (names[2], names[3]))
"""),
    code("""
for name, rs in runs.items():
    end = 100 * np.mean([q["voids_end"] for q in rs])
    start = 100 * np.mean([q["voids_start"] for q in rs])
    wall = sum(q["wall"] for q in rs) / sum(q["wall"] for q in runs[names[0]])
    print(f"{name:26s} voids after the ramp {start:5.2f} %, after {stored['gyrations']} gyrations "
          f"{end:5.2f} %, wall time {wall:.2f} x the reference")
"""),
    md("""
### Is the reference converged? Is it the neck?

Two more sets of the same benchmark on the same ten settled samples. `--set reference` runs each
at uniform **S/64** (S ≈ 10, the reference now) and S/16 again; the S/16 runs repeat the stored
ones bit for bit (on one thread here, two there). `--set neck` runs the test without the neck of
D19 (`film_stretch=0`: a bonded film's tension drops to zero where its surfaces part, the rule
before D19; the samples settled with it) at uniform S/16, S, its perturbed copy and graded S
(`data/levers/gyratory_reference_runs.json`, `gyratory_neck_runs.json`). Below, every lever
against S/64; the wall-time labels are left off, as the sets ran on different thread counts.
"""),
    code("""
ref_runs = json.loads((Path("..") / "data" / "levers" / "gyratory_reference_runs.json").read_text())["runs"]
neck_runs = json.loads((Path("..") / "data" / "levers" / "gyratory_neck_runs.json").read_text())["runs"]
s64 = ref_runs["uniform S/64 (reference)"]
assert [q["seed"] for q in s64] == [q["seed"] for q in runs[names[0]]]
same = [a[k] == b[k] for a, b in zip(ref_runs["uniform S/16"], runs[names[0]], strict=True)
        for k in ("voids_start", "voids_end", "change", "median_f")]
print(f"S/16 again: {sum(same)} of {len(same)} numbers bit for bit as stored")
against_s64 = {"uniform S/64": s64, "uniform S/16": runs[names[0]], **{k: runs[k] for k in names[1:]}}
viz.lever_ensemble_figure(against_s64, "uniform S/64", (names[2], names[3]),
                          quantities=(("voids_end", "air voids after the gyrations"),
                                      ("change", "change over the gyrations")), wall_times=False)
"""),
    code("""
# NBVAL_CHECK_OUTPUT
se = (lambda d: d.std(ddof=1) / np.sqrt(d.size))
for name, rs in against_s64.items():
    d_end = 100 * np.array([q["voids_end"] - r["voids_end"] for q, r in zip(rs, s64, strict=True)])
    d_ch = 100 * np.array([q["change"] - r["change"] for q, r in zip(rs, s64, strict=True)])
    d_f = 100 * np.array([q["median_f"] / r["median_f"] - 1 for q, r in zip(rs, s64, strict=True)])
    if name != "uniform S/64":
        print(f"{name:26s} minus S/64: voids at the end {d_end.mean():+.2f} ± {se(d_end):.2f}, change "
              f"{d_ch.mean():+.2f} ± {se(d_ch):.2f} %-pt, median F/R0² {d_f.mean():+5.1f} ± {se(d_f):.1f} %")
"""),
    code("""
# the same, along S: the mean ± standard error of each uniform lever against S/64 (the scene's S
# is 600 or 700 by seed, from the sample's mean stone diameter)
from matplotlib.figure import Figure
scene_s = stored["scene_mass_scaling"]
by_s = {1 / 64: s64, 1 / 16: runs[names[0]], 1 / 4: runs[names[1]], 1.0: runs[names[2]]}
fig = Figure(figsize=(9, 3.2), layout="constrained")
axes = fig.subplots(1, 3)
for ax, (key, label, rel) in zip(axes, (("voids_end", "voids at the end minus S/64 [%-pt]", False),
                                        ("change", "change minus S/64 [%-pt]", False),
                                        ("median_f", "median F/R0² vs S/64 [%]", True)), strict=True):
    for s_val, rs in by_s.items():
        d = 100 * np.array([(q[key] / r[key] - 1) if rel else (q[key] - r[key]) for q, r in zip(rs, s64, strict=True)])
        ax.errorbar(s_val, d.mean(), yerr=se(d) if s_val != 1 / 64 else 0, fmt="s", color="C0", capsize=3)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("uniform mass scaling / the scene's S")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
fig
"""),
    code("""
# NBVAL_CHECK_OUTPUT
# the neck: S minus S/16 with the neck (the mass-scaling set) and without it (the neck set)
nk = list(neck_runs)
for lbl, (a, b, c, d) in {"uniform S": (neck_runs[nk[1]], neck_runs[nk[0]], runs[names[2]], runs[names[0]]),
                          'graded "mean", S': (neck_runs[nk[3]], neck_runs[nk[0]], runs[names[5]], runs[names[0]])}.items():
    for key in ("voids_end", "change"):
        without = 100 * np.array([p[key] - q[key] for p, q in zip(a, b, strict=True)])
        with_ = 100 * np.array([p[key] - q[key] for p, q in zip(c, d, strict=True)])
        print(f"{lbl:17s} {key:9s} minus S/16: with the neck {with_.mean():+.2f} ± {se(with_):.2f}, "
              f"without {without.mean():+.2f} ± {se(without):.2f}, paired difference "
              f"{(without - with_).mean():+.2f} ± {se(without - with_):.2f} %-pt")
"""),
    md("""
Why more mass should matter at an inertial number of 1e-3 or less: the inertial number compares
the stones' inertia with the confining pressure, but a stone here also rides on viscoelastic
films, and mass scaling keeps the films' relaxation times physical (§10.2). The period of a
stone of the mean radius on the instantaneous stiffness of its film, 2π √(m* S / k0), k0 =
(3/2) C √(R0b h) G0 (the film's dF/dh at the glassy modulus, h half the film thickness), set
beside the binder's shortest relaxation time τ1:
"""),
    code("""
# NBVAL_CHECK_OUTPUT
from dem_asphalt.scenes import relaxation_number

b150 = Binder.at_temperature(150)
r_mean = float(np.mean(r2))
film = BinderFilmContact(Stone(), b150, t2)
for s_val in (scene_s, scene_s / 16, scene_s / 64, 1.0):
    rx = relaxation_number(film, r_mean, Stone().density, s_val)
    print(f"S = {s_val:6.1f}: period {b150.taus[0] / rx * 1e3:5.1f} ms, tau_1 / period = {rx:5.2f}")
"""),
    md("""
At the scene's S a stone's motion on its films is slower than the binder's main relaxation
(τ1 = 16.6 ms, a period of about 41 ms): the film is a dashpot to it. At the real mass the
period is about a tenth of τ1, and the film is a glassy spring to it. Mass scaling moves the
stones across the binder's time scale, which the inertial number does not see; at S/64 (S ≈ 10)
the period is still a third of τ1. This is a reading of the numbers, not a measurement. Every
run records this ratio (`relaxation_number` in its `parameters.json`, the function
`scenes.relaxation_number`), and `relaxation_target=` (`--relaxation-target`) caps the scene's S
at a ratio of your choice; whether any ratio short of the real mass is enough is what the test
at S = 1 says.

### At the real mass

`--set unscaled` runs the same settled samples with no mass scaling at all (S = 1, dt 0.69 µs:
23–26 minutes a seed on one thread) against uniform S/64; with `--reuse` the S/64 runs are
the reference set's stored ones (the same sample and lever; on seed 2019, run again, they
repeated bit for bit). Every lever against S = 1, on the seeds that have it
(`data/levers/gyratory_unscaled_runs.json`):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
real = json.loads((Path("..") / "data" / "levers" / "gyratory_unscaled_runs.json").read_text())["runs"]
s1 = real["S = 1, no mass scaling (reference)"]
seeds1 = [q["seed"] for q in s1]
pick = (lambda rs: [next(q for q in rs if q["seed"] == k) for k in seeds1])
against_s1 = {"uniform S/64": pick(s64), "uniform S/16": pick(runs[names[0]]), "uniform S/4": pick(runs[names[1]]),
              "uniform S": pick(runs[names[2]]), 'graded "mean", S/4': pick(runs[names[4]]),
              'graded "mean", S (the default)': pick(runs[names[5]])}
print(f"seeds {seeds1}: S = 1 voids after the ramp {100 * np.mean([q['voids_start'] for q in s1]):.2f} %, "
      f"at the end {100 * np.mean([q['voids_end'] for q in s1]):.2f} %")
for name, rs in against_s1.items():
    d = {key: 100 * np.array([q[key] - r[key] for q, r in zip(rs, s1, strict=True)])
         for key in ("voids_start", "voids_end", "change")}
    d["median_f"] = 100 * np.array([q["median_f"] / r["median_f"] - 1 for q, r in zip(rs, s1, strict=True)])
    pm = (lambda a: f"{a.mean():+.2f}" + (f" ± {se(a):.2f}" if a.size > 1 else ""))
    print(f"{name:31s} minus S = 1: after the ramp {pm(d['voids_start'])}, at the end {pm(d['voids_end'])}, "
          f"change {pm(d['change'])} %-pt, median F/R0² {pm(d['median_f'])} %")
"""),
    code("""
# along S, against S = 1 (mean ± standard error over the seeds that have S = 1). Each seed's
# scene S (600 or 700) from its dt: uniform scaling moves dt as sqrt(S), so S = (dt_S / dt_1)^2
s_scene = np.mean([(q["dt"] / r["dt"]) ** 2 for q, r in zip(against_s1["uniform S"], s1, strict=True)])
# the grey band: the chaos floor at S = 1 (rms of the seven pairs of a run and its last-bit
# perturbed copy, --set real-chaos): how far one run lies from another that differs only by
# rounding; a mean over n seeds resolves about floor / sqrt(n)
chaos1 = json.loads((Path("..") / "data" / "levers" / "gyratory_real_chaos_runs.json").read_text())["runs"]
pairs1 = list(zip(chaos1["S = 1, perturbed"], chaos1["S = 1, no mass scaling (reference)"], strict=True))
floor1 = {key: 100 * np.sqrt(np.mean([((q[key] / r[key] - 1) if key == "median_f" else (q[key] - r[key])) ** 2
                                       for q, r in pairs1]))
          for key in ("voids_end", "change", "median_f")}
factor = {"uniform S/64": 1 / 64, "uniform S/16": 1 / 16, "uniform S/4": 1 / 4, "uniform S": 1.0,
          'graded "mean", S/4': 1 / 4, 'graded "mean", S (the default)': 1.0}
fig = Figure(figsize=(9, 3.2), layout="constrained")
axes = fig.subplots(1, 3)
for ax, (key, label, rel) in zip(axes, (("voids_end", "voids at the end minus S = 1 [%-pt]", False),
                                        ("change", "change minus S = 1 [%-pt]", False),
                                        ("median_f", "median F/R0² vs S = 1 [%]", True)), strict=True):
    for kind, marker, color in (("uniform", "s-", "C0"), ("graded", "^", "C1")):
        xs, ys, es = ([1.0], [0.0], [0.0]) if kind == "uniform" else ([], [], [])
        for name, rs in against_s1.items():
            if name.startswith(kind):
                d = 100 * np.array([(q[key] / r[key] - 1) if rel else (q[key] - r[key])
                                    for q, r in zip(rs, s1, strict=True)])
                xs.append(factor[name] * s_scene)
                ys.append(d.mean())
                es.append(se(d) if d.size > 1 else 0.0)
        ax.errorbar(xs, ys, yerr=es, fmt=marker, color=color, capsize=3,
                    label="uniform" if kind == "uniform" else "graded (mean radius)")
    ax.axhline(0, color="k", lw=0.8)
    ax.axhspan(-floor1[key], floor1[key], color="0.85", zorder=0,
               label="chaos floor at S = 1 (one run, rms)")
    ax.set_xscale("log")
    ax.set_xlabel("mass scaling S")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)
fig
"""),
    md("""
The two cheapest runs nearest the real mass (`--set near-real --reuse`, on the seeds it has run;
its S = 1 runs are those above): graded scaling at S = 1 (only the stones below the mean radius
are made heavier, to that stone's inertia, so the smallest no longer set the step) and uniform
S = 4 (half the steps of S = 1); graded scaling at S = 1 at twice its dt (`--set near-real-dt`,
a quarter of the steps of S = 1); whether what moves between S = 1 and S = 4 is the mass or the
step (`--set real-dt`: S = 1 at twice its dt, the dt of S = 4); and the chaos floor at the real
mass (`--set real-chaos`: S = 1 and its copy with every position moved by one unit in the last
place, whose rms difference is the floor):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
pm = (lambda a: f"{a.mean():+.2f}" + (f" ± {se(a):.2f}" if a.size > 1 else ""))
for store in ("gyratory_near_real", "gyratory_near_real_dt", "gyratory_real_dt", "gyratory_real_chaos"):
    near = json.loads((Path("..") / "data" / "levers" / f"{store}_runs.json").read_text())["runs"]
    ref_n = near["S = 1, no mass scaling (reference)"]
    print(store, "seeds", [q["seed"] for q in ref_n])
    for name in list(near)[1:]:
        rs = near[name]
        d = {key: 100 * np.array([q[key] - r[key] for q, r in zip(rs, ref_n, strict=True)])
             for key in ("voids_start", "voids_end", "change")}
        d["median_f"] = 100 * np.array([q["median_f"] / r["median_f"] - 1 for q, r in zip(rs, ref_n, strict=True)])
        steps = np.mean([r["dt"] / q["dt"] for q, r in zip(rs, ref_n, strict=True)])
        print(f"  {name:27s} minus S = 1: after the ramp {pm(d['voids_start'])}, at the end {pm(d['voids_end'])}, "
              f"change {pm(d['change'])} %-pt, median F/R0² {pm(d['median_f'])} %; {steps:.2f} of its steps")
        if name.endswith("perturbed"):
            rms = {key: np.sqrt(np.mean(a ** 2)) for key, a in d.items()}
            print(f"  {'chaos floor (rms)':27s}              after the ramp {rms['voids_start']:.2f}, at the end "
                  f"{rms['voids_end']:.2f}, change {rms['change']:.2f} %-pt, median F/R0² {rms['median_f']:.1f} %")
"""),
    md("""
Is this a small sample's error? A larger sample is closer to an ensemble of its own, so
`--set sample-size --stones 1000 --diameter 0.07` runs the medium study's sample (1000 stones,
70 mm mould; seeds 2019–2022) at the scene's default, its last-bit perturbed copy (this
size's chaos floor) and graded S = 1 at twice its dt, the stand-in for S = 1 that such a sample
affords (the near-real-dt rows above: close to S = 1 at 300 stones; in a scene
`converged=True`)
(`data/levers/gyratory_size_1000_runs.json`):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
big = json.loads((Path("..") / "data" / "levers" / "gyratory_size_1000_runs.json").read_text())["runs"]
ref_b = big['graded "mean", S = 1, 2 dt (reference)']
print("1000 stones, seeds", [q["seed"] for q in ref_b])
for name in list(big)[1:]:
    rs = big[name]
    d = {key: 100 * np.array([q[key] - r[key] for q, r in zip(rs, ref_b, strict=True)])
         for key in ("voids_start", "voids_end", "change")}
    d["median_f"] = 100 * np.array([q["median_f"] / r["median_f"] - 1 for q, r in zip(rs, ref_b, strict=True)])
    print(f"  {name:40s} minus the reference: after the ramp {pm(d['voids_start'])}, at the end "
          f"{pm(d['voids_end'])}, change {pm(d['change'])} %-pt, median F/R0² {pm(d['median_f'])} %")
base, pert = list(big.values())[1:]        # the default and its perturbed copy
floor_end = np.sqrt(np.mean([(100 * (q["voids_end"] - b["voids_end"])) ** 2 for q, b in zip(pert, base, strict=True)]))
print(f"  chaos floor at the end (rms of the default and its perturbed copy): {floor_end:.2f} %-pt")
"""),
    md("""
The default's error does not average out with the sample's size: on 1000 stones it ends about
4 %-points less dense than the stand-in for S = 1 (+3.1 to +4.7 on the four seeds, against a
chaos floor of 0.85), with a median force half as high again, as on 300 stones (+4.0 ± 0.2
there, pairing the mass-scaling and near-real-dt sets' runs by seed). It is the mass scaling's
error, and every committed gyratory result at the default S carries it. A scene that must not
carry it runs with `converged=True` (CLI `gyratory --converged`, `reproduce --converged`): the
sample settled as by default, the test at graded S = 1 and twice the default's share of the
critical step, at about 12 times the default's steps.

At the paper's 5000 stones one sample is nearly an ensemble of its own. One seed's default run
and its copy made with `--perturb` (the same settled sample, every stone moved one unit in the
last place when the test began; `data/paper_gyratory/error_5000`, made by `python -m dem_asphalt
gyratory --size paper --gyrations 3 --seed 2019 [--perturb]` and `python -m dem_asphalt compare`):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
import csv

with open(Path("..") / "data" / "paper_gyratory" / "error_5000" / "chaos_floor" / "comparison.csv") as fh:
    floor5000 = {r["quantity"]: r for r in csv.DictReader(fh)}
for name in ("air voids after the ramp", "air voids after 3 gyrations", "change over 3 gyrations",
             "median F/R0s² at gyration 3"):
    r = floor5000[name]
    print(f"  5000 stones, default minus its perturbed copy: {name:28s} {float(r['difference']):+.2f} {r['unit']}")
"""),
    md("""
A floor of about a tenth of a %-point in the voids and a few per cent in the median force,
against 0.85 %-points on 1000 stones: at this size one sample resolves an error of the size the
issue's goal allows (0.3 %-points, 5 %). The default's own error at this size needs the same
seed's converged run, 12 times the steps. That run went unstable in its first gyration: a small
stone wedged between the mould wall and the plate spun up. Replayed from its checkpoint, the
spin-up stops when the twist of the stored shear at wall contacts (D18) is switched off
(docs/physics.md §10.2; the option `twist="pairs"`). That option cures a stone in a wall corner
only: one wedged between two held stones spins up under D18 at pairs too, and in that hand-built
test only `twist=False` stays calm. So the error is not measured at this size yet.
"""),
    md("""
## 5. The time step on an ensemble

The scenes take 0.2 of the normal estimate of the critical step (§10.1; the safety factor is a
PLACEHOLDER). A stable step is not an accurate one, and stability itself is checked in every
step: the kernel stops a run whose stiffest contact exceeds dt² k/m* = 4 and names it, and the
gyratory scene reports the stiffest contact it met (`checks["stiffness_ratio_max"]`, and the
factor `dt_headroom` by which dt could grow before that contact went unstable). What the step
does to the *answer* is measured as S was above: `benchmarks/gyratory_levers.py --set time-step`
runs five of these settled samples (seeds 2019–2023) at the scene's S with graded scaling, at dt/4 (the reference),
dt/2, the scene's dt, its last-bit perturbed copy (the chaos floor) and 2 dt
(`data/levers/gyratory_time_step_runs.json`).
"""),
    code("""
stored_dt = json.loads((Path("..") / "data" / "levers" / "gyratory_time_step_runs.json").read_text())
runs_dt = stored_dt["runs"]
names_dt = list(runs_dt)
viz.lever_ensemble_figure(runs_dt, names_dt[0], (names_dt[2], names_dt[3]))
"""),
    code("""
# NBVAL_CHECK_OUTPUT
ref = runs_dt[names_dt[0]]
for name, rs in runs_dt.items():
    d_change = 100 * np.array([q["change"] - r["change"] for q, r in zip(rs, ref, strict=True)])
    d_f = 100 * np.array([q["median_f"] / r["median_f"] - 1 for q, r in zip(rs, ref, strict=True)])
    wall = sum(q["wall"] for q in rs) / sum(q["wall"] for q in ref)
    se = (lambda d: d.std(ddof=1) / np.sqrt(d.size))
    print(f"{name:44s} dt {np.mean([q['dt'] for q in rs]) * 1e6:5.1f} µs: change of voids "
          f"{d_change.mean():+.2f} ± {se(d_change):.2f} %-pt, median F/R0² {d_f.mean():+5.1f} ± "
          f"{se(d_f):.1f} % vs the reference, wall time {wall:.2f} x")
"""),
    md("""
On five 300-stone samples no step between dt/4 and 2 dt differs from the reference by more than
the floor. The paper's 5000 stones have a floor of about a tenth of a %-point (section 4), so one
sample resolves what five small ones do not. Seed 2019's settled sample, its test run again at
other steps (`benchmarks/paper_time_step.py --factor F`, on the default run's own settled
sample), and, beside them, the same seed with the twist rules of docs/physics.md §10.2 (these
settle their own samples: `gyratory --size paper --gyrations 3 --seed 2019 --twist off|pairs`).
Each line: the default run minus the lever's run, three gyrations, with the floor of the default
and its perturbed copy (`data/paper_gyratory/error_5000/`, made by `python -m dem_asphalt compare`):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
levers5000 = [("2 dt", "dt_x2_vs_default"), ("dt / 2", "dt_half_vs_default"),
              ("twist off (D18 minus off)", "twist_off_vs_d18"),
              ("twist off, three seeds (D18 minus off)", "twist_off_vs_d18_3seeds"),
              ("twist off on D18's settled sample, three seeds", "twist_off_same_sample_vs_d18"),
              ("twist at pairs only (D18 minus pairs)", "twist_pairs_vs_d18")]
for label, folder in levers5000:
    with open(Path("..") / "data" / "paper_gyratory" / "error_5000" / folder / "comparison.csv") as fh:
        rows = {r["quantity"]: r for r in csv.DictReader(fh)}
    print(label)
    for name in ("air voids after 3 gyrations", "change over 3 gyrations", "median F/R0s² at gyration 3"):
        r = rows[name]
        spread = (f"(floor {float(r['floor']):.2f}, ratio {float(r['ratio']):4.1f})" if r["floor"] != "nan"
                  else f"± {float(r['se']):.2f} se over {r['n']} seeds")
        print(f"    default minus it: {name:28s} {float(r['difference']):+6.2f} {r['unit']:5s} {spread}")
"""),
    md("""
The twist rule is a resolved lever at this size, once it is judged on one settled sample. Run
from the command line, each rule settles its own sample, and over three seeds (the fourth block,
the spread now the standard error over the seeds) the level's difference is −0.91 ± 0.69
%-points: independently settled samples spread by 1.2 %-points, which the floor of one shared
settled sample does not cover (seed 2019 alone had looked like 7 times the floor). Run without
the twist on the sample D18 settled (the fifth block, `scenes.with_twist`), three seeds agree: D18
ends 0.68 ± 0.12 %-points denser, 0.5 of it made in the pressure ramp, with a 14 ± 5 % higher
median force (docs/physics.md §10.2; the rule is the specification's choice). The step is
subtler. The change over the gyrations, the
quantity the paper plots, is within the floor at dt/2 (the second line) and 0.46 %-points off at
2 dt; the levels are not monotonic in the step (dt/2 and 2 dt agree after the ramp and the
default sits 0.42 %-points above both, 13 times the floor), which a step's error would not do:
the ramp's chaos, which a last-bit perturbation has not grown to show by the end of so short a
phase (data/paper_gyratory/README.md). So the scene keeps its step: one seed, and the levels after
the ramp need more seeds or copies than one.
"""),
    md("""
## What the numbers say

Read the printed tables together (all from fixed seeds, so they repeat exactly):

- **Time step.** Compare each run's deviation from the dt × ¼ run with the chaos floor. In the
  stored run the three deviations (1.7, 1.3 and 2.3 %-points at dt × 2, 1 and ½) show no order
  and sit at or just above the chaos floor (0.1–1.5 %-points), three to five times below the
  sample-to-sample spread (the printed numbers; the creep curve moves in steps: each is a stone
  chain giving way, and *when* it gives way is what a nanometre per second changes): on one sample
  the step's error is hidden in the chaos, and a finer step than the default buys nothing this
  sample can see, at linear cost (each halving doubles the wall time). The engine's contact updates are second order in
  dt (tests/test_engine_binder.py); an earlier version took the tangential stiffness at the
  end of each step, was first order, and moved the quick gyratory's voids after the ramp by
  1.4 %-points per halving of dt — a study like this one is how such a defect shows.
- **Chaos floor and seeds.** The sample-to-sample spread is the error bar of a 200-stone result:
  a numerical error well below it is paid for and not seen. Beating it takes more stones (the
  paper's 5000) or more samples — the cost grows with N at a flat cost per particle-step
  (`benchmarks/engine_scaling.py`).
- **Mass scaling.** A larger S is cheaper (√S fewer steps) but makes the test more dynamic (the
  inertial number grows as √S). On this sample S / 4 moves the final strain by −2.8 %-points and
  S × 4 by +1.2 (the stored run; an earlier sample, settled by a looser criterion, had shown the
  opposite sizes): beyond the chaos floor, but one sample cannot say which way S converges: section 4 judges S on an ensemble of gyratory
  samples; notebook 05 looks at a slow compression.
- **The ensemble (section 4).** On this build the samples at the scene's S end the three
  gyrations less dense than at S/16: 1.1 ± 0.4 %-points with uniform S and 1.4 ± 0.2 with graded
  scaling (the default), and the change the paper plots is 0.7–1.2 %-points smaller, against a
  single pair's chaos floor of 0.5–0.9 (a mean over ten pairs has about a third of that). S/4
  halves the error at the end (and, with graded scaling, the change) at twice the cost with graded
  scaling; with uniform S/4 the change stays 0.7 %-points off. The inertia of the stones is in
  the answer: the default is not converged in S, and the errors fall with S without having
  stopped at S/4. The median F/R0² is 12–27 % above the S/16 run at every lever. An earlier
  build had put graded S within the floor; this one does not (`benchmarks/README.md`).
- **Nor at S/16.** Against uniform S/64 (S ≈ 10) the S/16 runs end +0.98 ± 0.37 %-points less
  dense, with a change 1.03 ± 0.41 smaller and a median F/R0² 15 ± 7 % higher; the scene's
  default (graded S) is +2.36 ± 0.34, +2.19 ± 0.54 and +46 ± 8 % off. Every step down in S has
  moved the answer the same way, and S/64 is not shown to be converged either. The neck of D19
  is not the cause: without it uniform S is still +0.78 ± 0.32 %-points above S/16 at the end
  (with it +1.11 ± 0.44; the paired difference −0.33 ± 0.56). A reading, not a measurement: at
  the scene's S a stone moves on its films more slowly than the binder relaxes (τ1/period 0.40),
  at the real mass ten times faster.
- **At the real mass.** With no mass scaling at all (S = 1, five seeds) every sample ends denser:
  the default is 4.19 ± 0.27 %-points off at the end (its change 2.94 ± 0.85 smaller, its median
  F/R0² 64 ± 12 % higher), uniform S ≈ 10 is 1.83 ± 0.30 off, and uniform S = 4 still 1.25 ±
  0.20 (four seeds). The error does not flatten towards S = 1: no S above 1 is converged in the
  voids at the end, and S = 1 takes 48 times the default's steps. Graded scaling at S = 1 (half
  the steps) is +0.66 ± 0.64, not resolved; at twice its dt (a quarter of the steps) −0.05 ±
  0.27 on nine seeds, with a median F/R0² 3.1 ± 1.8 % high (+0.06 ± 0.28 and 5.5 ± 1.5 % on the
  first five): within the goal's 0.3 %-points and 5 % in the mean, not yet to that resolution.
  In a scene it is `converged=True`. Graded below the largest stone instead, an
  eighth of the steps of S = 1 but 4.5 times the real mass in the sample, is +1.10 ± 0.78 with a
  median force 23 ± 15 % high: not converged. The chaos floor at S = 1 is 1.31 %-points at the
  end (seven last-bit pairs), more than at the scene's S: five seeds resolve about 0.6 %-points
  against the real mass.
  S = 1 at twice its dt moves the voids after the ramp by several %-points either way on its
  four seeds: at the real mass the ramp is chaotic, and whether the step or the mass moves S = 4
  is not resolved.
- **The time step on the ensemble (section 5).** At the scene's S, dt/2, the scene's dt and
  2 dt all sit within the chaos floor of the dt/4 reference, or one standard error beyond it, in
  every quantity (air voids after the ramp, at the end, their change, the median F/R0²), with no
  trend in dt; the floor of the median
  F/R0² (13.5 %) is larger than any difference. Each halving doubles the wall time and buys
  nothing five 300-stone samples can see; twice the step runs in 0.59 of the time and is stable.
  The default stays put until the paper's size says the same (`benchmarks/README.md`).

The same study at the paper's size is a matter of `size="paper"` and patience: one paper-size
gyratory run of 100 gyrations took 5.0 h on two cores (`data/paper_gyratory/run_100/`, 170 s a
gyration). The questions are the same, the floors lower.
"""),
]


NB10 = [
    md("""
# 10 — Reproducing the paper: our numbers beside its Figures 4–7

`python -m dem_asphalt reproduce` runs the scenes the paper's Figures 4–7 need as independent
Dask tasks (`dem_asphalt.study`) and puts each of the paper's claims beside our number. This
notebook reads a committed study, made by

```bash
python -m dem_asphalt reproduce --size quick --out data/reproduction/quick
```

(13 runs and one calibration task on a local cluster of 2 worker processes, 2-core machine), and
shows its figures and its verdicts. The verdicts are computed from the numbers by `study.claims`;
nothing in the table below is written by hand. The binder sets are PLACEHOLDERs (the paper's
Table 1 is not available); the Burgers constants are not the paper's either (its source is not
available) but calibrated by the study itself to the binder-film model (below). The quick size is
300 stones in a 50 mm mould, five gyrations, 5 mm of strip travel and 4 s of creep: a teaching
size, not the paper's 5000 stones and 100 gyrations (`--size medium` and `--size paper` run larger
ones).
"""),
    code(SETUP + """
from pathlib import Path
from dem_asphalt import study

folder = Path("..") / "data" / "reproduction" / "quick"
figures, results, fit = study.load_study(folder)
print(f"{len(results)} runs, {sum(r['wall_time_s'] for r in results.values()) / 60:.1f} min of run time, "
      f"calibration {fit['wall_time_s'] / 60:.1f} min")
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for row in study.claims(figures, results):
    print(f"{row['verdict']:42s} | {row['claim']}: paper {row['paper']}; ours {row['ours']}")
"""),
    md("""
## The Burgers constants, calibrated

The paper's Burgers runs used constants from a study we do not have. Users of empirical contact
laws calibrate them to a macro response, and so does the study: one task fits the four constants
(`calibration.calibrate_burgers`: Nelder–Mead in log10 of E_m, η_m, E_k, η_k, from the PLACEHOLDER
set of notebook 08, at most 40 DEM runs) so that the Burgers law's air-void change per gyration
matches the mean of the binder-film model's SMA11 4 % and 6 % curves of the quick gyratory test.
Every evaluation is a quick Burgers run on the same seeded stones (bare, D16). Those constants are
then used by the Burgers runs of Figures 6 and 7, at any study size.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
names = {"maxwell_modulus": "E_m [Pa]", "maxwell_viscosity": "eta_m [Pa s]",
         "kelvin_modulus": "E_k [Pa]", "kelvin_viscosity": "eta_k [Pa s]"}
for k, name in names.items():
    print(f"{name:13s} start {fit['start'][k]:9.3g}   fitted {fit['constants'][k]:9.3g}")
print(f"rms misfit {100 * fit['start_rms']:.2f} -> {100 * fit['rms']:.2f} %-points in {fit['evaluations']} runs")
"""),
    code("""
g = fit["gyration"]
viz.air_voids_figure({"binder-film model (target: mean of SMA11 4 %, 6 %)": (g, fit["target"]),
                      "Burgers, PLACEHOLDER start": (g, fit["start_curve"]),
                      "Burgers, calibrated": (g, fit["fitted"])},
                     title="the Burgers calibration (quick gyratory)")
"""),
    code("""
import matplotlib.pyplot as plt

rms = np.array([h["rms"] for h in fit["history"]])
fig, ax = plt.subplots(figsize=(5.5, 3.2))
ax.semilogy(np.arange(1, rms.size + 1), 100 * rms, "o", ms=3, label="each evaluation")
ax.semilogy(np.arange(1, rms.size + 1), 100 * np.minimum.accumulate(rms), "-", label="best so far")
ax.set_xlabel("evaluation (one quick Burgers run)")
ax.set_ylabel("rms misfit [%-points]")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=8)
fig
"""),
    md("""
The misfit fell from 2.12 to 0.12 %-points of air voids: to 0.58 by the fourth run, to 0.16 by
the twentieth, and little after it. The scatter of the later
evaluations — neighbouring constants differing by a factor 2 in misfit — is the sample's own noise
(the rearrangement bursts of a 300-stone sample, notebook 09), so the fit's last digits are not
meaningful: a calibration on several seeds or a larger sample would be. Since the binder-film
model it is fitted to uses PLACEHOLDER binder sets, the fitted constants inherit them.

## Figure 4: the compaction flow test

Strip pressure and uplift against the strip displacement at 4 % and 6 % binder (150 °C). The paper:
more binder, a more compliant response and less uplift (9 and 6 mm simulated, 7.5 and 6 mm
measured), and compression before the uplift starts.
"""),
    code("""
def res(run):
    return results[run.key]

viz.cft_figure({r.label: (res(r)["displacement"], res(r)["pressure"], res(r)["uplift"])
                for r in figures["fig4"]})
"""),
    md("""
At this size the strip has travelled 5 mm over a handful of stones: no uplift yet, and which
stones happen to lie under a 20 mm strip decides the pressure, so whether the two binder contents
come out in the paper's order is one sample's answer (the table says which it is; it has flipped
between builds of the law). The pressures themselves are small, a few kPa: this build's samples
(settled until almost no stone floats, with the film's shear bounded by the stones' spring, D17,
and bonds ending in a neck, D19) are far softer under the strip than those of the build before
them (392 kPa at 5 mm for 4 % binder then, 6 kPa now). The slow test
`test_more_binder_gives_a_more_compliant_cft_and_less_uplift` runs a 1200-stone box where the
paper's order appears.

## Figure 5: gyratory compaction of two gradations and two binder contents
"""),
    code("""
viz.air_voids_figure({r.label: (res(r)["gyration"], res(r)["air_voids"])
                      for r in figures["fig5"] if r.temperature_c == 150.0})
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for r in figures["fig5"]:
    print(f"{r.label:32s}: change of air voids after 5 gyrations {100 * (res(r)['air_voids'][-1] - res(r)['air_voids'][0]):+.2f} %-points, fractured {res(r)['fractured'][-1]}")
"""),
    md("""
## Figure 6: the binder-film model against Burgers

Air voids against gyrations for SMA11 at 4 % and 6 % and for the calibrated Burgers law (on the
bare stones, one line for both binder contents: D16), and the cumulative distribution of the
normalised contact force F/R0s² at the last gyration (D15: every compressive particle–particle
contact).
"""),
    code("""
viz.air_voids_figure({r.label: (res(r)["gyration"], res(r)["air_voids"]) for r in figures["fig6"]},
                     change=False)
"""),
    code("""
def forces_figure(runs, get, title=""):
    \"\"\"F/R0s² of every touching contact (solid) and of the stone-bearing ones (dashed, D15).\"\"\"
    fig = viz.force_distribution_figure({r.label: get(r)["forces_last"] for r in runs}, title=title)
    ax = fig.axes[0]
    for k, r in enumerate(runs):
        f = np.sort(get(r)["stone_forces_last"])
        if f.size:
            ax.semilogx(f / 1e6, np.arange(1, f.size + 1) / f.size, ls="--", color=f"C{k}",
                        label=f"{r.label}, stone-bearing")
    ax.legend(fontsize=7)
    return fig

forces_figure(figures["fig6"], res)
"""),
    md("""
The calibrated Burgers law compacts like the binder-film model by construction (−5.16 against
−5.41 %-points over five gyrations for SMA11 6 %), from about the same bed after the ramp (45.7 %
against 45.2 % air voids; the calibration matches the change, not the level). Its runs were made
again with the Burgers step rule (at least 13 steps in a contact, docs/physics.md §10.1), and the
calibration with them: E_m 82 MPa instead of 27 MPa, the misfit 0.12 instead of 0.26 %-points; every
verdict stayed the same. Most of
the binder-film model's contacts are binder-only and carry little, so its median lies far below
the Burgers one: with every touching contact counted the median ratio comes out far above the
paper's 0.5 (15 here). Counted as the specification reads D15 — only the stone-bearing contacts,
whose stones touch — the ratio is 0.88, inside the table's band around the paper's 0.5. The
table's ratios count the stone–wall contacts too, as D15 does; the figure's curves are the
stone–stone contacts (dashed: the stone-bearing ones). The study's gyratory runs were made again
for those stone–wall records, on the kind of machine that made them first: their air voids came
out the same bit for bit, so the calibration made on them still holds. The maxima (39 and 60 MPa for 6 % and 4 % against
21 MPa for Burgers) rest on a handful of contacts of one 300-stone sample after five gyrations: at
this size they are not a result; the paper's 35 against 6 MPa is for 5000 stones after 100
gyrations.

## Figure 7: constant-load creep
"""),
    code("""
viz.creep_figure({r.label: (res(r)["time"], res(r)["strain"]) for r in figures["fig7"]})
"""),
    md("""
The calibrated Burgers sample creeps steadily after the ramp (17.4 % at 2 s, 19.7 % at 5 s). The
binder-film sample deforms fast in the first second and is then flat — except for one jump of
1.5 %-points between 3 and 4 s (11.8 → 13.4 %), a rearrangement burst of this 300-stone sample,
after which it is flat again (13.39 → 13.40 % over the last second). The table's measure, the
growth after 2 s relative to the strain at 2 s, counts the burst as creep: 13.8 % for the binder
film against 12.8 % for Burgers, so "not reproduced"; the measure is left as it was defined before this run. Whether the paper's
plateau holds on average is a question for several seeds or a larger sample (`--size medium`).
What is left for the paper's own sizes is in the table: run `python -m dem_asphalt reproduce
--size paper` (hours per run on two cores) on as many machines as a Dask scheduler reaches.
"""),
    md("""
## The medium size: what a larger sample resolves

The same study at `--size medium`, committed in `data/reproduction/medium` and made by

```bash
python -m dem_asphalt reproduce --size medium --out data/reproduction/medium
```

the CFT in a 100 × 60 mm box of 1200 stones under a 30 mm strip, 12 mm of travel; the gyratory
test on 1000 stones in a 70 mm mould, 20 gyrations; creep on 1000 stones, 20 s at 600 kPa; the
same seed and the same calibrated Burgers constants (the calibration is made at the quick size:
its folder and its two target runs are the quick study's, found done by their keys). Its 15 runs
(13 for the figures and the calibration's two) summed to 2.66 h of run time; on the 2-core machine with two worker processes the study took about
85 minutes of wall time (in two parts: it was stopped once and started again, and resumed from the
runs it had; part of it shared the machine with other work). Each claim's verdict at both sizes:
"""),
    code("""
medium = Path("..") / "data" / "reproduction" / "medium"
mfigures, mresults, mfit = study.load_study(medium)
assert mfit["constants"] == fit["constants"]       # the same calibrated Burgers law
print(f"{len(mresults)} runs, {sum(r['wall_time_s'] for r in mresults.values()) / 3600:.2f} h of run time")
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for q, m in zip(study.claims(figures, results), study.claims(mfigures, mresults), strict=True):
    print(m["claim"])
    print(f"    quick:  {q['verdict']:42s} ours {q['ours']}")
    print(f"    medium: {m['verdict']:42s} ours {m['ours']}")
"""),
    code("""
def mres(run):
    return mresults[run.key]

viz.cft_figure({r.label: (mres(r)["displacement"], mres(r)["pressure"], mres(r)["uplift"])
                for r in mfigures["fig4"]}, title="medium: 1200 stones, 100 x 60 mm box, 30 mm strip")
"""),
    md("""
**Figure 4 at the medium size is not the paper's.** The 6 % box is the stiffer one over the
whole travel (mean strip pressure 438 against 79 kPa; over the first 8 mm 199 against 26 kPa), and
neither surface rises: the 4 % surface sinks by about 1 mm and lifts by 0.38 mm for a moment
near 11 mm of travel (a rearrangement under the strip), the 6 % surface only sinks (2.8 mm at the
end). The paper's mechanism — more binder, thicker films, a more
compliant mix that flows out from under the strip — needs the films to lubricate; in this build's
half-space Lee–Radok film a thicker film makes the particles (stone + film) larger and the box
denser, so more particles carry the strip. Twelve millimetres is also far from the paper's uplift
of 6–9 mm, which it reaches after tens of millimetres. The slow test
`test_more_binder_gives_a_more_compliant_cft_and_less_uplift` (the same box to 8 mm) is therefore
marked as an expected failure on this build, with these numbers as its reason. The confined film
of notebook 11 is the model change that would make a thick film softer under a strip; it was not
run in this study.
"""),
    code("""
viz.air_voids_figure({r.label: (mres(r)["gyration"], mres(r)["air_voids"]) for r in mfigures["fig5"]},
                     title="medium: 1000 stones, 70 mm mould, 20 gyrations")
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for r in mfigures["fig5"]:
    av = mres(r)["air_voids"]
    print(f"{r.label:32s}: air voids {100 * av[0]:.2f} % after the ramp, change {100 * (av[-1] - av[0]):+.2f} %-points in 20 gyrations, fractured {mres(r)['fractured'][-1]}")
"""),
    md("""
Twenty gyrations of 1000 stones resolve what five of 300 could not. The colder binder compacts
less in every mix (SMA11 −9.3 and −10.3 %-points at 130 °C against −14.2 and −12.5 at 150 °C; AC11
−2.2 and −3.0 against −13.7 and −17.1), as in the paper's Figure 5. The binder content's effect
is not one-signed: the AC11 6 % mix compacts more than the 4 % one at 150 °C, the SMA11 6 % mix
less; one seed each, so differences of 1–2 %-points are within the sample noise seen in notebook 09.
No stone fractured in any of the eight runs (the paper: 0–4 of 5000 over 100 gyrations), so "more
fractures when colder" is still not resolved: the largest F/R0s² after 20 gyrations are 48–145
MPa, against median strengths σ_F of about 380–850 MPa for stones of 11 down to 4 mm (Eq 7,
notebook 03).

The calibrated Burgers law, fitted over five gyrations of the quick sample, compacts the medium
sample by −15.2 %-points in 20 gyrations against −12.5 for the binder-film SMA11 6 % mix: alike
within the table's band (half the larger change), but 21 % more; a calibration transfers between
sizes only roughly. (The medium study's two Burgers runs were made again with the Burgers step
rule and the quick study's new calibration, docs/physics.md §10.1; its binder-film runs are the
earlier ones, their keys unchanged. Before: −16.3 %-points, medians 4.1× and 0.72×, maximum 14
MPa, creep growth 52 %; every verdict stayed the same.) The force distributions keep the quick study's picture (below): with every
touching contact counted the Burgers median is 4.2× the binder-film one (the paper: 0.5), counted
over the stone-bearing contacts of D15 it is 0.73×, and the binder-film maximum is 7× the Burgers
one (119 against 17 MPa; the paper: 35 against 6).
"""),
    code("""
forces_figure(mfigures["fig6"], mres, title="medium: F/R0s² after 20 gyrations")
"""),
    code("""
viz.creep_figure({r.label: (mres(r)["time"], mres(r)["strain"]) for r in mfigures["fig7"]},
                 title="medium: 1000 stones, 20 s of creep at 600 kPa")
"""),
    md("""
**Figure 7 is reproduced at the medium size.** The binder-film sample deforms in the first
second and then stands still: 10.64 % at 2 s, 10.72 % at 21 s (0.8 % growth). The calibrated
Burgers sample keeps flowing: 14.4 % at 2 s, 23.2 % at 21 s (61 % growth), nearly linearly, as
the paper describes. The quick study's single 300-stone burst, which made the binder-film curve
jump, does not appear in 1000 stones.

What the two sizes say together: reproduced at the medium size — the creep plateau against the
Burgers flow, the binder-film maximum force well above the Burgers one, the stone-bearing median
ratio, alike air-void changes (with a calibrated Burgers law), colder binder compacting less, and
fractures within the paper's 0–4; not reproduced — the CFT's binder-content order and its uplift,
and the all-contacts median ratio (D15's alternative reading); not resolved — more fractures when
colder (no fracture at all in 20 gyrations). The paper's size (`--size paper`, 5000 stones, 100
gyrations, 40 mm of CFT travel, 200 s of creep) is a matter of hours per run on two cores: one
paper-size gyration took 134 s when it was measured on an earlier build (`data/paper_gyratory`),
so its gyratory runs alone would take about 3.7 h each.

## One sample or several: the quick study on four seeds

Every verdict above is one sample's, and a 300-stone sample's answer moves with any perturbation
(notebook 09). An ensemble separates what the model says from what one sample happens to do:

```bash
python -m dem_asphalt reproduce --size quick --seeds 2019,1,2,3 --out data/reproduction/quick_ensemble
```

runs every figure once per seed. The Burgers constants are fitted on the ensemble: each of the
fit's evaluations runs the Burgers law on all four seeds' samples and compares the seeds' mean
air-void curve with the mean of their binder-film curves, so that no one sample's rearrangement
bursts set them. (The folder's README tells how it was made: its binder-film runs on one kind of
CPU, the fit and the Burgers runs, with the Burgers step rule, on another; a seed is the same sample bit for bit only on one
kind.) Each claim of the table has a *margin*, a number whose sign is one seed's verdict (for the CFT's order, for example,
(p4 − p6) / mean(p4, p6)). `study.ensemble_claims` takes the mean of the seeds' margins with its
95 % Student-t interval: the claim is reproduced when the whole interval is above zero, not
reproduced when it is below, and otherwise not resolved by these seeds — the honest answer when
the samples disagree.
"""),
    code("""
ensemble = Path("..") / "data" / "reproduction" / "quick_ensemble"
efigures, eresults, _ = study.load_study(ensemble)
print(f"seeds {study.seeds_of(efigures)}: {len(eresults)} runs, "
      f"{sum(r['wall_time_s'] for r in eresults.values()) / 3600:.2f} h of run time")
"""),
    code("""
# NBVAL_CHECK_OUTPUT
_, _, efit = study.load_study(ensemble)
print(f"fitted on seeds {efit['seeds']}: {efit['evaluations']} evaluations of {efit['runs_per_evaluation']} "
      f"runs ({efit['failed_evaluations']} with a run that stopped), rms {100 * efit['rms']:.3f} %-points "
      f"(start {100 * efit['start_rms']:.2f})")
print(", ".join(f"{k} = {v:.3g}" for k, v in sorted(efit["constants"].items())))
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for row in study.ensemble_claims(efigures, eresults):
    spread = "-" if row["mean"] is None else f"{row['mean']:+.3g}" + (
        "" if row["half"] is None else f" ± {row['half']:.2g}")
    print(row["claim"])
    print(f"    {row['reproduced']} of {len(row['seeds'])} seeds reproduce it; margin {row['measure']}: "
          f"{spread} (n = {row['n']}) -> {row['verdict']}")
"""),
    code("""
viz.cft_figure({f"{r.label}, seed {r.seed}": (eresults[r.key]["displacement"], eresults[r.key]["pressure"],
                                              eresults[r.key]["uplift"]) for r in efigures["fig4"]},
               title="quick CFT, four seeds")
"""),
    md("""
**What four samples say.** Reproduced on the ensemble: fractures within the paper's 0–4 (none in
any of the 32 gyratory runs), alike air-void changes (the Burgers runs with the constants fitted on
the four seeds: −5.2 to −5.9 %-points against −3.8 to −6.6 for the binder film), and the creep
plateau against the Burgers flow on all four seeds. Not reproduced: the median ratio over every
touching contact (6–29, the paper about 0.5). Not resolved by four seeds: the force maxima (the
binder-film maximum F/R0s² is the larger in every seed, 26–78 against 19–22 MPa, but the log
ratio's interval, +0.68 ± 0.88, reaches below zero), the stone-bearing median ratio (0.89–1.6,
at the edge of the band 0.25–1), the CFT's binder-content order (one seed of four), the uplift
(seen once, 0.19 mm) and more fractures when colder (no fracture). With the constants of the
earlier single-seed fit the force maxima were resolved (+0.94 ± 0.87): the verdict sits at the
edge of what four samples can say (twelve resolve it, below).

## The CFT on twelve seeds

Four seeds left the CFT's order open. Twelve (`data/reproduction/quick_cft_seeds`, made by
`python -m dem_asphalt reproduce --size quick --seeds 2019,1,2,3,4,5,6,7,8,9,10,11 --only fig4
--out data/reproduction/quick_cft_seeds`, 24 runs, 39 min on two workers) show why:
"""),
    code("""
# NBVAL_CHECK_OUTPUT
cft12 = Path("..") / "data" / "reproduction" / "quick_cft_seeds"
cfigures, cresults, _ = study.load_study(cft12)
row = study.ensemble_claims(cfigures, cresults)[0]
print(row["claim"])
print(f"    {row['reproduced']} of {len(row['seeds'])} seeds; margin {row['mean']:+.2f} ± {row['half']:.2f}"
      f" -> {row['verdict']}")
for b in (0.04, 0.06):
    p = sorted(np.mean(cresults[r.key]["pressure"]) / 1e3 for r in cfigures["fig4"] if r.binder_content == b)
    print(f"{100 * b:.0f} %: mean strip pressure {p[0]:.2g}-{p[-1]:.3g} kPa over the seeds, median "
          f"{np.median(p):.3g} kPa")
"""),
    code("""
viz.cft_figure({label: [(cresults[r.key]["displacement"], cresults[r.key]["pressure"], cresults[r.key]["uplift"])
                        for r in cfigures["fig4"] if r.label == label]
                for label in dict.fromkeys(r.label for r in cfigures["fig4"])},
               title="quick CFT, twelve seeds")
"""),
    md("""
A 300-stone sample either builds a stone chain under the strip within the 5 mm of travel — the
pressure then climbs to tens or hundreds of kPa — or it does not and stays at a few kPa. Which
happens is the sample's more than the mix's: half the seeds put the 6 % mix below the 4 % mix and
half above. The medians over the seeds (29 against 6.2 kPa) lean the paper's way, since the 4 %
samples build a chain more often (7 of 12 have a mean strip pressure above 20 kPa, against 3 of 12), but twelve pairs do
not resolve it. The quick CFT cannot answer the paper's question; a larger mould, longer travel
(the medium size) or many more seeds can.

## Figure 6 on twelve seeds

The force maxima were larger with the binder film in all four seeds of the ensemble, but four
margins left the interval across zero. Twelve (`data/reproduction/quick_fig6_seeds`: `reproduce
--only fig6` with the ensemble's fitted Burgers constants given by `--burgers`, the four seeds'
runs copied from the ensemble, 24 new runs in 17 min on one worker; its README tells how):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
fig6_12 = Path("..") / "data" / "reproduction" / "quick_fig6_seeds"
gfigures, gresults, _ = study.load_study(fig6_12)
for row in study.ensemble_claims(gfigures, gresults):
    print(row["claim"])
    print(f"    {row['reproduced']} of {len(row['seeds'])} seeds; margin {row['mean']:+.2f} ± "
          f"{row['half']:.2f} -> {row['verdict']}")
fmax = {label: [max(max(gresults[r.key]["forces_last"]), max(gresults[r.key]["wall_forces_last"])) / 1e6
                for r in gfigures["fig6"] if r.label == label] for label in ("gyratory SMA11 6 % 150 °C",
                                                                             "gyratory Burgers 150 °C")}
for label, f in fmax.items():
    print(f"{label}: F_max/R0s² {min(f):.3g}-{max(f):.3g} MPa over the seeds")
"""),
    code("""
viz.force_distribution_figure({label: [np.concatenate([gresults[r.key]["forces_last"], gresults[r.key]["wall_forces_last"]])
                                       for r in gfigures["fig6"] if r.label == label]
                               for label in dict.fromkeys(r.label for r in gfigures["fig6"])},
                              title="quick gyratory, last gyration, twelve seeds")
"""),
    md("""
Resolved with twelve: the binder-film maximum is the larger in every seed and the log ratio's
interval lies above zero — about a factor 2 where the paper has 35 against 6 MPa (5.8). The
direction of the paper's claim holds at this size; the size of the gap does not, and whether it
grows with the sample is a question for the medium and paper sizes. The Burgers distributions
(green) are narrow and sit at a few MPa; the binder film's spread over four decades and more,
its weak contacts the films that carry little. The stone-bearing median ratio stays unresolved (the seeds
put it on both sides of 1, the edge of the paper's band), and the all-contacts median ratio stays
far from the paper's 0.5.
"""),
    md("""
## Figure 4 at the paper's size

The CFT is the one figure whose claims the smaller sizes could not reach: 5 or 12 mm of travel
show no uplift. At the paper's size it was run as a study of its own, committed in
`data/reproduction/paper_fig4` and made by

```bash
python -m dem_asphalt reproduce --size paper --only fig4 --workers 2 --out data/reproduction/paper_fig4
```

5000 stones in the paper's 150 × 100 mm box under its 50 mm strip, 40 mm of travel (a
PLACEHOLDER: the paper's axis range is not known), the scene's mass scaling S = 10 000. The two
runs ran side by side on a 2-core machine, one worker process of one thread each, 3.4 h of wall
time per run (settling 19 min, travel 3.1 h), each in two pieces: the study was stopped once and
continued both runs from their checkpoints, and it shared the machine with other work at times.
"""),
    code("""
# NBVAL_CHECK_OUTPUT
paper4 = Path("..") / "data" / "reproduction" / "paper_fig4"
pfigures, presults, _ = study.load_study(paper4)
for r in pfigures["fig4"]:
    x = presults[r.key]
    print(f"{r.label}: {x['parameters']['n_stones']} stones, S = {x['parameters']['mass_scaling']:g}, "
          f"{x['wall_time_s'] / 3600:.2f} h on one core, strip travel {1e3 * x['displacement'][-1]:.1f} mm")
for row in study.claims(pfigures, presults):
    print(f"{row['verdict']:42s} | {row['claim']}: paper {row['paper']}; ours {row['ours']}")
"""),
    code("""
viz.cft_figure({r.label: (presults[r.key]["displacement"], presults[r.key]["pressure"], presults[r.key]["uplift"])
                for r in pfigures["fig4"]}, title="paper size: 5000 stones, 150 x 100 mm box, 50 mm strip")
"""),
    md("""
**At the paper's size the uplift appears, at the paper's scale but not in its order.** Both
surfaces first sink, by 1.5 and 1.7 mm over the first 13 and 16 mm of travel, as in the quick and medium
runs and as in the paper's curves before their uplift. Then they rise: the 4 % surface to 6.45 mm
at 34 mm of travel, after which it falls back to 2.5 mm; the 6 % surface to 7.33 mm at the very
end, still rising. The paper has 9 mm for 4 % and 6 mm for 6 % (its experiment 7.5 and 6), so
ours are of the paper's size, and the 6 % surface rising last and highest is the opposite of its
order — which the table says from the maxima. Two cautions in reading this: the uplift is the mean
height of the ten highest material points of the sample, so a handful of stones pushed up by the
flow and falling back (the 4 % peak) counts fully, and the 6 % maximum is where the travel stops,
not where the curve turns. A longer travel would say more about both.

The strip pressure comes out in the paper's order on the mean over the 40 mm (319 kPa for 4 %,
261 kPa for 6 %), for the first time at any of our sizes — but not over the whole travel: the 6 %
box is the stiffer one over the first 21 mm (as at the medium size), and the curves cross there.
This is one sample per mix; the quick CFT on twelve seeds (above) shows how much one sample can
decide, and at this size a second seed costs another 3.4 h per mix.
"""),
]

NB11 = [
    md("""
# 11 — Beyond the paper: a film that feels its confinement, the fines cut-off, any temperature

The paper names its own limits. Three are within reach of this toolkit, and this notebook walks
through them: the binder film's hydrostatic pressure (the paper's Lee–Radok film is a half-space),
the size below which stones are folded into the binder phase (the paper uses 2 mm and leaves the
choice open), and compaction temperatures between and beyond the two binder sets. The single-contact
curves are computed here; the compaction studies are read from committed benchmark tables, made by
the commands named beside them. The binder sets are PLACEHOLDERs (docs/physics.md §7.4).
"""),
    code(SETUP + """
import csv
from pathlib import Path

OUT = Path("..") / "data" / "beyond_the_paper"

def table(name):
    with open(OUT / f"{name}.csv") as f:
        return list(csv.DictReader(f))
"""),
    md("""
## 1. A film that feels its confinement (D20)

Lee–Radok gives the force of a viscoelastic half-space. A film of binder between two stones is
not a half-space once the contact radius a = √(4 R0b h) exceeds the layer's thickness t_L (2t for
two merged films): an incompressible layer bonded to both stones can only be squeezed out
sideways, and its pressure rises as (a/t_L)⁴. The leading-order thin-layer solution adds

F_thin = 8π R0b² / t_L³ ∫ G(t − s) d(h³)/ds ds

(docs/physics.md §2.7 derives it), evaluated by the same exact Prony recursion as Eq (2), on
u3 = h³. `BinderFilmContact(film_law="confined")` is the law with it; the default stays the
paper's. Below: one pair of 4 mm stones with 0.5 mm films, pressed at 2 mm/s up to where the
stones touch.
"""),
    code("""
binder = Binder.at_temperature(150).scaled(0.43)
t_film, r = 0.5e-3, 4e-3
times = np.linspace(0, 0.5, 501)
h = 2e-3 * times
forces = {}
for film_law in ("lee_radok", "confined"):
    law = BinderFilmContact(Stone(), binder, t_film, film_law=film_law)
    forces[film_law] = simulate_contact(law, times, h, stone_radii=(r, r)).normal_force
r_b = 1 / (2 / (r + t_film))
a_over_t = np.sqrt(4 * r_b * h) / (2 * t_film)

import matplotlib.pyplot as plt
fig, ax = plt.subplots(figsize=(6.5, 4))
ax.semilogy(1e3 * h[1:], forces["lee_radok"][1:], label="half-space film (Lee–Radok, the paper)")
ax.semilogy(1e3 * h[1:], forces["confined"][1:], "--", label="confined film (D20)")
ax.set(xlabel="film overlap h [mm] (the stones touch at 2t = 1 mm)", ylabel="normal force [N]",
       title="one pair, 2 mm/s, 150 °C (PLACEHOLDER binder)")
ax.grid(alpha=0.3); ax.legend()
top = ax.secondary_xaxis("top", functions=(lambda x: np.sqrt(4 * r_b * np.clip(x, 0, None) * 1e-3) / (2 * t_film),
                                           lambda y: (np.clip(y, 0, None) * 2 * t_film) ** 2 / (4 * r_b) * 1e3))
top.set_xlabel("a / t_L (contact radius over the layer)");
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for hh in (0.05e-3, 0.2e-3, 0.5e-3, 0.9e-3):
    k = int(np.argmin(abs(h - hh)))
    print(f"h = {1e3 * h[k]:.2f} mm, a/t_L = {a_over_t[k]:.2f}: confined / half-space force = "
          f"{forces['confined'][k] / forces['lee_radok'][k]:.2f}")
"""),
    md("""
Where a is small against the film the two laws agree; by the time the stones touch, the confined
film carries an order of magnitude more. What that does to compaction: the same seeded samples,
compacted with each film law (`python benchmarks/film_law_study.py --size medium --gyrations 100`:
1000 stones in a 70 mm mould for the gyratory test, the quick CFT; one seed, so a difference below
the sample's rearrangement noise of about 0.5–1 %-point is not a result).
"""),
    code("""
# NBVAL_CHECK_OUTPUT
rows = table("film_law_study")
for r in rows:
    if r["scene"] == "gyratory":
        print(f"{r['film_law']:9s}: air voids {float(r['voids_after_ramp_pct']):.2f} % after the ramp -> "
              f"{float(r['voids_end_pct']):.2f} % at the end ({float(r['change_pct_points']):+.2f} %-points), "
              f"{r['stone_contacts']} stone-bearing contacts, fractured {r['fractured']}")
for r in rows:
    if r["scene"] == "cft":
        print(f"{r['film_law']:9s}: CFT pressure {float(r['pressure_end_kPa']):.1f} kPa at the end of the travel")
"""),
    code("""
curves = table("film_law_study_curves")
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for film_law, style in (("lee_radok", "-"), ("confined", "--")):
    for scene, a in (("gyratory", ax[0]), ("cft", ax[1])):
        sel = [c for c in curves if c["scene"] == scene and c["film_law"] == film_law]
        a.plot([float(c["x"]) for c in sel], [float(c["y"]) for c in sel], style, label=film_law)
ax[0].set(xlabel="gyration", ylabel="air voids [%]", title="gyratory, 1000 stones")
ax[1].set(xlabel="strip travel [mm]", ylabel="pressure [kPa]", title="compaction flow test, quick")
for a in ax:
    a.grid(alpha=0.3); a.legend()
"""),
    md("""
The half-space film lets this 1000-stone sample compact steadily, from 42.5 % air voids after the
ramp to 16.9 % after 100 gyrations and still falling, with 1210 stone-bearing contacts at the end;
the confined film stops it at 31.9 % (−8.2 %-points) with 26: its pressure keeps the stones apart,
which is what the paper says its half-space film misses ("too compliant at high packing
densities"). Neither curve is a compacted mix's few per cent: the binder phase counts as material
and the 4 mm cut-off folds many stones into it (section 2). In the flow test the confined film
carries more under the strip over the first 4 mm of travel; the half-space run's last jump is a
chain of touching stones forming under a 20 mm strip in a 300-stone box. One seed each: a first
look, not an ensemble. The binder is a PLACEHOLDER set, and the bulk-modulus cap of the
specification is not built (the leading-order force grows without bound as the layer thins).

## 2. The fines cut-off

Stones below the cut-off are folded into the binder phase (Eq 1): a smaller cut-off means more,
smaller stones, a thinner film and more binder in the phase (φ_b). The same mix in the same 50 mm
mould, holding the same volume of mix as 300 stones at 4 mm, at cut-offs of 4, 2 and 1 mm
(`python benchmarks/cutoff_study.py`: two seeds, ten gyrations):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
for r in table("cutoff_study"):
    print(f"cut-off {float(r['cutoff_mm']):g} mm, seed {r['seed']}: {r['stones']} stones, t = {float(r['film_mm']):.3f} mm, "
          f"phi_b = {float(r['phi_b']):.3f}, air voids after ramp {float(r['voids_after_ramp_pct']):.2f} %, "
          f"change {float(r['change_pct_points']):+.2f} %-points, wall time {float(r['wall_s']) / 60:.1f} min")
"""),
    code("""
curves = table("cutoff_study_curves")
fig, ax = plt.subplots(figsize=(6.5, 4))
for k, c in enumerate(sorted({float(x["cutoff_mm"]) for x in curves}, reverse=True)):
    for seed in sorted({x["seed"] for x in curves}):
        sel = [x for x in curves if float(x["cutoff_mm"]) == c and x["seed"] == seed]
        ax.plot([int(x["gyration"]) for x in sel], [float(x["air_voids_pct"]) for x in sel], color=f"C{k}",
                label=f"{c:g} mm, seed {seed}")
ax.set(xlabel="gyration", ylabel="air voids [%]", title="the same mix at three fines cut-offs")
ax.grid(alpha=0.3); ax.legend(fontsize=8);
"""),
    md("""
What converges and what does not, at ten gyrations (mean ± standard error of two seeds): the
compaction itself — the air-void change, −9.28 ± 0.81, −10.01 ± 0.21 and −8.15 ± 0.69 %-points at
4, 2 and 1 mm — shows no trend beyond the seeds' spread, and neither does the median F/R0s² (4.6,
4.6, 5.4 MPa). The absolute voids after the ramp do not converge (45.0, 43.4, 40.1 %): each halving
turns binder phase into stones that pack. The largest F/R0s² and the fractures are set by the
smallest stones (48–73, 156–228, 257–336 MPa; fractured 0, 1 of 2 runs, 1 of 2 runs): the same force is 16 times the
F/R0s² on stones a quarter the size. Each halving costs 2.5× and then 3×
the wall time (more stones, and below 2 mm a smaller step). So, for this mix: 4 mm is enough for
the air-void change (2.5× cheaper than 2 mm); fractures and force maxima depend on the cut-off at
every size tried, so they must be reported with it — the paper's 2 mm is a choice, not a
converged answer; absolute voids need the smaller cut-off or the confined film of section 1.
"""),
    md("""

## 3. Any compaction temperature

The binder sets exist at 130 and 150 °C. `Binder.at_temperature(T, interpolate=True)` gives any T
from 110 to 170 °C: between the sets by interpolation, beyond them by time–temperature
superposition with an Arrhenius shift fitted through the two sets (labelled a PLACEHOLDER fit,
docs/physics.md §7.5); outside the range it refuses. The relaxation modulus at five temperatures:
"""),
    code("""
t = np.logspace(-4, 1, 200)
fig, ax = plt.subplots(figsize=(6.5, 4))
for T in (110, 130, 140, 150, 170):
    b = Binder.at_temperature(T, interpolate=True)
    ax.loglog(t, b.relaxation_modulus(t), label=f"{T} °C")
ax.set(xlabel="time [s]", ylabel="G(t) [Pa]", title="binder phase before scaling by φ_b (PLACEHOLDER sets)",
       ylim=(1e2, 1e8))    # (unscaled, sum alpha = 1: G relaxes to 0; the film's G_inf is G0 (1 - phi_b))
ax.grid(alpha=0.3); ax.legend();
"""),
    md("""
The paper finds more fractured stones when the mix is compacted colder. The quick gyratory test at
four temperatures, two seeds each, three gyrations (`python benchmarks/temperature_study.py --seeds 2019 7 --gyrations 3`):
"""),
    code("""
# NBVAL_CHECK_OUTPUT
rows = table("temperature_study")
for T in sorted({float(r["temperature_c"]) for r in rows}):
    sel = [r for r in rows if float(r["temperature_c"]) == T]
    touching = [int(r["stone_contacts"]) for r in sel]
    largest = [float(r["max_F_R0s2_MPa"]) for r in sel if int(r["stone_contacts"]) > 0]
    print(f"{T:g} °C: fractured {[int(r['fractured']) for r in sel]}, stone-bearing contacts {touching}, "
          + (f"largest F/R0s^2 {np.mean(largest):.1f} MPa (mean of the seeds with any), " if largest else "")
          + f"air-void change {np.mean([float(r['change_pct_points']) for r in sel]):+.2f} %-points")
"""),
    md("""
No stone fractured at any temperature in these 300-stone samples (the paper: 0–4 of 5000 after 100
gyrations), so the paper's "colder → more fractures" is not resolved at this size. What the runs do
show goes the other way in this model: colder binder is stiffer, its films keep the stones apart
(no stone-bearing contact at all at 110 °C after three gyrations, 319 at 170 °C), the sample
compacts less (−0.34 against −5.09 %-points), and the largest F/R0s² grows with temperature
(24 → 44 → 70 MPa from 130 to 170 °C), because only touching stones carry a stone force. In the
paper the stones fracture under the binder-film model's stone contacts as well; a colder mix that
fractures more needs its stones to touch, which here happens only after more gyrations (or with
a larger sample, more stones per chain). The temperature sets are PLACEHOLDERs: the shift between
them, and so this trend's size, is not measured data.
"""),
]


def main(only=()):
    """Write every notebook, or only those whose names start with one of ``only``."""
    for name, cells in (("01_lee_radok_single_contact", NB01), ("02_binder_film_and_stone", NB02),
                        ("03_weibull_fracture", NB03),
                        ("04_mix_design_and_packing", NB04), ("05_dem_engine", NB05),
                        ("06_compaction_flow_test", NB06), ("07_gyratory_compaction", NB07),
                        ("08_creep_and_burgers", NB08), ("09_speed_against_error", NB09),
                        ("10_reproducing_the_paper", NB10), ("11_beyond_the_paper", NB11)):
        if only and not name.startswith(tuple(only)):
            continue
        nb = nbf.v4.new_notebook()
        nb.cells = cells
        nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
        nbf.write(nb, HERE / f"{name}.ipynb")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
