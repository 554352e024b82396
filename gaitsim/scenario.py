"""A run described as plain data: model + controller + task + reward + optimizer (SCONE's scenario).

One TOML file describes a run; CLI flags override fields; the TOML text is stored in every results
file so any result can be re-run. Unknown keys are rejected (a typo must not silently fall back to a
default). Each field carries its unit in the comment beside it.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from gaitsim.contact import CONTACT_LOAD
from gaitsim.errors import ConfigError


@dataclass(frozen=True)
class ModelConfig:
    """Which model variant to build."""

    #: muscle name (e.g. "soleus_r") or paper abbreviation (e.g. "SOL", both legs) -> factor on Fmax, (0, 1]
    weakness: dict[str, float] = field(default_factory=dict)
    #: physics timestep (s); 0 means the model's default
    timestep: float = 0.0
    #: muscle model: "rigid" = MuJoCo's muscle, rigid tendon (the paper's); "compliant" = OpenSim's
    #: Thelen2003Muscle with its elastic tendon, one fibre-length state per muscle (docs/model.md)
    muscle: str = "rigid"


@dataclass(frozen=True)
class ControllerConfig:
    """Reflex-controller options (the gains themselves are searched, not configured)."""

    #: neural transmission delays (hip 5 ms, knee 10 ms, ankle 20 ms, Song & Geyer 2015)
    delays: bool = False
    #: stance pre-stimulation of VAS, SOL and GAS, three more searched parameters (docs/controller.md)
    stance_bias: bool = False
    #: one more searched parameter, TA_5_ST: the fraction of TA's ankle servo acting in stance
    ta_stance: bool = False
    #: one more searched parameter, TA_10_OFF: TA's servo target moved toward plantarflexion in late swing
    ta_late_swing: bool = False
    #: one more searched parameter, GAS_0_PS: GAS excitation added in swing initiation (the push-off)
    gas_preswing: bool = False
    #: three more searched parameters, LS_ANGLE, SOL_0_LS, GAS_0_LS: SOL and GAS excitation added in late
    #: single stance (the stance leg behind the vertical by LS_ANGLE), SCONE's LateStance push-off phase
    late_stance: bool = False
    #: one more searched parameter, TRUNK_LIM: the stance trunk servo's pitch error clipped to +-TRUNK_LIM
    trunk_limit: bool = False
    #: two more searched parameters, GLU_1_FG and HAM_2_FG: stance force feedback of glut_max and the
    #: hamstrings (Song & Geyer 2015's M1/M2 hip-extensor pathways, which osim-rl's 2D law leaves out)
    stance_extensors: bool = False
    #: two more searched parameters, RF_SW_PG and RF_SW_ANGLE: RF excitation in swing on knee flexion beyond
    #: an angle (a swing-knee check through the biarticular knee extensor; docs/controller.md)
    swing_rf: bool = False
    #: one more searched parameter, HAM_9_HOLD: the hamstrings' swing-leg brake scaled by it once the leg
    #: retracts (the hold phase), so the late-swing knee is not held flexed by the brake (docs/controller.md)
    ham_hold: bool = False
    #: one more searched parameter, HIP_6_SHARE: the swing leg's placement servo acts on that share of the
    #: hip-angle error and the rest of the paper's leg-angle error, so the thigh does not overshoot while
    #: the knee is still flexed (docs/controller.md)
    swing_hip: bool = False


@dataclass(frozen=True)
class TaskConfig:
    """What one episode is."""

    duration: float = 20.0  #: simulated horizon (s)
    target_speed: float = 0.0  #: target forward speed (m/s); 0 = free speed (no J_vel term)
    fall_height: float = 0.6  #: the episode ends when the pelvis drops below this height (m)
    control_dt: float = 0.01  #: controller and reward interval (s), as in the paper

    @property
    def free_speed(self) -> bool:
        return is_free_speed(self.target_speed)


def is_free_speed(target_speed: float) -> bool:
    """Whether a target speed (m/s) means free speed: gaitsim's one encoding of it is 0."""
    return target_speed <= 0.0


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the paper's Eq. (1) and the footstep rule."""

    alive: float = 0.01  #: reward per control step survived
    w_steps: float = 10.0  #: weight of r_steps (s of footstep duration)
    w_vel: float = 60.0  #: weight of J_vel (m); ignored at free speed
    w_pel: float = 20.0  #: weight of J_pel (rad^2 s)
    w_mul: float = 1.0  #: weight of J_mul (s, sum of squared excitations)
    #: a foot is in contact when its vertical GRF exceeds this (body weights; gaitsim.contact)
    contact_threshold: float = CONTACT_LOAD
    #: a new contact ends a footstep only if the step is at least this long (m): landing foot ahead of
    #: the other foot; 0 = every new contact is a footstep (the paper's rule taken literally)
    min_step_length: float = 0.0
    #: a new contact counts only if made by the other foot than the last counted one
    alternate_feet: bool = False
    #: r_steps of one footstep is its duration capped at this (s); 0 = no cap (the paper literally)
    max_step_time: float = 0.0
    #: at the end of an episode, charge the costs (J_vel, J_pel, J_mul) of the footstep still open
    charge_open_footstep: bool = False


OBJECTIVE_KINDS = ("paper", "measures")
#: how the final selection ranks members that fall equally often (``optimizer.selection_rank``)
SELECTION_RANKS = ("reward", "human_likeness")


@dataclass(frozen=True)
class ObjectiveConfig:
    """Which objective scores a walk; the weights of the measure-based one (docs/optimizer.md).

    ``kind = "paper"``: the paper's Eq. (1) with the [reward] section. ``kind = "measures"``: a cost made of
    named gait measures (SCONE's GaitMeasure + EffortMeasure + DofLimitMeasure + ReactionForceMeasure; Ong
    et al. 2019), each logged; fitness = -cost.
    """

    kind: str = "paper"  #: "paper" or "measures"
    w_fall: float = 1000.0  #: cost of losing the whole horizon to a fall (per fraction of it lost)
    #: m/s; at free speed, footsteps slower than this are charged (SCONE's min_velocity)
    min_speed: float = 1.0
    speed_tolerance: float = 0.05  #: m/s; at a target speed, footstep speeds within +-this are free
    w_speed: float = 500.0  #: per unit of the (bounded) footstep-speed error, time-weighted mean
    speed_scale: float = 0.5  #: m/s of footstep-speed error at which the speed measure saturates
    w_effort: float = 10.0  #: per J/(kg m): muscle metabolic cost of transport (Umberger 2003/2010)
    knee_limit: float = 0.0  #: deg of knee flexion below which a knee counts as hyperextended
    w_knee: float = 0.1  #: per deg^2 of hyperextension beyond knee_limit, time mean over both knees
    grf_limit: float = 1.5  #: body weights of vertical GRF per foot above which it is charged
    w_grf: float = 10.0  #: per BW^2 of vertical GRF above grf_limit, time mean over both feet
    heel_limit: float = -5.0  #: deg ankle dorsiflexion at foot strike below which a landing is toe-first
    w_heel: float = 0.0  #: per deg^2 of plantarflexion beyond heel_limit at a foot strike, mean per strike
    w_pelvis: float = 0.0  #: per rad^2 of pelvis tilt away from pelvis_target, time mean (trunk posture)
    #: deg, the trunk/pelvis forward pitch (model frame, = −OpenSim pelvis_tilt) the pelvis term measures
    #: from: 0 = level; adults' clinical 11.6° anterior tilt (Schwartz 2008) is 8.4° in this frame
    #: (gaitsim.pelvis_frame), the one-body pelvis/trunk's posture in which the hip angles read as adults'
    pelvis_target: float = 0.0
    #: steps/min: footsteps (strike to strike, either foot) outside this window are charged
    cadence_min: float = 100.0
    cadence_max: float = 125.0
    w_cadence: float = 0.0  #: per unit of the (bounded) footstep-cadence error, time-weighted mean
    #: deg hip flexion relative to the pelvis (+ flexion): the window a hip may move in without cost
    hip_min: float = -20.0
    hip_max: float = 35.0
    w_hip: float = 0.0  #: per deg^2 of hip flexion outside [hip_min, hip_max], time mean over both hips
    knee_max: float = 75.0  #: deg knee flexion above which a knee is charged (a swing knee folded too far)
    w_knee_flexion: float = 0.0  #: per deg^2 of knee flexion beyond knee_max, time mean over both knees
    ankle_max: float = 15.0  #: deg ankle dorsiflexion above which an ankle is charged (SCONE's DofLimit)
    w_ankle: float = 0.0  #: per deg^2 of dorsiflexion beyond ankle_max, time mean over both ankles
    toeoff_limit: float = -5.0  #: deg ankle dorsiflexion at toe-off above which a foot left without push-off
    w_toeoff: float = 0.0  #: per deg^2 of dorsiflexion beyond toeoff_limit at a toe-off, mean per toe-off
    #: BW: a stance whose late-stance (second half) vertical GRF peak stays below this has not pushed off
    pushoff_grf: float = 1.05
    w_pushoff: float = 0.0  #: per BW^2 of late-stance vGRF peak short of pushoff_grf, mean per stance
    #: deg knee flexion: a stance knee that never straightens below this is a crouch (adults: ~5 deg)
    crouch_limit: float = 15.0
    w_crouch: float = 0.0  #: per deg^2 of the stance's least knee flexion above crouch_limit, mean per stance
    #: deg knee flexion at foot strike above which a foot lands on a bent knee (adults: ~5 deg)
    landing_knee_max: float = 10.0
    #: deg ankle dorsiflexion at foot strike above which a foot lands dorsiflexed (adults: ~0 deg)
    landing_ankle_max: float = 5.0
    #: per deg^2 of knee flexion beyond landing_knee_max plus dorsiflexion beyond landing_ankle_max at a foot
    #: strike, mean per strike (a walk that lands crouched stays crouched through loading response)
    w_landing: float = 0.0
    w_scuff: float = 0.0  #: per tap per second: a foot loaded shorter than a stance (a scuff), time mean


@dataclass(frozen=True)
class OptimizerConfig:
    """CMA-ES settings."""

    popsize: int = 16
    generations: int = 1000
    seed: int = 1  #: seeds the random start and CMA-ES's sampling
    #: initial step size as a fraction of each parameter's bound range
    sigma0: float = 0.3
    #: the random start is drawn uniformly from this central fraction of each parameter's bound range
    start_spread: float = 1.0
    #: "random" = uniform random start within bounds (the paper: no prior); "nominal" = nominal reflex gains
    #: and osim-rl's walking initial state (the field's start); or a path to a solution file
    start: str = "random"
    #: evaluations per candidate, each from an initial state perturbed by `perturbation` (fraction of range);
    #: the candidate's fitness is the mean. 1 = a single unperturbed evaluation, as in the paper
    evaluations: int = 1
    perturbation: float = 0.02
    #: relative SD of multiplicative excitation noise in the perturbed evaluations (0 = none)
    excitation_noise: float = 0.0
    #: N; each perturbed evaluation gets one pelvis push of this size (random sign and time); 0 = none
    push_force: float = 0.0
    #: s; > 0 starts a horizon curriculum: evaluations walk this long at first, and the horizon doubles
    #: (up to task.duration) each time a generation's best walks all of it; 0 = always task.duration
    start_horizon: float = 0.0
    #: stop early after this many generations without a new best reward (0 = run all generations)
    patience: int = 0
    #: > 0: after the last generation, the best candidates of the last `selection_pool` generations, the
    #: best ever and CMA-ES's distribution mean each walk this many fresh trials (the first unperturbed,
    #: the others disturbed as the perturbed evaluations are) and the one that falls least (then: the
    #: highest mean reward) is the result. The best single sample of a noisy fitness is its luckiest, not
    #: its most robust (the winner's curse; pycma names the mean its best estimate). 0 = the best sample
    selection_trials: int = 0
    selection_pool: int = 8
    #: > 0: the selection's trials also push each member at this many phases of its own undisturbed stride,
    #: halfway between ``gaitsim robustness``'s phases, each both ways, ``push_force`` N for 0.1 s, nothing
    #: else disturbed: the push test in miniature (session 28: on W28c's SOL 0.8 pool it selects the member
    #: surviving 38 of the test's 40 pushes; at fixed times it had kept a 36-of-40 one); 0 = none
    selection_push_phases: int = 0
    #: among the members that fall least: "reward" = the highest mean reward over the trials (session 14's
    #: rule); "human_likeness" = the fewest of the human-likeness rules missed by the member's unperturbed
    #: replay (gaitsim candidates' measure), then the highest mean reward. Run W10 (session 18): the highest
    #: reward among 0-of-8 fallers missed 13 rules and survived 29 of 40 pushes; generation 12's best, 0 of
    #: 8 too, missed 8 and survived 39 of 40
    selection_rank: str = "reward"
    #: narrower search bounds: parameter name -> normalized lower / upper bound (controller parameters of
    #: docs/controller.md or initial-state values), inside the table's own bounds; {} = the table's
    lower: dict[str, float] = field(default_factory=dict)
    upper: dict[str, float] = field(default_factory=dict)
    #: upper bounds *above* the table's own (osim-rl's 0-3 ranges), for the parameters a family of walks
    #: piles up on (session 27: ``alpha_delta`` on its 3, where 3.5 by hand walks 0.08 m/s faster); a walk
    #: found with them is outside the table's range, so a continuation from it must carry them too; {} = none
    wider_upper: dict[str, float] = field(default_factory=dict)

    @property
    def custom_bounds(self) -> bool:
        """Whether the scenario sets any search bound of its own (``lower``, ``upper`` or ``wider_upper``)."""
        return bool(self.lower or self.upper or self.wider_upper)


@dataclass(frozen=True)
class Scenario:
    """Everything needed to reproduce a run."""

    name: str = "free_speed"
    model: ModelConfig = field(default_factory=ModelConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    objective: ObjectiveConfig = field(default_factory=ObjectiveConfig)
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_toml(self) -> str:
        return tomli_w.dumps(self.to_dict())

    def replace(self, **sections: dict[str, Any]) -> Scenario:
        """Copy with some fields of some sections changed, e.g. ``replace(task={"duration": 2.0})``."""
        data = self.to_dict()
        for section, values in sections.items():
            if section == "name":
                data["name"] = values
                continue
            if section not in data:
                raise ConfigError(f"unknown scenario section '{section}'")
            data[section] = {**data[section], **values}
        return scenario_from_dict(data, source="overrides")


_SECTIONS: dict[str, type] = {
    "model": ModelConfig,
    "controller": ControllerConfig,
    "task": TaskConfig,
    "reward": RewardConfig,
    "objective": ObjectiveConfig,
    "optimizer": OptimizerConfig,
}


def _coerce(value: Any, default: Any, where: str) -> Any:
    """Check a TOML value against the type of the field's default (ints are accepted for floats)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, got {value!r}")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ConfigError(f"{where} must be a number, got {value!r}")
        return float(value)
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {value!r}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string, got {value!r}")
        return value
    if isinstance(default, dict):
        if not isinstance(value, dict):
            raise ConfigError(f"{where} must be a table, got {value!r}")
        out = {}
        for k, v in value.items():
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ConfigError(f"{where}.{k} must be a number, got {v!r}")
            out[str(k)] = float(v)
        return out
    raise ConfigError(f"{where}: unsupported field type")


def _validate(s: Scenario) -> None:
    from gaitsim.model.mjcf import MUSCLE_MODELS  # here: reading a scenario needs no MuJoCo until now

    t, o, r = s.task, s.optimizer, s.reward
    checks = [
        (t.duration > 0, "task.duration must be > 0 s"),
        (t.control_dt > 0, "task.control_dt must be > 0 s"),
        (t.target_speed >= 0, "task.target_speed must be >= 0 m/s (0 = free speed)"),
        (s.model.timestep >= 0, "model.timestep must be >= 0 s (0 = model default)"),
        (s.model.muscle in MUSCLE_MODELS, f"model.muscle must be one of {', '.join(MUSCLE_MODELS)}"),
        (o.popsize >= 2, "optimizer.popsize must be >= 2"),
        (o.generations >= 1, "optimizer.generations must be >= 1"),
        (0 < o.sigma0 <= 1, "optimizer.sigma0 must be in (0, 1]"),
        (0 <= o.start_spread <= 1, "optimizer.start_spread must be in [0, 1]"),
        (o.evaluations >= 1, "optimizer.evaluations must be >= 1"),
        (o.perturbation >= 0, "optimizer.perturbation must be >= 0"),
        (o.patience >= 0, "optimizer.patience must be >= 0"),
        (o.selection_trials >= 0, "optimizer.selection_trials must be >= 0 (0 = no selection)"),
        (o.selection_pool >= 1, "optimizer.selection_pool must be >= 1 generation"),
        (o.selection_push_phases >= 0, "optimizer.selection_push_phases must be >= 0 (0 = no pushes)"),
        (
            o.selection_push_phases == 0 or (o.selection_trials > 0 and o.push_force > 0),
            "optimizer.selection_push_phases needs selection_trials > 0 and push_force > 0 N",
        ),
        (
            o.selection_rank in SELECTION_RANKS,
            f"optimizer.selection_rank must be one of {', '.join(SELECTION_RANKS)}",
        ),
        (o.start_horizon >= 0, "optimizer.start_horizon must be >= 0 s (0 = no curriculum)"),
        (r.min_step_length >= 0, "reward.min_step_length must be >= 0 m"),
        (r.max_step_time >= 0, "reward.max_step_time must be >= 0 s"),
        (s.objective.kind in OBJECTIVE_KINDS, f"objective.kind must be one of {', '.join(OBJECTIVE_KINDS)}"),
        (s.objective.speed_tolerance >= 0, "objective.speed_tolerance must be >= 0 m/s"),
        (s.objective.speed_scale > 0, "objective.speed_scale must be > 0 m/s"),
        (
            s.objective.kind != "measures" or s.objective.w_speed <= s.objective.w_fall,
            "objective.w_speed must be <= objective.w_fall (the speed term is bounded at 1 per second so "
            "that walking off speed never costs more than falling; above w_fall an immediate fall wins)",
        ),
        (
            0 < s.objective.cadence_min <= s.objective.cadence_max,
            "objective.cadence_min must be > 0 and <= objective.cadence_max (steps/min)",
        ),
        (s.objective.pushoff_grf >= 0, "objective.pushoff_grf must be >= 0 BW"),
        (s.objective.hip_min <= s.objective.hip_max, "objective.hip_min must be <= objective.hip_max (deg)"),
        (
            s.objective.knee_limit <= s.objective.knee_max,
            "objective.knee_limit must be <= objective.knee_max (deg)",
        ),
    ]
    for ok, message in checks:
        if not ok:
            raise ConfigError(message)
    if o.custom_bounds:
        from gaitsim.optimize.space import SearchSpace  # validates the names and the bounds

        SearchSpace.for_scenario(s)
    for name, factor in s.model.weakness.items():
        if not 0 < factor <= 1:
            raise ConfigError(f"model.weakness.{name} must be in (0, 1], got {factor}")


def scenario_from_dict(data: dict[str, Any], *, source: str = "scenario") -> Scenario:
    """Build a :class:`Scenario` from plain data, rejecting unknown keys and wrong types."""
    if not isinstance(data, dict):
        raise ConfigError("a scenario must be a table", source)
    unknown = set(data) - set(_SECTIONS) - {"name"}
    if unknown:
        raise ConfigError(
            f"unknown scenario key(s) {sorted(unknown)}; valid: name, {', '.join(_SECTIONS)}", source
        )
    kwargs: dict[str, Any] = {}
    if "name" in data:
        kwargs["name"] = _coerce(data["name"], "", "name")
    for section, cls in _SECTIONS.items():
        values = data.get(section, {})
        if not isinstance(values, dict):
            raise ConfigError(f"[{section}] must be a table", source)
        defaults = cls()
        names = {f.name for f in dataclasses.fields(cls)}
        bad = set(values) - names
        if bad:
            raise ConfigError(
                f"unknown key(s) {sorted(bad)} in [{section}]; valid: {', '.join(sorted(names))}", source
            )
        try:
            fields = {k: _coerce(v, getattr(defaults, k), f"{section}.{k}") for k, v in values.items()}
        except ConfigError as exc:
            raise ConfigError(exc.problem, source) from None
        kwargs[section] = cls(**fields)
    scenario = Scenario(**kwargs)
    try:
        _validate(scenario)
    except ConfigError as exc:
        raise ConfigError(exc.problem, source) from None
    return scenario


def scenario_from_toml(text: str, *, source: str = "scenario") -> Scenario:
    """Parse scenario TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", source) from None
    return scenario_from_dict(data, source=source)


def read_toml_file(path: str | Path, what: str) -> dict[str, Any]:
    """The table of a TOML file; a missing, unreadable or malformed file is a :class:`ConfigError` naming it
    (``what``: the kind of file, for the message, e.g. "scenario")."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{what} file not found", path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read {what} file ({exc})", path) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", path) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario file; any problem is a one-line :class:`ConfigError` naming the file."""
    return scenario_from_dict(read_toml_file(path, "scenario"), source=str(path))
