"""``build_model``: the compiled MuJoCo model of gait9dof18musc and what the rest of gaitsim reads from it."""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitsim.errors import ConfigError
from gaitsim.model.mjcf import DEFAULT_TIMESTEP, MUSCLE_MODELS, ActuatorSpec, build_mjcf
from gaitsim.model.names import COORDINATES, MUSCLE_NAMES, SIDES
from gaitsim.model.tables import fitted_tables, osim_muscle
from gaitsim.model.weakness import resolve_weakness


@dataclass(frozen=True)
class MuscleSpec:
    """One muscle's parameters as built (SI units).

    ``fmax`` is the maximum isometric fibre force after weakness, ``fmax_nominal`` the .osim value; ``lopt``
    optimal fibre length, ``lslack`` tendon slack length (m); ``vmax`` maximum contraction velocity
    (L_opt/s, .osim); ``pennation`` pennation angle at optimal fibre length (rad). MuJoCo's actuator force
    is along the tendon, ``fmax * cos(pennation) * a * FL * FV + passive``.
    """

    name: str
    fmax: float
    fmax_nominal: float
    lopt: float
    lslack: float
    vmax: float
    pennation: float


def muscle_specs(weakness: Mapping[str, float] | None = None) -> tuple[MuscleSpec, ...]:
    """Muscle parameters from the .osim tables in actuator order, with weakness applied."""
    factors = resolve_weakness(weakness)
    specs = []
    for name in MUSCLE_NAMES:
        m = osim_muscle(name)
        specs.append(
            MuscleSpec(
                name=name,
                fmax=m["max_isometric_force"] * factors[name],
                fmax_nominal=m["max_isometric_force"],
                lopt=m["optimal_fiber_length"],
                lslack=m["tendon_slack_length"],
                vmax=m["max_contraction_velocity"],
                pennation=m["pennation_angle_at_optimal"],
            )
        )
    return tuple(specs)


def _actuator_spec(spec: MuscleSpec, fitted: Mapping | None = None) -> ActuatorSpec:
    m = osim_muscle(spec.name)
    shapes = (fitted_tables() if fitted is None else fitted)["muscle_shapes"]
    shape = shapes[spec.name.removesuffix("_r").removesuffix("_l")]
    return ActuatorSpec(
        name=spec.name,
        force=spec.fmax * math.cos(spec.pennation),
        lslack=spec.lslack,
        lopt=spec.lopt,
        shape=shape,
        vmax=spec.vmax * shape["vmax_scale"],
        tau_act=m["activation_time_constant"],
        tau_deact=m["deactivation_time_constant"],
    )


@dataclass(frozen=True, eq=False)
class GaitModel:
    """A compiled model plus the indices and constants gaitsim reads every step.

    ``model`` is the ``mujoco.MjModel`` (x forward, y up, gravity -y); ``muscles`` the muscle parameters in
    actuator order; ``body_mass`` kg, ``body_weight`` N; ``qpos_adr``/``qvel_adr`` map coordinate names to
    indices into ``data.qpos``/``data.qvel`` (OpenSim values and signs). ``muscle_model`` is ``"rigid"``
    (MuJoCo's muscles) or ``"compliant"`` (force actuators whose ``ctrl`` is the tendon force computed by
    :class:`gaitsim.model.compliant.CompliantMuscles` every physics step).
    """

    model: mujoco.MjModel
    muscles: tuple[MuscleSpec, ...]
    body_mass: float
    body_weight: float
    qpos_adr: dict[str, int]
    qvel_adr: dict[str, int]
    mjcf: str
    _grf_adr: np.ndarray
    _sphere_geoms: np.ndarray
    _sphere_radii: np.ndarray
    muscle_model: str = "rigid"

    def foot_grf(self, data: mujoco.MjData) -> np.ndarray:
        """Force (N) of the ground on each foot, shape (2, 2): rows (right, left), cols (fore-aft +x, up +y).

        Read from the per-foot contact sensors (net force in the world frame, which MuJoCo reports as the
        force the foot exerts on the floor, hence the sign); valid after mj_step/mj_forward.
        """
        return -data.sensordata[self._grf_adr]

    def foot_lowest_point(self, data: mujoco.MjData) -> float:
        """Height (m) above the ground of the lowest contact-sphere point; valid after mj_kinematics."""
        return float(np.min(data.geom_xpos[self._sphere_geoms, 1] - self._sphere_radii))


@functools.lru_cache(maxsize=64)
def _compiled(mjcf: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(mjcf)


def build_model(
    weakness: Mapping[str, float] | None = None,
    *,
    timestep: float | None = None,
    muscle_model: str = "rigid",
) -> GaitModel:
    """Build and compile the 9-DoF, 18-muscle model.

    ``weakness`` maps muscle names (``"soleus_r"``) or paper abbreviations (``"SOL"``, both legs) to factors
    in (0, 1] on maximum isometric force. ``timestep`` in s (default :data:`DEFAULT_TIMESTEP`).
    ``muscle_model`` ``"rigid"`` (default) or ``"compliant"`` (docs/model.md, Compliant tendons). Raises
    :class:`ConfigError` for bad weakness, timestep or muscle model. Each call returns a fresh ``MjModel``.
    """
    dt = DEFAULT_TIMESTEP if timestep is None else float(timestep)
    if not 0.0 < dt <= 0.02 or not math.isfinite(dt):
        raise ConfigError(f"timestep must be in (0, 0.02] s, got {timestep!r}")
    if muscle_model not in MUSCLE_MODELS:
        raise ConfigError(f"muscle model must be one of {', '.join(MUSCLE_MODELS)}, got {muscle_model!r}")
    return assemble(muscle_specs(weakness), timestep=dt, muscle_model=muscle_model)


def assemble(
    muscles: tuple[MuscleSpec, ...],
    *,
    timestep: float,
    fitted: Mapping | None = None,
    muscle_model: str = "rigid",
) -> GaitModel:
    """Compile the model for given muscles; ``fitted`` overrides the shipped fitted table (fitting tools)."""
    actuators = [_actuator_spec(s, fitted) for s in muscles]
    mjcf = build_mjcf(actuators, timestep=timestep, fitted=fitted, muscle_model=muscle_model)
    model = copy.copy(_compiled(mjcf))
    body_mass = float(sum(model.body_mass))
    gravity = float(np.linalg.norm(model.opt.gravity))
    qpos_adr = {c: int(model.jnt_qposadr[model.joint(c).id]) for c in COORDINATES}
    qvel_adr = {c: int(model.jnt_dofadr[model.joint(c).id]) for c in COORDINATES}
    grf_adr = np.array(
        [[model.sensor_adr[model.sensor(f"grf_{s}").id] + k for k in (0, 1)] for s in SIDES], dtype=int
    )
    spheres = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE]
    return GaitModel(
        model=model,
        muscles=muscles,
        body_mass=body_mass,
        body_weight=body_mass * gravity,
        qpos_adr=qpos_adr,
        qvel_adr=qvel_adr,
        mjcf=mjcf,
        _grf_adr=grf_adr,
        _sphere_geoms=np.array(spheres, dtype=int),
        _sphere_radii=model.geom_size[spheres, 0].copy(),
        muscle_model=muscle_model,
    )
