"""Render model poses with MuJoCo's offscreen renderer, in a child process.

MuJoCo picks its GL backend (``MUJOCO_GL``) once per process and a broken GL stack can crash the
process outright, so :func:`render_poses` runs this module as a child with each backend in turn; the
report falls back to a stick figure when none works.

Child usage: ``python -m gaitsim.report.render_frames MODEL.mjb POSES.npz OUT.npz``
(POSES holds ``qpos`` (F, nq), ``width``, ``height``; OUT gets ``frames`` (F, H, W, 3) uint8).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

GL_BACKENDS = ("egl", "osmesa")
CHILD_TIMEOUT_S = 120
#: Camera distance from the pelvis, m, looking at the model's right side.
CAMERA_DISTANCE = 2.6
#: Camera height (m): the middle of the body, so ground and head both show.
CAMERA_HEIGHT = 0.85


def render_poses(model, qpos: np.ndarray, *, width: int, height: int) -> tuple[np.ndarray, str] | None:
    """Images (F, H, W, 3) of each pose and the GL backend that drew them, or None when GL fails."""
    import mujoco

    with tempfile.TemporaryDirectory(prefix="gaitsim-render-") as tmp:
        model_file, poses, out = Path(tmp, "model.mjb"), Path(tmp, "poses.npz"), Path(tmp, "frames.npz")
        mujoco.mj_saveModel(model, str(model_file), None)
        np.savez(poses, qpos=qpos, width=width, height=height)
        for backend in GL_BACKENDS:
            env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
            cmd = [
                sys.executable,
                "-m",
                "gaitsim.report.render_frames",
                str(model_file),
                str(poses),
                str(out),
            ]
            try:
                done = subprocess.run(cmd, env=env, capture_output=True, timeout=CHILD_TIMEOUT_S, check=False)
            except subprocess.TimeoutExpired:
                continue
            if done.returncode == 0 and out.is_file():
                with np.load(out) as data:
                    frames = data["frames"]
                if frames.shape[0] == qpos.shape[0] and frames.std() > 1.0:
                    return frames, backend
    return None


def _render_child(model_file: str, poses_file: str, out_file: str) -> None:
    import mujoco

    model = mujoco.MjModel.from_binary_path(model_file)
    with np.load(poses_file) as poses:
        qpos, width, height = poses["qpos"], int(poses["width"]), int(poses["height"])
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    data = mujoco.MjData(model)
    renderer = mujoco.Renderer(model, height, width)
    frames = np.empty((len(qpos), height, width, 3), dtype=np.uint8)
    try:
        for i, q in enumerate(qpos):
            data.qpos[:] = q
            mujoco.mj_kinematics(model, data)
            renderer.update_scene(data)
            _side_view(renderer.scene, data.xpos[1])
            frames[i] = renderer.render()
    finally:
        renderer.close()
    np.savez_compressed(out_file, frames=frames)


def _side_view(scene, target: np.ndarray) -> None:
    """Point both eye cameras at ``target`` from its right (+z in the OpenSim frame), y up.

    MuJoCo's free camera assumes z is up; the model keeps OpenSim's y-up frame, so the GL cameras are
    set directly.
    """
    for cam in scene.camera:
        cam.pos[:] = (target[0], CAMERA_HEIGHT, target[2] + CAMERA_DISTANCE)
        cam.forward[:] = (0.0, 0.0, -1.0)
        cam.up[:] = (0.0, 1.0, 0.0)


if __name__ == "__main__":
    _render_child(*sys.argv[1:4])
