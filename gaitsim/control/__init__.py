"""gaitsim.control: the Song & Geyer (2015) reflex controller (2D) and its MuJoCo sensor adapter."""

from gaitsim.control.adapter import SensorAdapter
from gaitsim.control.observation import CONTACT_LOAD, LEG_MUSCLES, Observation, muscle_index
from gaitsim.control.parameters import CONTROL_PARAMS
from gaitsim.control.reflex import NEURAL_DELAYS_S, LegPhase, ReflexController, delay_steps

__all__ = [
    "CONTACT_LOAD",
    "CONTROL_PARAMS",
    "LEG_MUSCLES",
    "NEURAL_DELAYS_S",
    "LegPhase",
    "Observation",
    "ReflexController",
    "SensorAdapter",
    "delay_steps",
    "muscle_index",
]
