"""Contact updates per second of the binder-film law: compiled kernel vs NumPy reference.

Normal-only (a scene without friction) and full (normal + tangential, frame rotation, Coulomb),
1 and 2 threads, on m random contacts (17 % with the stones touching).

    python benchmarks/kernel_throughput.py [--contacts 100000]
"""

import argparse

import _common
import numpy as np

from dem_asphalt.benchmarking import median_time
from dem_asphalt.contacts import BinderFilmContact, ContactForces
from dem_asphalt.materials import Binder, Stone


def run(law, m, tangential, backend, threads, repeats=15):
    rng = np.random.default_rng(0)
    hist = law.new_history(m, tangential=tangential)
    r = rng.uniform(1e-3, 8e-3, (m, 2))
    psi = np.ones((m, 2))
    h = rng.uniform(0.0, 1.2e-3, m)
    n = rng.normal(size=(m, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    normal = n if tangential else np.zeros((0, 3))
    ds = rng.normal(scale=1e-7, size=(m, 3)) if tangential else np.zeros((0, 3))
    out = ContactForces.empty(m)   # reused output buffers, as an engine keeps them
    step = lambda: law.contact_step(hist, h, 1e-5, r, psi, ds, normal, False, backend, threads, out)  # noqa: E731
    step()
    return m / median_time(step, repeats)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--contacts", type=int, default=100_000)
    a = p.parse_args(argv)
    law = BinderFilmContact(Stone(), Binder.at_temperature(150).scaled(0.43), film_thickness=0.5e-3)
    rows = []
    for tangential in (False, True):
        ref = run(law, a.contacts, tangential, "numpy", 1, repeats=5)
        rows.append(dict(physics="normal + tangential" if tangential else "normal only",
                         backend="numpy reference", threads=1, updates_per_second=ref, vs_numpy=1.0))
        for threads in (1, 2):
            rate = run(law, a.contacts, tangential, "cython", threads)
            rows.append(dict(physics=rows[-1]["physics"], backend="cython kernel", threads=threads,
                             updates_per_second=rate, vs_numpy=rate / ref))
    lines = ["# Binder-film law: contact updates per second", "",
             f"{a.contacts} contacts, 2 Prony branches; environment: {_common.environment()}.",
             "Timed: one call of the law's step (including the Python wrapper), median of repeats.", "",
             "| physics | backend | threads | updates / s | x NumPy reference |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['physics']} | {r['backend']} | {r['threads']} | "
                     f"{r['updates_per_second']:.3g} | {r['vs_numpy']:.1f} |")
    _common.write("kernel_throughput", rows, "\n".join(lines))


if __name__ == "__main__":
    main()
