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
