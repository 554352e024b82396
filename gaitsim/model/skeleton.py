"""Rigid segments of the MuJoCo model, built from the .osim bodies.

Bodies welded together in the .osim (pelvis + torso with the lumbar joint locked + head; talus + calcaneus
+ toes) become one MuJoCo body each, with their inertias combined exactly, so the model has 7 bodies and
9 DoF. Every .osim body frame is then a fixed (position, planar rotation) in one MuJoCo body frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitsim.model.names import SIDES
from gaitsim.model.tables import osim_body

#: Lumbar extension is locked in the paper's model at the .osim default value.
LUMBAR_COORDINATE = "lumbar_extension"


def rot_z(angle: float) -> np.ndarray:
    """Rotation matrix about +z (the model's only rotation axis)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Placement:
    """Where an .osim body frame sits inside a MuJoCo body: point_in_mj = pos + rot @ point_in_osim."""

    mj_body: str
    pos: np.ndarray
    rot: np.ndarray

    def apply(self, point: np.ndarray) -> np.ndarray:
        """Coordinates in the MuJoCo body frame of a point given in the .osim body frame."""
        return self.pos + self.rot @ np.asarray(point, dtype=float)


def _joint_offset(child: str) -> np.ndarray:
    return np.asarray(osim_body(child)["joint"]["location_in_parent"], dtype=float)


def placements() -> dict[str, Placement]:
    """Placement of every .osim body in the MuJoCo body that carries it."""
    eye = np.eye(3)
    lumbar = next(
        c["default"] for c in osim_body("torso")["joint"]["coordinates"] if c["name"] == LUMBAR_COORDINATE
    )
    torso_rot = rot_z(lumbar)
    torso_pos = _joint_offset("torso")
    out = {
        "pelvis": Placement("pelvis", np.zeros(3), eye),
        "torso": Placement("pelvis", torso_pos, torso_rot),
        "head": Placement("pelvis", torso_pos + torso_rot @ _joint_offset("head"), torso_rot),
    }
    for side in SIDES:
        calcn = _joint_offset(f"calcn_{side}")
        out[f"femur_{side}"] = Placement(f"femur_{side}", np.zeros(3), eye)
        out[f"tibia_{side}"] = Placement(f"tibia_{side}", np.zeros(3), eye)
        out[f"talus_{side}"] = Placement(f"foot_{side}", np.zeros(3), eye)
        out[f"calcn_{side}"] = Placement(f"foot_{side}", calcn, eye)
        out[f"toes_{side}"] = Placement(f"foot_{side}", calcn + _joint_offset(f"toes_{side}"), eye)
    return out


@dataclass(frozen=True)
class Inertial:
    """Mass (kg), centre of mass (m, body frame) and inertia about the COM (kg·m², body frame)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def full_inertia(self) -> tuple[float, float, float, float, float, float]:
        """MuJoCo's ``fullinertia`` order: ixx iyy izz ixy ixz iyz."""
        i = self.inertia
        return (i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])


def _osim_inertia(body: dict) -> np.ndarray:
    xx, yy, zz = body["inertia_diag"]
    xy, xz, yz = body["inertia_offdiag"]
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def fused_inertial(mj_body: str, place: dict[str, Placement]) -> Inertial:
    """Combine the .osim bodies carried by ``mj_body`` (parallel-axis theorem, rotated inertias)."""
    parts = [(name, p) for name, p in place.items() if p.mj_body == mj_body]
    masses, coms, inertias = [], [], []
    for name, p in parts:
        body = osim_body(name)
        masses.append(body["mass"])
        coms.append(p.apply(body["com"]))
        inertias.append(p.rot @ _osim_inertia(body) @ p.rot.T)
    total = float(sum(masses))
    com = sum(m * c for m, c in zip(masses, coms, strict=True)) / total
    inertia = np.zeros((3, 3))
    for m, c, i in zip(masses, coms, inertias, strict=True):
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return Inertial(total, com, inertia)
