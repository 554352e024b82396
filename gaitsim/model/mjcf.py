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
#: 2.5 ms: divides the 0.01 s control interval; at 5 ms the integrator creates energy (docs/model.md)
#: and walks found there are chaotic (a 1e-9 rad change of the initial state decides a fall).
DEFAULT_TIMESTEP = 0.0025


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


def hinge_element(name: str, pos: Sequence[float] = (0.0, 0.0, 0.0), armature: float = 0.0) -> str:
    """A hinge about +z; no MuJoCo limit (joint limits are the limit springs of ``limit_tendon_element``).

    ``armature`` (kg·m²) is added rotor-like inertia: a little on the leg joints keeps the explicit limit
    springs stable at a 5 ms step (docs/model.md).
    """
    return _element(
        "joint", {"name": name, "type": "hinge", "axis": "0 0 1", "pos": pos, "armature": armature}
    )


def slide_element(name: str, axis: str) -> str:
    """A pelvis translation along a world axis."""
    return _element("joint", {"name": name, "type": "slide", "axis": axis})


def site_element(name: str, pos: Sequence[float]) -> str:
    """A muscle path point."""
    return _element("site", {"name": name, "pos": pos, "size": "0.005"})


def contact_sphere_element(name: str, pos: Sequence[float], radius: float) -> str:
    """A foot contact sphere; it touches the floor only through its explicit ``contact_pair_element``."""
    return _element(
        "geom", {"name": name, "type": "sphere", "pos": pos, "size": radius, "contype": 0, "conaffinity": 0}
    )


def floor_element() -> str:
    """Ground plane y = 0 with its normal along +y (plane z-axis rotated onto +y)."""
    return _element(
        "geom",
        {
            "name": "floor",
            "type": "plane",
            "size": "50 50 0.1",
            "quat": "0.7071067811865476 -0.7071067811865476 0 0",
            "contype": 0,
            "conaffinity": 0,
        },
    )


def contact_pair_element(sphere: str, contact: Mapping[str, object]) -> str:
    """Sphere–floor contact; explicit pairs skip broad-phase collision and per-geom parameter mixing."""
    mu = contact["friction"]
    return _element(
        "pair",
        {
            "geom1": sphere,
            "geom2": "floor",
            "condim": 3,
            "friction": (mu, mu, 0.005, 0.0001, 0.0001),
            "solref": contact["solref"],
            "solimp": contact["solimp"],
        },
    )


def body_element(name: str, pos: Sequence[float], children: Sequence[str]) -> str:
    """A MuJoCo body with its joints, inertial, sites, geoms and child bodies."""
    return _element("body", {"name": name, "pos": pos}, children)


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


def force_actuator_element(spec: ActuatorSpec) -> str:
    """A plain tendon-force actuator for the compliant-tendon muscles (gaitsim.model.compliant).

    ``ctrl`` is the tendon tension in N (>= 0); gain -1 makes ``actuator_force = -ctrl``, the same sign as
    MuJoCo's muscles (pulling shortens the tendon), so every reader of ``actuator_force`` sees tendon force.
    """
    return _element(
        "general",
        {"name": spec.name, "tendon": spec.name, "gainprm": -1, "ctrllimited": "false"},
    )


#: Muscle models the builder knows: MuJoCo's rigid-tendon muscle, or a force actuator driven by
#: gaitsim.model.compliant (compliant tendon, integrated outside MuJoCo at the physics step).
MUSCLE_MODELS = ("rigid", "compliant")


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


def wrap_cylinder_element(name: str, pos: Sequence[float], radius: float) -> str:
    """A wrapping cylinder (axis z, the joint axes' direction) that only tendons see: no contact, no mass."""
    return _element(
        "geom",
        {
            "name": name,
            "type": "cylinder",
            "pos": pos,
            "size": (radius, 0.02),
            "contype": 0,
            "conaffinity": 0,
            "mass": 0,
            "group": 3,
        },
    )


def _path_for_side(points: Sequence[Mapping], side: str) -> list[dict]:
    """A right-leg path table turned into one side's elements (left: mirrored about z = 0)."""
    out = []
    for p in points:
        entry = dict(p)
        entry["body"] = p["body"].replace("_r", f"_{side}")
        if side != "r":
            entry["pos"] = mirrored(p["pos"])
            if "side" in p:
                entry["side"] = mirrored(p["side"])
        out.append(entry)
    return out


@dataclass
class _PathParts:
    """Per MuJoCo body, the elements it carries; per muscle, the tendon's children in path order."""

    body_elements: dict[str, list[str]]
    tendon_children: dict[str, list[str]]


def _path_parts(paths: Mapping[str, Sequence[Mapping]]) -> _PathParts:
    bodies: dict[str, list[str]] = {"pelvis": []}
    bodies.update({f"{seg}_{s}": [] for s in SIDES for seg in ("femur", "tibia", "foot")})
    children: dict[str, list[str]] = {}
    for side in SIDES:
        for base, points in paths.items():
            muscle = f"{base}_{side}"
            refs = []
            for k, p in enumerate(_path_for_side(points, side), start=1):
                if "wrap" in p:
                    geom, side_site = f"{muscle}_wrap{k}", f"{muscle}_side{k}"
                    bodies[p["body"]] += [
                        wrap_cylinder_element(geom, p["pos"], p["radius"]),
                        site_element(side_site, p["side"]),
                    ]
                    refs.append(_element("geom", {"geom": geom, "sidesite": side_site}))
                else:
                    site = f"{muscle}_p{k}"
                    bodies[p["body"]].append(site_element(site, p["pos"]))
                    refs.append(_element("site", {"site": site}))
            children[muscle] = refs
    return _PathParts(bodies, children)


def _leg_bodies(side: str, place: Mapping[str, Placement], fitted: Mapping, parts: _PathParts) -> str:
    knee = fitted["knee"]
    armature = fitted["joint_armature_kgm2"]
    pivot = np.array([*knee["pivot_in_femur"], 0.0])
    offset = np.array([*knee["tibia_origin_from_pivot"], 0.0])
    spheres = [
        contact_sphere_element(s["name"], place[s["body"]].apply(s["location"]), s["radius"])
        for s in osim_tables()["contact"]["spheres"]
        if s["body"].endswith(f"_{side}")
    ]
    own = parts.body_elements
    foot = body_element(
        f"foot_{side}",
        osim_body(f"talus_{side}")["joint"]["location_in_parent"],
        [
            hinge_element(f"ankle_angle_{side}", armature=armature),
            inertial_element(fused_inertial(f"foot_{side}", place)),
            *own[f"foot_{side}"],
            *spheres,
        ],
    )
    tibia = body_element(
        f"tibia_{side}",
        pivot + offset,
        [
            hinge_element(f"knee_angle_{side}", -offset, armature),
            inertial_element(fused_inertial(f"tibia_{side}", place)),
            *own[f"tibia_{side}"],
            foot,
        ],
    )
    return body_element(
        f"femur_{side}",
        osim_body(f"femur_{side}")["joint"]["location_in_parent"],
        [
            hinge_element(f"hip_flexion_{side}", armature=armature),
            inertial_element(fused_inertial(f"femur_{side}", place)),
            *own[f"femur_{side}"],
            tibia,
        ],
    )


def mirrored(pos: Sequence[float]) -> list[float]:
    """The left-leg counterpart of a right-leg point (the model is symmetric about z = 0)."""
    return [pos[0], pos[1], -pos[2]]


def build_mjcf(
    actuators: Sequence[ActuatorSpec],
    *,
    timestep: float,
    fitted: Mapping | None = None,
    muscle_model: str = "rigid",
) -> str:
    """The complete MJCF document; ``actuators`` in actuator order; ``fitted`` overrides the shipped table.

    ``muscle_model`` (one of :data:`MUSCLE_MODELS`) only changes the actuator elements.
    """
    if muscle_model not in MUSCLE_MODELS:
        raise ValueError(f"muscle_model must be one of {MUSCLE_MODELS}, got {muscle_model!r}")
    actuator = muscle_actuator_element if muscle_model == "rigid" else force_actuator_element
    fitted = fitted_tables() if fitted is None else fitted
    place = placements()
    parts = _path_parts(fitted["muscle_paths"])
    pelvis = body_element(
        "pelvis",
        (0.0, 0.0, 0.0),
        [
            slide_element("pelvis_tx", "1 0 0"),
            slide_element("pelvis_ty", "0 1 0"),
            hinge_element("pelvis_tilt"),
            inertial_element(fused_inertial("pelvis", place)),
            *parts.body_elements["pelvis"],
            *[_leg_bodies(s, place, fitted, parts) for s in SIDES],
        ],
    )
    limits = [
        limit_tendon_element(f"limit_{lim['joint']}", lim["joint"], lim["stiffness"], lim["deadband"])
        for lim in fitted["joint_limits"]
    ]
    tendons = [_element("spatial", {"name": a.name}, parts.tendon_children[a.name]) for a in actuators]
    option = _element(
        "option",
        {
            "timestep": timestep,
            "gravity": osim_tables()["gravity"],
            "integrator": "implicitfast",
            "cone": "pyramidal",
        },
    )
    sections = [
        _element("compiler", {"angle": "radian", "autolimits": "true"}),
        option,
        _section("worldbody", [floor_element(), pelvis]),
        _section(
            "contact",
            [
                contact_pair_element(sph["name"], fitted["contact"])
                for sph in osim_tables()["contact"]["spheres"]
            ],
        ),
        _section("tendon", tendons + limits),
        _section("actuator", [actuator(a) for a in actuators]),
        _section("sensor", [grf_sensor_element(s) for s in SIDES]),
    ]
    return '<mujoco model="gait9dof18musc">\n' + "\n".join(sections) + "\n</mujoco>\n"
