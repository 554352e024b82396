"""gaitsim results files (HDF5): the one format between simulation, analysis and reports.

The layout is documented in ``docs/results-schema.md`` and checked by ``tests/test_results.py``.
A *solution file* is the same format holding only the root attributes and ``solution/`` (parameters,
initial state, scenario): what ``reference_data/solutions/`` ships and ``gaitsim replay`` reads.
Parameters are stored as float64 exactly as evaluated, so a replay reproduces the run bit for bit
(the dynamics are chaotic: a 1e-16 change can turn a walk into a fall).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

import gaitsim
from gaitsim.atomic import atomic_path
from gaitsim.errors import ConfigError, InputFileError
from gaitsim.gaitdata import GaitTrial
from gaitsim.model.names import COORDINATES
from gaitsim.scenario import Scenario, is_free_speed, scenario_from_toml
from gaitsim.simulation.trajectory import Trajectory
from gaitsim.walking import window_speed

#: 2: target speed, weakness and seed only in the stored scenario (1 repeated them as root attributes)
SCHEMA_VERSION = 2
COORDINATE_NAMES: tuple[str, ...] = COORDINATES  #: order of state/qpos columns
JOINT_KEYS: tuple[str, ...] = ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l")
EVENT_NAMES: tuple[str, ...] = ("foot_strike_r", "foot_off_r", "foot_strike_l", "foot_off_l")


@dataclass
class Results:
    """One simulated (and possibly optimized) walk; see docs/results-schema.md.

    Target speed, weakness and seed are the stored scenario's (read-only properties); ``legacy`` holds
    them as a schema-1 file's root attributes stated them, used only when its scenario no longer parses.
    """

    scenario_toml: str
    params: np.ndarray  #: (37,) normalized controller parameters
    init_state: np.ndarray  #: (12,) initial-state values (osim-rl INIT_POSE order, m/s, m, rad)
    fell: bool = False
    fall_reason: str = ""
    duration: float = 0.0  #: simulated time before the end or the fall (s)
    body_mass: float = 0.0  #: kg
    body_weight: float = 0.0  #: N
    muscle_names: tuple[str, ...] = ()
    reward: dict[str, float] = field(default_factory=dict)  #: components and "total"
    trajectory: Trajectory | None = None
    events: dict[str, np.ndarray] = field(default_factory=dict)
    optimization: dict[str, np.ndarray] = field(default_factory=dict)  #: per generation: best, mean, ...
    gaitsim_version: str = gaitsim.__version__
    provenance: dict[str, Any] = field(default_factory=dict)
    legacy: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def scenario(self) -> Scenario | None:
        """The stored scenario, parsed once per text; None when it does not parse (an old file's)."""
        cached = self.__dict__.get("_scenario")
        if cached is None or cached[0] != self.scenario_toml:
            try:
                parsed = scenario_from_toml(self.scenario_toml, source="stored scenario")
            except ConfigError:
                parsed = None
            cached = self.__dict__["_scenario"] = (self.scenario_toml, parsed)
        return cached[1]

    @property
    def target_speed(self) -> float:
        """Target speed (m/s) of the walk's scenario; 0 = free speed (:attr:`free_speed`)."""
        s = self.scenario
        return s.task.target_speed if s is not None else float(self.legacy.get("target_speed", 0.0))

    @property
    def free_speed(self) -> bool:
        """True when the walk had no target speed."""
        return is_free_speed(self.target_speed)

    @property
    def weakness(self) -> dict[str, float]:
        """Muscle name -> factor on max isometric force, of the walk's scenario (sorted by name)."""
        s = self.scenario
        return dict(sorted((s.model.weakness if s is not None else self.legacy.get("weakness", {})).items()))

    @property
    def seed(self) -> int:
        """Seed of the random start and CMA-ES, of the walk's scenario."""
        s = self.scenario
        return s.optimizer.seed if s is not None else int(self.legacy.get("seed", 0))


def write_results(path: str | Path, res: Results) -> Path:
    """Write ``res`` atomically; an existing file at ``path`` survives any failure."""
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        a = f.attrs
        a["schema_version"] = SCHEMA_VERSION
        a["gaitsim_version"] = res.gaitsim_version
        a["scenario"] = res.scenario_toml
        a["fell"] = bool(res.fell)
        a["fall_reason"] = res.fall_reason
        a["duration"] = float(res.duration)
        a["body_mass"] = float(res.body_mass)
        a["body_weight"] = float(res.body_weight)
        a["provenance"] = json.dumps(res.provenance, sort_keys=True)
        a["units"] = (
            "SI: s, m, m/s, N; angles in deg with clinical signs (hip flexion +, knee flexion +, "
            "ankle dorsiflexion +, pelvis anterior tilt +); state/qpos in OpenSim units and signs"
        )
        sol = f.create_group("solution")
        sol.create_dataset("params", data=np.asarray(res.params, dtype=np.float64))
        sol.create_dataset("init_state", data=np.asarray(res.init_state, dtype=np.float64))
        rew = f.create_group("reward")
        for k, v in res.reward.items():
            rew.attrs[k] = float(v)
        if res.optimization:
            opt = f.create_group("optimization")
            for k, v in res.optimization.items():
                opt.create_dataset(k, data=np.asarray(v))
        if res.trajectory is not None:
            _write_trajectory(f, res)
    return path


def _write_trajectory(f: h5py.File, res: Results) -> None:
    tr = res.trajectory
    assert tr is not None
    opts = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
    t = f.create_dataset("time", data=tr.time, **opts)
    t.attrs["unit"] = "s"
    i = {n: k for k, n in enumerate(COORDINATE_NAMES)}
    angles = tr.clinical_angles()
    pel = f.create_group("pelvis")
    for name, data, unit in (
        ("tx", tr.qpos[:, i["pelvis_tx"]], "m, forward +"),
        ("ty", tr.qpos[:, i["pelvis_ty"]], "m, height of the pelvis origin above ground"),
        ("tilt", angles["pelvis_tilt"], "deg, anterior tilt + (clinical ASIS-sacrum frame)"),
        ("vx", tr.qvel[:, i["pelvis_tx"]], "m/s, forward +"),
    ):
        pel.create_dataset(name, data=data, **opts).attrs["unit"] = unit
    joints = f.create_group("joints")
    words = {"hip": "flexion +", "knee": "flexion +", "ankle": "dorsiflexion +"}
    for key in JOINT_KEYS:
        ds = joints.create_dataset(key, data=angles[key], **opts)
        ds.attrs["unit"] = f"deg, {words[key.split('_')[0]]}"
    grf = f.create_group("grf")
    for s, side in enumerate(("right", "left")):
        ds = grf.create_dataset(side, data=tr.grf[:, s, :], **opts)
        ds.attrs["columns"] = ["fore_aft", "vertical"]
        ds.attrs["unit"] = "N, ground on foot; fore-aft + forward, vertical + up"
    mus = f.create_group("muscles")
    mus.attrs["names"] = list(res.muscle_names)
    for name, data, unit in (
        ("excitation", tr.excitation, "1 (0..1)"),
        ("activation", tr.activation, "1 (0..1)"),
        ("force", tr.force, "N, tension +"),
    ):
        ds = mus.create_dataset(name, data=data, **opts)
        ds.attrs["unit"] = unit
        ds.attrs["names"] = list(res.muscle_names)
    ev = f.create_group("events")
    ev.attrs["unit"] = "s"
    for name in EVENT_NAMES:
        ev.create_dataset(name, data=np.asarray(res.events.get(name, []), dtype=float))
    st = f.create_group("state")
    st.attrs["names"] = list(COORDINATE_NAMES)
    st.create_dataset("qpos", data=tr.qpos, **opts).attrs["unit"] = "OpenSim coordinates: m, rad"
    st.create_dataset("qvel", data=tr.qvel, **opts).attrs["unit"] = "OpenSim speeds: m/s, rad/s"


def _open(path: str | Path) -> h5py.File:
    path = Path(path)
    if not path.exists():
        raise InputFileError("file not found", path)
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise InputFileError("not an HDF5 file (expected a gaitsim results file)", path) from None
    version = f.attrs.get("schema_version")
    if version is None or "solution" not in f:
        f.close()
        raise InputFileError("HDF5 file is not a gaitsim results file (no schema_version/solution)", path)
    if int(version) > SCHEMA_VERSION:
        f.close()
        raise InputFileError(
            f"written with results schema {int(version)}, newer than this gaitsim reads "
            f"({SCHEMA_VERSION}); upgrade gaitsim",
            path,
        )
    return f


def _str(v: Any) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def read_results(path: str | Path) -> Results:
    """Read a results or solution file; errors are one-line :class:`InputFileError`."""
    try:
        with _open(path) as f:
            return _read(f)
    except InputFileError:
        raise
    except (KeyError, OSError, ValueError, TypeError) as exc:
        raise InputFileError(f"damaged or incomplete results file ({exc})", path) from None


def _read(f: h5py.File) -> Results:
    a = f.attrs
    res = Results(
        scenario_toml=_str(a["scenario"]),
        params=np.asarray(f["solution/params"][()], dtype=np.float64),
        init_state=np.asarray(f["solution/init_state"][()], dtype=np.float64),
        legacy=_legacy_attributes(a),
        fell=bool(a.get("fell", False)),
        fall_reason=_str(a.get("fall_reason", "")),
        duration=float(a.get("duration", 0.0)),
        body_mass=float(a.get("body_mass", 0.0)),
        body_weight=float(a.get("body_weight", 0.0)),
        gaitsim_version=_str(a.get("gaitsim_version", "")),
        provenance=json.loads(_str(a.get("provenance", "{}"))),
    )
    if "reward" in f:
        res.reward = {k: float(v) for k, v in f["reward"].attrs.items()}
    if "optimization" in f:
        res.optimization = {k: f["optimization"][k][()] for k in f["optimization"]}
    if "state" in f:
        res.muscle_names = tuple(_str(n) for n in f["muscles"].attrs["names"])
        tr = Trajectory(
            time=f["time"][()],
            qpos=f["state/qpos"][()],
            qvel=f["state/qvel"][()],
            grf=np.stack([f["grf/right"][()], f["grf/left"][()]], axis=1),
            excitation=f["muscles/excitation"][()],
            activation=f["muscles/activation"][()],
            force=f["muscles/force"][()],
        )
        res.trajectory = tr
        res.events = {k: f["events"][k][()] for k in f["events"]}
    return res


def _legacy_attributes(a: h5py.AttributeManager) -> dict[str, Any]:
    """Target speed (m/s, 0 = free; schema 1 wrote ``"free"``), weakness and seed of a schema-1 file."""
    legacy: dict[str, Any] = {}
    if "target_speed" in a:
        ts = _str(a["target_speed"])
        legacy["target_speed"] = 0.0 if ts == "free" else float(ts)
    if "weakness" in a:
        legacy["weakness"] = json.loads(_str(a["weakness"]))
    if "seed" in a:
        legacy["seed"] = int(a["seed"])
    return legacy


def load_trial(path: str | Path) -> GaitTrial:
    """A results file as a :class:`GaitTrial` (the shape analysis and reports consume)."""
    return results_trial(read_results(path), path)


def results_trial(res: Results, path: str | Path) -> GaitTrial:
    """An already read results file (from ``path``) as a :class:`GaitTrial`."""
    if res.trajectory is None:
        raise InputFileError(
            "solution file without time series; run `gaitsim replay` on it to simulate one", path
        )
    tr = res.trajectory
    return GaitTrial(
        source=str(path),
        kind="simulation",
        time=tr.time,
        angles=tr.clinical_angles(),
        events={k: np.asarray(v, dtype=float) for k, v in res.events.items()},
        grf_time=tr.time,
        grf={"right": tr.grf[:, 0, :], "left": tr.grf[:, 1, :]},
        excitation_names=res.muscle_names,
        excitations=tr.excitation,
        body_mass=res.body_mass or None,
        speed=_mean_speed(tr),
        pelvis_x=tr.qpos[:, 0],
        meta={
            "target_speed": res.target_speed,
            "weakness": res.weakness,
            "fell": res.fell,
            "fall_reason": res.fall_reason,
            "scenario": res.scenario_toml,
            "seed": res.seed,
            "gaitsim_version": res.gaitsim_version,
            "reward": res.reward,
            "optimization": res.optimization,
        },
    )


def _mean_speed(tr: Trajectory) -> float | None:
    """Mean forward speed (m/s) over the second half of the walk (the start is a transient)."""
    if tr.time.size < 4:
        return None
    return window_speed(tr.time, tr.qpos[:, 0], start=float(tr.time[tr.time.size // 2]))
