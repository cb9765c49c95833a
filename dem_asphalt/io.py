"""Writing results: parameters.json, CSV tables, VTK particle snapshots for ParaView.

VTK: the legacy ASCII format (POLYDATA, one vertex per particle) with point data ``radius``,
``stone_radius``, ``velocity`` and any extra per-particle fields; ParaView draws the spheres with
its Glyph filter (scale by ``radius``).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

__all__ = ["write_parameters", "write_csv", "write_vtk"]


def _plain(obj):
    if isinstance(obj, dict):
        return {str(k): _plain(val) for k, val in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(val) for val in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_parameters(path, params: dict) -> None:
    Path(path).write_text(json.dumps(_plain(params), indent=2))


def write_csv(path, columns: dict) -> None:
    """Columns of equal length (name -> 1-D array) as a CSV with a header row."""
    names = list(columns)
    arrays = [np.asarray(columns[k]) for k in names]
    n = {a.shape[0] for a in arrays}
    if len(n) != 1:
        raise ValueError(f"columns must have equal lengths, got {sorted(n)}")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*arrays, strict=True):
            w.writerow([f"{float(x):.10g}" for x in row])


def write_vtk(path, x, radius, *, stone_radius=None, velocity=None, fields: dict | None = None) -> None:
    """One particle snapshot as legacy-VTK POLYDATA (positions in m)."""
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    lines = ["# vtk DataFile Version 3.0", "dem_asphalt particles", "ASCII", "DATASET POLYDATA",
             f"POINTS {n} double"]
    lines += [f"{p[0]:.9g} {p[1]:.9g} {p[2]:.9g}" for p in x]
    lines += [f"VERTICES {n} {2 * n}"] + [f"1 {k}" for k in range(n)]
    lines += [f"POINT_DATA {n}"]
    scalars = {"radius": radius, **({"stone_radius": stone_radius} if stone_radius is not None else {}),
               **(fields or {})}
    for name, val in scalars.items():
        a = np.asarray(val, dtype=float).reshape(n)
        lines += [f"SCALARS {name} double 1", "LOOKUP_TABLE default"] + [f"{q:.9g}" for q in a]
    if velocity is not None:
        lines += ["VECTORS velocity double"] + [f"{p[0]:.9g} {p[1]:.9g} {p[2]:.9g}"
                                                for p in np.asarray(velocity, dtype=float)]
    Path(path).write_text("\n".join(lines) + "\n")
