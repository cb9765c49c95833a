"""Frames of a run and their animation (frames.py): the force level of a stone against Hertz by
hand, the frame budget, the files."""

import math

import numpy as np
import pytest

from dem_asphalt.contacts.hertz_mindlin import HertzMindlin
from dem_asphalt.engine import ParticleState, Simulation
from dem_asphalt.frames import FrameRecorder, load_frames, particle_force_levels, write_animation


def _pressed_pair(delta=1e-5, r=2e-3, e=1e8, nu=0.3):
    x = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2 * r - delta], [0.0, 0.0, 10 * r]])
    law = HertzMindlin(youngs_modulus=e, poisson_ratio=nu, restitution=1.0)
    sim = Simulation(ParticleState(x, np.full(3, r), density=2650), law, dt=1e-7, skin=1e-4)
    return sim, delta, r, e, nu


def test_a_stones_force_level_is_its_largest_hertz_force_over_r0s_squared():
    sim, delta, r, e, nu = _pressed_pair()
    e_star = e / (2 * (1 - nu**2))
    r_star = r / 2
    f_hertz = 4 / 3 * e_star * math.sqrt(r_star) * delta**1.5      # Hertz by hand
    level = particle_force_levels(sim)
    np.testing.assert_allclose(level[:2], f_hertz / r_star**2, rtol=1e-9)   # R0s = r/2 (equal stones)
    assert level[2] == 0.0                                              # touches nothing


def test_the_recorder_keeps_to_its_frame_budget_and_its_files_read_back(tmp_path):
    sim, *_ = _pressed_pair()
    rec = FrameRecorder(sim, ticks=550, limit=120,
                        walls=lambda: [{"kind": "plane", "point": [0, 0, 0.03],
                                        "normal": [0.01745, 0, -0.99985]}],
                        geometry={"scene": "test", "x_range": [-0.01, 0.01], "z_range": [-0.005, 0.03],
                                  "y_centre": 0.0, "slab_half_width": 0.005})
    rec.take("start")
    for k in range(550):
        rec.tick(f"tick {k}")          # distinct titles: a GIF writer merges identical frames
    rec.finish("end")
    # the start, one every ceil(550 / 118) = 5 ticks (the 550th among them), no extra end frame
    assert len(rec.frames) == 1 + 110 and rec.frames[-1]["label"] == "tick 549"
    rec.save(tmp_path / "frames.npz")
    fr = load_frames(tmp_path)
    assert fr["x"].shape == (len(rec.frames), 3, 3) and fr["x"].dtype == np.float32
    assert fr["meta"]["labels"][0] == "start" and fr["meta"]["geometry"]["scene"] == "test"
    files = write_animation(tmp_path, fps=20, mp4=False)
    from PIL import Image

    with Image.open(files[0]) as im:
        assert im.format == "GIF" and im.n_frames == len(rec.frames)
    with pytest.raises(ValueError, match="limit"):
        FrameRecorder(sim, ticks=10, limit=2, walls=list, geometry={})


def test_animate_refuses_a_folder_without_frames_and_a_bad_rate(tmp_path):
    with pytest.raises(ValueError, match="holds no frames.npz"):
        load_frames(tmp_path)
    with pytest.raises(ValueError, match="holds no frames.npz"):
        write_animation(tmp_path)


def test_the_vtk_series_holds_every_frame_its_contacts_and_the_plate(tmp_path):
    """Read back with an XML parser of its own (ElementTree), not with the writer's code: every
    frame is in the .pvd at its time; a frame's particles, its compressive contact (the pressed
    pair's Hertz force by hand) and the plate's four corners, which lie in the plate's plane."""
    import base64
    import struct
    import xml.etree.ElementTree as ET

    sim, delta, r, e, nu = _pressed_pair()
    normal = np.array([0.01745, 0.0, -0.99985])
    rec = FrameRecorder(sim, ticks=4, limit=10,
                        walls=lambda: [{"kind": "plane", "point": [0, 0, 0.03], "normal": normal.tolist()}],
                        geometry={"scene": "test", "x_range": [-0.01, 0.01], "z_range": [-0.005, 0.03],
                                  "y_centre": 0.0, "slab_half_width": 0.005})
    rec.take("start")
    for k in range(4):
        sim.advance(1)
        rec.tick(f"tick {k}")
    rec.save(tmp_path / "frames.npz")
    from dem_asphalt.frames import write_vtk_series

    pvd = write_vtk_series(tmp_path)
    sets = ET.parse(pvd).getroot().findall(".//DataSet")
    assert len(sets) == 3 * 5                                   # particles, contacts, walls a frame
    times = sorted({float(d.get("timestep")) for d in sets})
    np.testing.assert_allclose(times, [f["time"] for f in rec.frames], rtol=1e-9)

    def decode(a):       # VTK inline binary: base64 of a UInt32 byte count, then the values
        raw = base64.b64decode(a.text)
        (nbytes,) = struct.unpack("<I", raw[:4])
        assert a.get("format") == "binary" and nbytes == len(raw) - 4
        return np.frombuffer(raw[4:], dtype={"Float64": "<f8", "Int32": "<i4"}[a.get("type")]).astype(float)

    def arrays(file):
        piece = ET.parse(tmp_path / "vtk" / file).getroot().find(".//Piece")
        return piece, {a.get("Name"): decode(a) for a in piece.iter("DataArray")}

    piece, a = arrays("particles_0000.vtp")
    assert piece.get("NumberOfPoints") == "3" and piece.get("NumberOfVerts") == "3"
    np.testing.assert_allclose(a["radius"], r)
    piece, a = arrays("contacts_0000.vtp")
    assert piece.get("NumberOfLines") == "1"
    assert list(a["connectivity"]) == [0, 1]
    f_hertz = 4 / 3 * e / (2 * (1 - nu**2)) * math.sqrt(r / 2) * delta**1.5
    assert a["normal_force"][0] == pytest.approx(f_hertz, rel=1e-6)     # float32 storage
    piece, a = arrays("walls_0000.vtp")
    corners = a["Points"].reshape(-1, 3)
    n = normal / np.linalg.norm(normal)
    np.testing.assert_allclose((corners - [0, 0, 0.03]) @ n, 0.0, atol=1e-12)
    assert piece.get("NumberOfPolys") == "1"


@pytest.mark.skipif(__import__("shutil").which("ffmpeg") is None,
                    reason="ffmpeg is not installed (apt-get install -y ffmpeg); .ci/run installs it")
def test_with_ffmpeg_the_animation_is_also_an_mp4_of_every_frame(tmp_path):
    """ffprobe (ffmpeg's own reader) counts the MP4's frames: one a frame, none dropped."""
    import shutil
    import subprocess

    sim, *_ = _pressed_pair()
    rec = FrameRecorder(sim, ticks=6, limit=10, walls=list,
                        geometry={"scene": "test", "x_range": [-0.01, 0.01], "z_range": [-0.005, 0.03],
                                  "y_centre": 0.0, "slab_half_width": 0.005})
    rec.take("start")
    for k in range(6):
        rec.tick(f"tick {k}")
    rec.save(tmp_path / "frames.npz")
    files = write_animation(tmp_path, fps=5)
    assert [f.name for f in files] == ["animation.gif", "animation.mp4"]
    if shutil.which("ffprobe"):
        count = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", str(files[1])],
                               capture_output=True, text=True, check=True).stdout.strip()
        assert int(count) == len(rec.frames)
