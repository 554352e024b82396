"""The model over one gait cycle: poses from the results file, MuJoCo or stick-figure frames, the GIF."""

from __future__ import annotations

import io

import mujoco
import numpy as np
import pytest
from PIL import Image
from test_report_synthetic import write_walk

from gaitsim.report import animation
from gaitsim.report.inputs import load_input
from gaitsim.report.render_frames import render_poses

# Two hinged links in the x-y plane (y up, like the gait model); a slide follows the hinge by a
# joint-equality polynomial, as a coupled knee translation would.
TOY = """
<mujoco>
  <worldbody>
    <body name="pelvis" pos="0 1 0">
      <joint name="tilt" type="hinge" axis="0 0 1"/>
      <geom type="sphere" size="0.05"/>
      <body name="thigh_r" pos="0 -0.1 0">
        <joint name="hip_r" type="hinge" axis="0 0 1"/>
        <joint name="slide_r" type="slide" axis="1 0 0"/>
        <geom type="capsule" fromto="0 0 0 0 -0.4 0" size="0.03"/>
        <body name="shank_r" pos="0 -0.45 0"><geom type="sphere" size="0.04"/></body>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="slide_r" joint2="hip_r" polycoef="0.01 0.02 0.5 0 0"/></equality>
</mujoco>
"""


@pytest.fixture(scope="module")
def toy():
    return mujoco.MjModel.from_xml_string(TOY)


def test_named_coordinates_go_to_their_joints_and_couplings_follow(toy):
    coords = np.array([[0.1, 0.4], [0.0, -0.2]])
    qpos = animation.model_qpos(toy, ("tilt", "hip_r"), coords)
    hip = coords[:, 1]
    np.testing.assert_allclose(qpos[:, toy.joint("tilt").qposadr[0]], coords[:, 0])
    np.testing.assert_allclose(qpos[:, toy.joint("hip_r").qposadr[0]], hip)
    np.testing.assert_allclose(qpos[:, toy.joint("slide_r").qposadr[0]], 0.01 + 0.02 * hip + 0.5 * hip**2)


def test_bones_join_each_body_to_its_parent(toy):
    bones = animation.bones(toy)
    links = {(b.body, tuple(np.round(b.end, 3))) for b in bones}
    assert (1, (0.0, -0.1, 0.0)) in links  # pelvis -> thigh origin
    assert (2, (0.0, -0.45, 0.0)) in links  # thigh -> shank origin
    assert {b.color for b in bones if b.body == 2} == {animation.SIDE_COLORS["r"]}


def test_stick_frames_move_with_the_pose(toy):
    qpos = np.zeros((2, toy.nq))
    qpos[1, toy.joint("hip_r").qposadr[0]] = 1.0
    frames = animation.stick_frames(toy, qpos)
    assert frames.shape == (2, animation.FRAME_HEIGHT, animation.FRAME_WIDTH, 3)
    assert frames.dtype == np.uint8
    red = np.all(frames == (214, 39, 40), axis=-1)  # the right thigh, SIDE_COLORS["r"]
    assert red[0].sum() > 50 and red[1].sum() > 50
    assert not np.array_equal(red[0], red[1])


def test_mujoco_renderer_draws_the_poses(toy):
    qpos = np.zeros((3, toy.nq))
    qpos[:, toy.joint("hip_r").qposadr[0]] = [0.0, 0.5, 1.0]
    rendered = render_poses(toy, qpos, width=64, height=48)
    if rendered is None:
        pytest.skip("no OpenGL backend (EGL or OSMesa) here: reports fall back to the stick figure")
    frames, backend = rendered
    assert backend in ("egl", "osmesa")
    assert frames.shape == (3, 48, 64, 3)
    assert not np.array_equal(frames[0], frames[2])


def test_gif_loops_all_frames_at_the_stated_rate():
    frames = np.zeros((5, 20, 30, 3), dtype=np.uint8)
    for i in range(5):
        frames[i, :, i * 6 : i * 6 + 6] = 255
    gif = Image.open(io.BytesIO(animation.gif_bytes(frames)))
    assert gif.n_frames == 5
    assert gif.info["duration"] == 1000 // animation.GIF_FPS
    assert gif.info["loop"] == 0


def test_model_section_shows_the_middle_right_cycle(tmp_path, monkeypatch):
    monkeypatch.setenv("GAITSIM_RENDERER", "stick")
    inp = load_input(write_walk(tmp_path / "walk.h5", strides=4))
    # right strikes at 0.2, 1.3, 2.4, 3.5, 4.6 s: four cycles, the middle one (index 2) is 2.4-3.5 s
    side, start, end = animation._middle_cycle(inp)
    assert side == "r" and (start, end) == pytest.approx((2.4, 3.5))
    section = animation.model_section(inp)
    assert "right gait cycle" in section.animation_caption and "stick figure" in section.animation_caption
    gif = Image.open(io.BytesIO(section.animation_gif))
    assert gif.n_frames == round(1.1 * animation.GIF_FPS)
