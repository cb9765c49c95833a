"""Snapshots of a scene's run for its animation (``python -m dem_asphalt animate DIR``).

A scene takes a frame every so many of its record intervals (at most ``limit`` frames a run):
the positions (float32), each stone's largest normalised contact force

    f_i = max over the compressive contacts c of i of F_c / R0s,c^2   [Pa]   (D15's measure)

its fracture count, the time, a label (phase, gyration) and the walls to draw (a plate: point and
normal; the CFT strip: its x extent and height). ``FrameRecorder.save`` writes them to
``frames.npz`` in the results folder, ``load_frames`` reads them back, ``write_animation`` renders them with
``viz.animation_frame_figure`` into a GIF (Pillow) and, when ffmpeg is on the PATH, an MP4;
``write_vtk_series`` into a ParaView time series (vtk/series.pvd: particles, contact forces as
lines, walls as polygons).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["FrameRecorder", "particle_force_levels", "load_frames", "write_animation", "write_vtk_series"]


def particle_force_levels(sim, forces=None) -> np.ndarray:
    """f_i = max_c F_c / R0s,c^2 [Pa] over the compressive pair contacts of each particle (0 for
    a particle without one); ``forces``: the list pairs' normal forces if already computed."""
    from .analysis import pair_stone_r0

    f = sim.pair_normal_forces() if forces is None else forces
    i, j = sim.pairs[:, 0], sim.pairs[:, 1]
    level = np.where(f > 0.0, f / pair_stone_r0(sim) ** 2, 0.0)
    out = np.zeros(sim.state.n)
    np.maximum.at(out, i, level)
    np.maximum.at(out, j, level)
    return out


class FrameRecorder:
    """Collects frames: ``take("start")``, then ``tick(label)`` once per record interval of the
    scene (``ticks`` of them in the run) takes a frame every ``every`` ticks, and ``finish(label)``
    the last; ``walls()`` returns the walls to draw at that instant (list of dicts)."""

    def __init__(self, sim, *, ticks: int, walls, limit: int = 120, geometry: dict):
        self.sim, self.walls, self.geometry = sim, walls, dict(geometry)
        if int(limit) < 3:
            raise ValueError(f"limit = {limit!r} is outside the valid range: integers >= 3")
        # the start, one every ``every`` ticks, and the end: at most ``limit`` frames
        self.every = max(1, math.ceil(int(ticks) / (int(limit) - 2)))
        self.count = 0
        self.frames = []

    def take(self, label: str) -> None:
        sim = self.sim
        f = sim.pair_normal_forces()
        touching = f > 0.0
        self.frames.append({"x": sim.state.x.astype(np.float32), "color": particle_force_levels(sim, f),
                            "fractured": sim.fracture_state.count.copy(), "time": sim.time,
                            "label": label, "walls": self.walls(),
                            "pairs": sim.pairs[touching].astype(np.int32),
                            "pair_force": f[touching].astype(np.float32)})

    def tick(self, label: str) -> None:
        self.count += 1
        if self.count % self.every == 0:
            self.take(label)

    def finish(self, label: str) -> None:
        """The run's end: a last frame unless the last tick took one."""
        if self.count % self.every != 0 or not self.frames:
            self.take(label)

    def save(self, path) -> None:
        """frames.npz: x (frames, n, 3) float32, color (frames, n) [Pa], fractured (frames, n),
        time (frames,), radius (n,), stone_radius (n,), the compressive contacts of all frames
        (pairs (k, 2), pair_force (k,) [N], frame k's rows pair_start[k]:pair_start[k + 1]), and a
        JSON record of the labels, walls and geometry."""
        if not self.frames:
            return
        meta = {"labels": [f["label"] for f in self.frames], "walls": [f["walls"] for f in self.frames],
                "geometry": self.geometry}
        np.savez_compressed(path, x=np.stack([f["x"] for f in self.frames]),
                            color=np.stack([f["color"] for f in self.frames]).astype(np.float32),
                            fractured=np.stack([f["fractured"] for f in self.frames]).astype(np.int16),
                            time=np.array([f["time"] for f in self.frames]),
                            radius=self.sim.state.radius.copy(),
                            stone_radius=self.sim.state.stone_radius.copy(),
                            pairs=np.concatenate([f["pairs"] for f in self.frames]).reshape(-1, 2),
                            pair_force=np.concatenate([f["pair_force"] for f in self.frames]),
                            pair_start=np.cumsum([0] + [f["pairs"].shape[0] for f in self.frames]),
                            meta=np.array(json.dumps(meta)))


    def restore(self, file, count: int) -> None:
        """Take back the frames of a ``save`` (a path or file object; a scene checkpoint) and the
        tick ``count`` they were taken at, to go on recording after them."""
        with np.load(file) as z:
            meta = json.loads(str(z["meta"]))
            st = z["pair_start"]
            self.frames = [{"x": z["x"][k], "color": z["color"][k], "fractured": z["fractured"][k],
                            "time": float(z["time"][k]), "label": meta["labels"][k],
                            "walls": meta["walls"][k], "pairs": z["pairs"][st[k]:st[k + 1]],
                            "pair_force": z["pair_force"][st[k]:st[k + 1]]}
                           for k in range(z["x"].shape[0])]
        self.count = int(count)


def load_frames(folder) -> dict:
    """The frames of a results folder: the arrays of frames.npz and its ``meta`` record."""
    path = Path(folder) / "frames.npz"
    if not path.is_file():
        raise ValueError(f"folder = {str(folder)!r} holds no frames.npz (valid: a results folder of "
                         "gyratory or cft from this version)")
    with np.load(path) as z:
        out = {k: z[k] for k in ("x", "color", "fractured", "time", "radius", "stone_radius", "pairs",
                                 "pair_force", "pair_start")}
        out["meta"] = json.loads(str(z["meta"]))
    return out


def write_animation(folder, *, fps: float = 10.0, mp4: bool | None = None, every: int = 1) -> list[Path]:
    """Render a results folder's frames (every ``every``-th, and the last) into ``animation.gif``
    (and ``animation.mp4`` when ffmpeg is on the PATH, or mp4=True, which then requires it).
    Colour: each stone's largest F/R0s^2 on one scale for the whole run (0 to the 99th
    percentile over all frames); stones that fractured have a red edge. Returns the files written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    from .viz import animation_frame_figure

    folder = Path(folder)
    fr = load_frames(folder)
    if not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps = {fps!r} is outside the valid range (0, inf)")
    if isinstance(every, bool) or int(every) != every or every < 1:
        raise ValueError(f"every = {every!r} is outside the valid range: integers >= 1")
    use_mp4 = shutil.which("ffmpeg") is not None if mp4 is None else bool(mp4)
    if use_mp4 and shutil.which("ffmpeg") is None:
        raise ValueError("mp4 = True needs ffmpeg on the PATH (apt-get install -y ffmpeg)")
    geo = fr["meta"]["geometry"]
    positive = fr["color"][fr["color"] > 0]
    vmax = float(np.percentile(positive, 99)) / 1e6 if positive.size else 1.0
    images = []
    count = fr["x"].shape[0]
    for k in sorted(set(range(0, count, int(every))) | {count - 1}):
        frame = {"x": fr["x"][k], "radius": fr["radius"], "color": fr["color"][k] / 1e6,
                 "fractured": fr["fractured"][k] > 0, "walls": fr["meta"]["walls"][k], **geo}
        title = (f"{geo.get('scene', '')}  t = {fr['time'][k] - fr['time'][0]:.2f} s  "
                 f"{fr['meta']['labels'][k]}  fractured: {int(np.count_nonzero(fr['fractured'][k]))}")
        fig = animation_frame_figure(frame, vmax=vmax, title=title)
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    written = []
    gif = folder / "animation.gif"
    images[0].save(gif, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0,
                   optimize=False)
    written.append(gif)
    if use_mp4:
        mp4_path = folder / "animation.mp4"
        with tempfile.TemporaryDirectory() as tmp:
            for k, im in enumerate(images):
                im.save(Path(tmp) / f"f{k:05d}.png")
            subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", f"{fps:g}", "-i",
                            str(Path(tmp) / "f%05d.png"), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                            "-pix_fmt", "yuv420p", str(mp4_path)], check=True)
        written.append(mp4_path)
    return written


def _wall_polygon(wall: dict, geometry: dict) -> np.ndarray:
    """The corners (4, 3) [m] of a wall as drawn in the VTK series: a plane wall as the square of
    the container's x range centred on its point, in its plane; the CFT strip as its rectangle."""
    lo, hi = geometry["x_range"]
    if wall["kind"] == "strip":
        y0 = geometry["y_centre"] - 2 * geometry["slab_half_width"]
        y1 = geometry["y_centre"] + 2 * geometry["slab_half_width"]
        z = wall["z"]
        return np.array([[wall["x0"], y0, z], [wall["x1"], y0, z], [wall["x1"], y1, z], [wall["x0"], y1, z]])
    p, n = np.asarray(wall["point"], float), np.asarray(wall["normal"], float)
    n = n / np.linalg.norm(n)
    e1 = np.cross(n, [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    h = 0.5 * (hi - lo)
    return np.array([p + h * (a * e1 + b * e2) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def write_vtk_series(folder) -> Path:
    """Write a results folder's frames as a ParaView time series: vtk/particles_NNNN.vtp (points
    with radius, stone_radius, force_level [Pa], fractured), vtk/contacts_NNNN.vtp (a line between
    the centres of every compressive contact, cell data normal_force [N]), vtk/walls_NNNN.vtp (the
    moving walls as polygons), and vtk/series.pvd tying them to the frames' times. Returns the
    .pvd path (open it in ParaView; Glyph the particles by ``radius``)."""
    from .io import write_vtp

    folder = Path(folder)
    fr = load_frames(folder)
    out = folder / "vtk"
    out.mkdir(exist_ok=True)
    entries = []
    geo = fr["meta"]["geometry"]
    for k in range(fr["x"].shape[0]):
        x = fr["x"][k].astype(float)
        a, b = fr["pair_start"][k], fr["pair_start"][k + 1]
        files = {
            "particles": write_vtp(out / f"particles_{k:04d}.vtp", x, point_data={
                "radius": fr["radius"], "stone_radius": fr["stone_radius"],
                "force_level": fr["color"][k], "fractured": fr["fractured"][k]}),
            "contacts": write_vtp(out / f"contacts_{k:04d}.vtp", x, lines=fr["pairs"][a:b],
                                  cell_data={"normal_force": fr["pair_force"][a:b]}),
        }
        walls = fr["meta"]["walls"][k]
        if walls:
            corners = np.concatenate([_wall_polygon(w, geo) for w in walls])
            polys = np.arange(corners.shape[0]).reshape(-1, 4)
            files["walls"] = write_vtp(out / f"walls_{k:04d}.vtp", corners, polys=polys)
        for part, path in files.items():
            entries.append(f'    <DataSet timestep="{fr["time"][k]:.9g}" group="{part}" part="'
                           f'{list(files).index(part)}" file="{path.name}"/>')
    pvd = out / "series.pvd"
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                   + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd
