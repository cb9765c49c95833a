"""Shared helpers for the benchmark scripts: output folder, environment note, table writing."""

import csv
import os
import platform
from pathlib import Path

# BLAS threads spin on the second core after any BLAS call and steal time from the kernels being
# timed on this 2-core class of machine; the benchmarks time only our own loops.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

OUT = Path(__file__).resolve().parent / "out"


def environment() -> str:
    import numpy as np

    from dem_asphalt._core import openmp_enabled

    return (f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cores, "
            f"OpenMP {'on' if openmp_enabled() else 'off'}")


def write(name: str, rows: list[dict], markdown: str) -> None:
    OUT.mkdir(exist_ok=True)
    with open(OUT / f"{name}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (OUT / f"{name}.md").write_text(markdown + "\n")
    print(markdown)
    print(f"\nwritten: benchmarks/out/{name}.csv and .md")


def save_figure(fig, name: str) -> None:
    """Grid and legend on every axis, tight layout, benchmarks/out/<name>.png."""
    for a in fig.axes:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8)
    fig.tight_layout()
    OUT.mkdir(exist_ok=True)
    fig.savefig(OUT / f"{name}.png", dpi=110)
