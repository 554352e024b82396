"""The model walking one gait cycle: a filmstrip and a GIF, from the simulation's own states.

Poses are the results file's OpenSim coordinates (m, rad, OpenSim signs, as the model takes them) at
evenly spaced instants of one gait cycle (of the right side when it has one). MuJoCo's offscreen
renderer draws them where a GL backend works (:mod:`gaitsim.report.render_frames`); otherwise a
matplotlib stick figure is drawn from the bodies' positions (``GAITSIM_RENDERER=stick`` forces it).
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from functools import partial

import numpy as np

from gaitsim.report import figures
from gaitsim.report.inputs import ReportInput
from gaitsim.report.sections import Section
from gaitsim.report.style import SIDE_COLORS, SIDE_NAMES

FILM_FRAMES = 8
GIF_FPS = 20
FRAME_WIDTH, FRAME_HEIGHT = 320, 280
_NEUTRAL = "#555555"


@dataclass(frozen=True)
class ModelAnimation:
    """Filmstrip frames with their % of the gait cycle, the GIF, and how the frames were drawn."""

    film: tuple[np.ndarray, ...]
    film_pct: tuple[float, ...]
    gif: bytes
    renderer: str  # e.g. "MuJoCo offscreen (egl)" or "stick figure"


def model_section(inp: ReportInput):
    """The report section showing the model over one cycle (or why it cannot)."""
    reason = ""
    anim = None
    cycle = _middle_cycle(inp)
    if inp.simulation is None or inp.trajectory is None:
        reason = "no input is a simulation"
    elif cycle is None:
        reason = "no complete gait cycle"
    else:
        anim = animate_trajectory(inp.trajectory, cycle[1], cycle[2])
    if anim is None or cycle is None:
        return Section(
            "model",
            "The model over one gait cycle",
            f"Not available: {reason}.",
            draw=partial(figures.draw_filmstrip, frames=[], percents=[], caption=""),
            height_in=1.2,
        )
    side = SIDE_NAMES[cycle[0]]
    caption = f"{inp.name}, {side} gait cycle from {side} foot strike; drawn by {anim.renderer}"
    return Section(
        "model",
        "The model over one gait cycle",
        f"Snapshots of the simulated model at equal steps of one {side} gait cycle (viewed from its right, "
        "walking to the right; right leg red, left blue), and the same cycle as an animation.",
        draw=partial(
            figures.draw_filmstrip, frames=list(anim.film), percents=list(anim.film_pct), caption=caption
        ),
        height_in=2.4,
        animation_gif=anim.gif,
        animation_caption=f"Animation: {caption}, {GIF_FPS} frames/s, looping.",
    )


def _middle_cycle(inp: ReportInput) -> tuple[str, float, float] | None:
    """Side, start and end (s) of the middle complete cycle (right side first): past the start-up."""
    for side in ("r", "l"):
        strikes = np.asarray(inp.cycles.side(side).strikes, dtype=float)
        if strikes.ndim == 2 and len(strikes):
            start, end = strikes[len(strikes) // 2]
            return side, float(start), float(end)
    return None


def animate_trajectory(tr, start: float, end: float) -> ModelAnimation:
    """Poses of the cycle ``start``–``end`` (s) of a results file's trajectory, as filmstrip and GIF."""
    from gaitsim.model import build_model
    from gaitsim.results import COORDINATE_NAMES

    gait_model = build_model()
    model = gait_model.model
    n_gif = max(int(round((end - start) * GIF_FPS)), 2)
    gif_times = np.linspace(start, end, n_gif, endpoint=False)
    film_pct = np.linspace(0.0, 100.0, FILM_FRAMES, endpoint=False)
    film_times = start + film_pct / 100.0 * (end - start)
    times = np.concatenate([film_times, gif_times])
    coords = np.stack([np.interp(times, tr.time, tr.qpos[:, j]) for j in range(tr.qpos.shape[1])], axis=1)
    qpos = model_qpos(model, COORDINATE_NAMES, coords)

    rendered = None
    if os.environ.get("GAITSIM_RENDERER", "auto") != "stick":
        from gaitsim.report.render_frames import render_poses

        rendered = render_poses(visual_model(gait_model), qpos, width=FRAME_WIDTH, height=FRAME_HEIGHT)
    if rendered is not None:
        frames, backend = rendered
        renderer = f"MuJoCo offscreen renderer ({backend})"
    else:
        frames = stick_frames(model, qpos)
        renderer = "stick figure (no OpenGL backend available)"
    margin = FRAME_WIDTH * 3 // 16  # the model walks in the middle 5/8 of the view
    film = frames[:FILM_FRAMES, :, margin : FRAME_WIDTH - margin]
    return ModelAnimation(
        tuple(film), tuple(float(p) for p in film_pct), gif_bytes(frames[FILM_FRAMES:]), renderer
    )


def model_qpos(model, names, coords: np.ndarray) -> np.ndarray:
    """Model ``qpos`` rows (F, nq) from coordinate values (F, len(names)) named by joint.

    Joints the results do not store (e.g. knee translations coupled to the knee angle) follow their
    joint-equality polynomial, so the knee moves as in the simulation.
    """
    import mujoco

    qpos = np.tile(model.qpos0, (len(coords), 1))
    for j, name in enumerate(names):
        qpos[:, model.joint(name).qposadr[0]] = coords[:, j]
    for e in range(model.neq):
        if model.eq_type[e] != mujoco.mjtEq.mjEQ_JOINT or not model.eq_active0[e]:
            continue
        follower, leader = model.eq_obj1id[e], model.eq_obj2id[e]
        if leader < 0:
            continue
        c = model.eq_data[e, :5]
        x = qpos[:, model.jnt_qposadr[leader]] - model.qpos0[model.jnt_qposadr[leader]]
        y = c[0] + c[1] * x + c[2] * x**2 + c[3] * x**3 + c[4] * x**4
        qpos[:, model.jnt_qposadr[follower]] = model.qpos0[model.jnt_qposadr[follower]] + y
    return qpos


@dataclass(frozen=True)
class Bone:
    """A drawn segment fixed in one body: ``start``/``end`` (3,) in that body's frame, m."""

    body: int
    start: tuple[float, float, float]
    end: tuple[float, float, float]
    color: str
    radius: float = 0.025


HEAD_RADIUS = 0.1


def trunk_line() -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Lumbar joint and head centre in the pelvis frame (m), from the .osim tables.

    The MuJoCo model fuses torso and head into the pelvis body; the .osim places the torso at the
    ``back`` joint, locked at its default lumbar angle, and welds the head on the torso.
    """
    from gaitsim.model.tables import osim_body

    back = osim_body("torso")["joint"]
    base = np.asarray(back["location_in_parent"], dtype=float)
    angle = float(back["coordinates"][0]["default"])  # rad, about z (OpenSim: + = extension)
    hx, hy, _ = osim_body("head")["joint"]["location_in_parent"]
    c, s = np.cos(angle), np.sin(angle)
    head = base + np.array([c * hx - s * hy, s * hx + c * hy, 0.0])
    return tuple(float(v) for v in base), tuple(float(v) for v in head)


#: Heights (m) shown by the stick figure.
VIEW_BOTTOM, VIEW_TOP = -0.1, 1.75


def bones(model) -> list[Bone]:
    """Segments to draw: body origin to each child's origin, lumbar joint and trunk, each foot's triangle."""
    import mujoco

    lumbar, head = trunk_line()
    out = [Bone(1, (0.0, 0.0, 0.0), lumbar, _NEUTRAL), Bone(1, lumbar, head, _NEUTRAL, 0.06)]
    for child in range(2, model.nbody):
        parent = int(model.body_parentid[child])
        out.append(
            Bone(parent, (0.0, 0.0, 0.0), tuple(model.body_pos[child]), _side_color(model.body(child).name))
        )
    for body in range(2, model.nbody):
        spheres = [
            g
            for g in range(model.ngeom)
            if model.geom_bodyid[g] == body and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE
        ]
        if len(spheres) >= 2:
            heel, toe = sorted(spheres, key=lambda g: model.geom_pos[g, 0])[:: len(spheres) - 1]
            color = _side_color(model.body(body).name)
            corners = [(0.0, 0.0, 0.0), tuple(model.geom_pos[heel]), tuple(model.geom_pos[toe])]
            out += [Bone(body, corners[k], corners[(k + 1) % 3], color, 0.015) for k in range(3)]
    return out


def visual_model(gait_model) -> object:
    """A copy of the model with capsules along its bones, a head and bright ambient light, for rendering.

    The simulated model has no visual geometry (only contact spheres); the added geoms collide with
    nothing and are used for rendering only (the copy is never stepped).
    """
    import mujoco
    from matplotlib.colors import to_rgba

    spec = mujoco.MjSpec.from_string(gait_model.mjcf)
    model = gait_model.model
    for bone in bones(model):
        geom = spec.body(model.body(bone.body).name).add_geom()
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.fromto = [*bone.start, *bone.end]
        geom.size = [bone.radius, 0.0, 0.0]
        geom.rgba = to_rgba(bone.color)
        geom.contype = geom.conaffinity = 0
    head = spec.body(model.body(1).name).add_geom()
    head.type = mujoco.mjtGeom.mjGEOM_SPHERE
    head.pos = list(trunk_line()[1])
    head.size = [HEAD_RADIUS, 0.0, 0.0]
    head.rgba = to_rgba(_NEUTRAL)
    head.contype = head.conaffinity = 0
    spec.visual.headlight.ambient = [0.7, 0.7, 0.7]
    spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
    sky = spec.add_texture()
    sky.name, sky.type, sky.builtin = (
        "report_sky",
        mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        mujoco.mjtBuiltin.mjBUILTIN_FLAT,
    )
    sky.rgb1 = sky.rgb2 = [1.0, 1.0, 1.0]
    sky.width = sky.height = 16
    floor = spec.geom("floor")
    if floor is not None:
        floor.rgba = [0.95, 0.93, 0.88, 1.0]
    return spec.compile()


def stick_frames(model, qpos: np.ndarray) -> np.ndarray:
    """Stick-figure images (F, H, W, 3) of :func:`bones` in the sagittal (x–y) plane, seen from the right."""
    import mujoco
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    data = mujoco.MjData(model)
    segments = bones(model)
    frames = np.empty((len(qpos), FRAME_HEIGHT, FRAME_WIDTH, 3), dtype=np.uint8)
    dpi = 80
    fig = Figure(figsize=(FRAME_WIDTH / dpi, FRAME_HEIGHT / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    for i, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        ax.clear()
        ax.axhline(0.0, color="#8c6d46", lw=2)
        for bone in segments:
            rot = data.xmat[bone.body].reshape(3, 3)
            p0 = data.xpos[bone.body] + rot @ np.asarray(bone.start)
            p1 = data.xpos[bone.body] + rot @ np.asarray(bone.end)
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=bone.color, lw=3, solid_capstyle="round")
        half_width = 0.5 * (VIEW_TOP - VIEW_BOTTOM) * FRAME_WIDTH / FRAME_HEIGHT  # equal scale in x and y
        ax.set_xlim(data.xpos[1, 0] - half_width, data.xpos[1, 0] + half_width)
        ax.set_ylim(VIEW_BOTTOM, VIEW_TOP)
        ax.axis("off")
        fig.canvas.draw()
        frames[i] = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
    return frames


def _side_color(body_name: str) -> str:
    if body_name.endswith("_r"):
        return SIDE_COLORS["r"]
    if body_name.endswith("_l"):
        return SIDE_COLORS["l"]
    return _NEUTRAL


def gif_bytes(frames: np.ndarray) -> bytes:
    """A looping GIF of the frames at :data:`GIF_FPS`."""
    from PIL import Image

    images = [
        Image.fromarray(f).quantize(colors=64, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        for f in frames
    ]
    buf = io.BytesIO()
    images[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=int(1000 / GIF_FPS),
        loop=0,
        optimize=False,
    )
    return buf.getvalue()
