"""The paper's 2D 9-DoF, 18-muscle gait9dof18musc model, built as a MuJoCo model from shipped tables.

Public API: :func:`build_model` -> :class:`GaitModel`; :class:`MuscleSpec`; :data:`MUSCLE_NAMES` (actuator
order); :data:`COORDINATES` (MuJoCo joint names = OpenSim coordinate names); :func:`parse_weakness`.
"""

from gaitsim.model.gaitmodel import GaitModel, MuscleSpec, build_model
from gaitsim.model.names import COORDINATES, MUSCLE_NAMES
from gaitsim.model.weakness import parse_weakness

__all__ = ["COORDINATES", "MUSCLE_NAMES", "GaitModel", "MuscleSpec", "build_model", "parse_weakness"]
