"""Generate the MJCF text of the model from its tables, one builder function per element kind.

Frame as in OpenSim: x forward, y up, z to the right; gravity along -y; all motion in the x-y plane.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from gaitsim.model.names import SIDES
from gaitsim.model.skeleton import Inertial, Placement, fused_inertial, placements
from gaitsim.model.tables import fitted_tables, osim_body, osim_tables

#: Default integration step (s); see docs/model.md for the stability/speed measurements behind it.
DEFAULT_TIMESTEP = 0.004


def _fmt(values: float | Sequence[float]) -> str:
    if np.ndim(values) == 0:
        return f"{float(values):.10g}"
    return " ".join(f"{float(v):.10g}" for v in values)


def _element(tag: str, attrs: Mapping[str, object], children: Sequence[str] = ()) -> str:
    text = " ".join(f"{k}={quoteattr(_fmt(v) if not isinstance(v, str) else v)}" for k, v in attrs.items())
    if not children:
        return f"<{tag} {text}/>"
    inner = "\n".join(children)
    return f"<{tag} {text}>\n{inner}\n</{tag}>"


def _section(tag: str, children: Sequence[str]) -> str:
    return f"<{tag}>\n" + "\n".join(children) + f"\n</{tag}>"


@dataclass(frozen=True)
class ActuatorSpec:
    """What the actuator builder needs for one muscle (forces in N, lengths in m)."""

    name: str
    force: float
    lslack: float
    lopt: float
    shape: Mapping[str, float]
    vmax: float
    tau_act: float
    tau_deact: float


def inertial_element(inertial: Inertial) -> str:
    """``<inertial>`` with the full inertia tensor of a fused body."""
    return _element(
        "inertial", {"pos": inertial.com, "mass": inertial.mass, "fullinertia": inertial.full_inertia()}
    )


def hinge_element(name: str, pos: Sequence[float] = (0.0, 0.0, 0.0)) -> str:
    """A hinge about +z; no MuJoCo limit (joint limits are the limit springs of ``limit_tendon_element``)."""
    return _element("joint", {"name": name, "type": "hinge", "axis": "0 0 1", "pos": pos})


def slide_element(name: str, axis: str) -> str:
    """A pelvis translation along a world axis."""
    return _element("joint", {"name": name, "type": "slide", "axis": axis})


def site_element(name: str, pos: Sequence[float]) -> str:
    """A muscle path point."""
    return _element("site", {"name": name, "pos": pos, "size": "0.005"})


def contact_sphere_element(name: str, pos: Sequence[float], radius: float) -> str:
    """A foot contact sphere: collides with the floor only (contype 1, conaffinity 0)."""
    return _element(
        "geom", {"name": name, "type": "sphere", "pos": pos, "size": radius, "contype": 1, "conaffinity": 0}
    )


def floor_element(contact: Mapping[str, object]) -> str:
    """Ground plane y = 0 with its normal along +y (plane z-axis rotated onto +y)."""
    return _element(
        "geom",
        {
            "name": "floor",
            "type": "plane",
            "size": "50 50 0.1",
            "quat": "0.7071067811865476 -0.7071067811865476 0 0",
            "contype": 0,
            "conaffinity": 1,
            "friction": f"{contact['friction']} 0.005 0.0001",
            "solref": contact["solref"],
            "solimp": contact["solimp"],
        },
    )


def body_element(name: str, pos: Sequence[float], children: Sequence[str]) -> str:
    """A MuJoCo body with its joints, inertial, sites, geoms and child bodies."""
    return _element("body", {"name": name, "pos": pos}, children)


def tendon_element(muscle: str, sites: Sequence[str]) -> str:
    """A spatial tendon (the muscle's path) through its sites in order."""
    return _element("spatial", {"name": muscle}, [_element("site", {"site": s}) for s in sites])


def limit_tendon_element(name: str, joint: str, stiffness: float, deadband: Sequence[float]) -> str:
    """A joint-limit spring: fixed tendon on one joint, no force inside ``deadband`` (rad), linear outside."""
    return _element(
        "fixed",
        {"name": name, "stiffness": stiffness, "springlength": deadband},
        [_element("joint", {"joint": joint, "coef": 1})],
    )


def muscle_actuator_element(spec: ActuatorSpec) -> str:
    """MuJoCo's native muscle with separate active (gainprm) and passive (biasprm) shape numbers.

    lengthrange = (lslack, lslack + lopt) with operating range (0, 1) makes MuJoCo's normalized length
    exactly (L_MTU - L_slack) / L_opt and its length unit L0 = L_opt, so vmax is in L_opt/s.
    """
    sh = spec.shape
    gain = (0, 1, spec.force, 1, sh["lmin"], sh["lmax"], spec.vmax, sh["fpmax"], sh["fvmax"])
    bias = (0, 1, spec.force, 1, sh["lmin"], sh["passive_lmax"], spec.vmax, sh["fpmax"], sh["fvmax"])
    return _element(
        "general",
        {
            "name": spec.name,
            "tendon": spec.name,
            "dyntype": "muscle",
            "gaintype": "muscle",
            "biastype": "muscle",
            "dynprm": (spec.tau_act, spec.tau_deact, 0),
            "gainprm": gain,
            "biasprm": bias,
            "lengthrange": (spec.lslack, spec.lslack + spec.lopt),
            "ctrllimited": "true",
            "ctrlrange": "0 1",
        },
    )


def grf_sensor_element(side: str) -> str:
    """Net contact force on one foot (all its spheres against the floor), computed in C."""
    return _element(
        "contact",
        {
            "name": f"grf_{side}",
            "body1": f"foot_{side}",
            "geom2": "floor",
            "data": "force",
            "reduce": "netforce",
        },
    )


def _leg_bodies(side: str, place: Mapping[str, Placement], sites: Mapping[str, list[str]]) -> str:
    fitted = fitted_tables()
    knee = fitted["knee"]
    pivot = np.array([*knee["pivot_in_femur"], 0.0])
    offset = np.array([*knee["tibia_origin_from_pivot"], 0.0])
    contact = osim_tables()["contact"]
    spheres = [
        contact_sphere_element(s["name"], place[s["body"]].apply(s["location"]), s["radius"])
        for s in contact["spheres"]
        if s["body"].endswith(f"_{side}")
    ]
    foot = body_element(
        f"foot_{side}",
        osim_body(f"talus_{side}")["joint"]["location_in_parent"],
        [
            hinge_element(f"ankle_angle_{side}"),
            inertial_element(fused_inertial(f"foot_{side}", place)),
            *sites[f"foot_{side}"],
            *spheres,
        ],
    )
    tibia = body_element(
        f"tibia_{side}",
        pivot + offset,
        [
            hinge_element(f"knee_angle_{side}", -offset),
            inertial_element(fused_inertial(f"tibia_{side}", place)),
            *sites[f"tibia_{side}"],
            foot,
        ],
    )
    return body_element(
        f"femur_{side}",
        osim_body(f"femur_{side}")["joint"]["location_in_parent"],
        [
            hinge_element(f"hip_flexion_{side}"),
            inertial_element(fused_inertial(f"femur_{side}", place)),
            *sites[f"femur_{side}"],
            tibia,
        ],
    )


def mirrored(pos: Sequence[float]) -> list[float]:
    """The left-leg counterpart of a right-leg point (the model is symmetric about z = 0)."""
    return [pos[0], pos[1], -pos[2]]


def muscle_sites(side: str) -> dict[str, list[tuple[str, list[float]]]]:
    """Per muscle of one side: (MuJoCo body, position) of each path site, from the fitted tables."""
    out = {}
    for muscle, points in fitted_tables()["muscle_paths"].items():
        out[f"{muscle}_{side}"] = [
            (p["body"].replace("_r", f"_{side}"), p["pos"] if side == "r" else mirrored(p["pos"]))
            for p in points
        ]
    return out


def build_mjcf(actuators: Sequence[ActuatorSpec], *, timestep: float) -> str:
    """The complete MJCF document; ``actuators`` in actuator order."""
    place = placements()
    fitted = fitted_tables()
    site_elems: dict[str, list[str]] = {
        b: [] for b in ("pelvis",) + tuple(f"{seg}_{s}" for s in SIDES for seg in ("femur", "tibia", "foot"))
    }
    tendon_sites: dict[str, list[str]] = {}
    for side in SIDES:
        for muscle, points in muscle_sites(side).items():
            names = []
            for k, (body, pos) in enumerate(points):
                site = f"{muscle}_p{k + 1}"
                site_elems[body].append(site_element(site, pos))
                names.append(site)
            tendon_sites[muscle] = names
    pelvis = body_element(
        "pelvis",
        (0.0, 0.0, 0.0),
        [
            slide_element("pelvis_tx", "1 0 0"),
            slide_element("pelvis_ty", "0 1 0"),
            hinge_element("pelvis_tilt"),
            inertial_element(fused_inertial("pelvis", place)),
            *site_elems["pelvis"],
            *[_leg_bodies(s, place, site_elems) for s in SIDES],
        ],
    )
    limits = [
        limit_tendon_element(f"limit_{lim['joint']}", lim["joint"], lim["stiffness"], lim["deadband"])
        for lim in fitted["joint_limits"]
    ]
    tendons = [tendon_element(a.name, tendon_sites[a.name]) for a in actuators] + limits
    gravity = osim_tables()["gravity"]
    option = _element(
        "option",
        {"timestep": timestep, "gravity": gravity, "integrator": "implicitfast", "cone": "pyramidal"},
        [_element("flag", {"energy": "enable"})],
    )
    parts = [
        _element("compiler", {"angle": "radian", "autolimits": "true"}),
        option,
        _element("size", {"memory": "1M"}),
        _section("worldbody", [floor_element(fitted["contact"]), pelvis]),
        _section("tendon", tendons),
        _section("actuator", [muscle_actuator_element(a) for a in actuators]),
        _section("sensor", [grf_sensor_element(s) for s in SIDES]),
    ]
    return '<mujoco model="gait9dof18musc">\n' + "\n".join(parts) + "\n</mujoco>\n"
