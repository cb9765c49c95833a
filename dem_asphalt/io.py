"""Writing and reading results: parameters.json, CSV tables, VTK particle snapshots for ParaView;
``load_results(folder)`` reads a scene's results folder back into Python.

VTK: the legacy ASCII format (POLYDATA, one vertex per particle) with point data ``radius``,
``stone_radius``, ``velocity`` and any extra per-particle fields; ParaView draws the spheres with
its Glyph filter (scale by ``radius``). ``write_vtp``: one XML PolyData file (binary arrays) with points,
optional lines or polygons, point and cell data: the pieces of a time series
(frames.write_vtk_series).
"""

from __future__ import annotations

import base64
import csv
import json
import struct
from pathlib import Path

import numpy as np

__all__ = ["write_parameters", "write_csv", "write_vtk", "write_vtp", "read_csv", "read_vtk",
           "load_results", "Results"]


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


def _data_array(name, values) -> str:
    """A DataArray in VTK's inline binary format: base64 of a UInt32 byte count and the
    little-endian values (Int32 for integers, Float64 otherwise)."""
    a = np.asarray(values)
    kind, dtype = ("Int32", "<i4") if np.issubdtype(a.dtype, np.integer) else ("Float64", "<f8")
    comps = 1 if a.ndim == 1 else a.shape[1]
    raw = np.ascontiguousarray(a, dtype=dtype).tobytes()
    body = base64.b64encode(struct.pack("<I", len(raw)) + raw).decode("ascii")
    return (f'<DataArray type="{kind}" Name="{name}" NumberOfComponents="{comps}" format="binary">'
            f"{body}</DataArray>")


def write_vtp(path, points, *, point_data: dict | None = None, lines=None, polys=None,
              cell_data: dict | None = None) -> Path:
    """One VTK XML PolyData file (inline binary arrays): points (n, 3) [m]; vertices for every
    point unless ``lines`` (k, 2) or ``polys`` (k, c) index rows are given; point_data (n,) or
    (n, 3) and cell_data (k,) arrays by name. Returns the path."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    n = pts.shape[0]
    cells = {"Verts": np.arange(n).reshape(-1, 1)} if lines is None and polys is None else {}
    if lines is not None:
        cells["Lines"] = np.asarray(lines, dtype=np.int64).reshape(-1, 2)
    if polys is not None:
        cells["Polys"] = np.asarray(polys, dtype=np.int64)
    counts = {k: (c.shape[0] if c.size else 0) for k, c in cells.items()}
    head = " ".join(f'NumberOf{k}="{counts.get(k, 0)}"' for k in ("Verts", "Lines", "Strips", "Polys"))
    parts = ['<?xml version="1.0"?>', '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
             "<PolyData>", f'<Piece NumberOfPoints="{n}" {head}>',
             "<Points>" + _data_array("Points", pts) + "</Points>"]
    for tag, data in (("PointData", point_data), ("CellData", cell_data)):
        if data:
            parts.append(f"<{tag}>" + "".join(_data_array(k, v) for k, v in data.items()) + f"</{tag}>")
    for kind, c in cells.items():
        offsets = np.arange(1, c.shape[0] + 1) * (c.shape[1] if c.ndim == 2 else 1)
        parts.append(f"<{kind}>" + _data_array("connectivity", c.astype(np.int32).ravel())
                     + _data_array("offsets", offsets.astype(np.int32)) + f"</{kind}>")
    parts += ["</Piece>", "</PolyData>", "</VTKFile>"]
    Path(path).write_text("\n".join(parts) + "\n")
    return Path(path)


def read_csv(path) -> dict:
    """A CSV of ``write_csv``: {column name: 1-D float array}."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise ValueError(f"{path}: empty file, expected a header row")
    names, body = rows[0], rows[1:]
    for k, row in enumerate(body, start=2):
        if len(row) != len(names):
            raise ValueError(f"{path}, line {k}: {len(row)} cells, the header has {len(names)}")
    data = np.array(body, dtype=float).reshape(len(body), len(names))
    return {name: data[:, j].copy() for j, name in enumerate(names)}


def read_vtk(path) -> dict:
    """A snapshot of ``write_vtk``: {"x": (n, 3), and every point field by name ((n,) scalars,
    (n, 3) vectors)}."""
    tokens = Path(path).read_text().split("\n")
    out, k = {}, 0
    n = 0
    while k < len(tokens):
        line = tokens[k].split()
        k += 1
        if not line:
            continue
        if line[0] == "POINTS":
            n = int(line[1])
            out["x"] = np.array([tokens[k + i].split() for i in range(n)], dtype=float).reshape(n, 3)
            k += n
        elif line[0] == "SCALARS":
            k += 1      # LOOKUP_TABLE
            out[line[1]] = np.array(tokens[k:k + n], dtype=float)
            k += n
        elif line[0] == "VECTORS":
            out[line[1]] = np.array([tokens[k + i].split() for i in range(n)], dtype=float).reshape(n, 3)
            k += n
    if "x" not in out:
        raise ValueError(f"{path}: no POINTS section, not a particle snapshot of write_vtk")
    return out


class Results(dict):
    """A results folder read back: ``parameters`` (parameters.json), one entry per CSV by its
    stem (e.g. ``gyratory``, ``timeseries``, ``contact_forces_gyration001``: {column: array}),
    ``final`` and ``settled`` (the VTK snapshots: positions ``x``, ``radius``, ...) and
    ``folder``; items also as attributes."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def load_results(folder) -> Results:
    """Read a scene's results folder (``python -m dem_asphalt gyratory | cft | creep``, or a
    result's ``save``) back: parameters, every CSV table and the final state."""
    folder = Path(folder)
    par = folder / "parameters.json"
    if not par.is_file():
        raise ValueError(f"folder = {str(folder)!r} holds no parameters.json: not a results folder")
    out = Results(folder=folder, parameters=json.loads(par.read_text()))
    for f in sorted(folder.glob("*.csv")):
        out[f.stem] = read_csv(f)
    for name in ("settled", "final"):
        if (folder / f"{name}.vtk").is_file():
            out[name] = read_vtk(folder / f"{name}.vtk")
    return out
