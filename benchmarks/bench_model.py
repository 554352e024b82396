"""Speed of the model alone (no controller): wall seconds per simulated second, single core.

Prints, for each timestep and muscle model (MuJoCo's rigid-tendon muscle; the compliant-tendon Thelen
muscles of gaitsim.model.compliant, stepped one physics step at a time), the passive case (zero
excitation, free model falling from standing, then lying) and random excitations (new uniform [0, 1]
values every 10 ms, as a 100 Hz controller would set them), each as us per physics step, us per 10 ms
control step, wall s per simulated s and the real-time factor. ``compliant-numpy`` is the compliant model
on its numpy reference instead of the compiled (numba) kernel. Run:
``python benchmarks/bench_model.py [--seconds 10] [--timesteps 0.005,0.0025] [--muscles rigid,compliant]``.
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from gaitsim.model import build_model, compliant
from gaitsim.model.mjcf import DEFAULT_TIMESTEP
from gaitsim.model.probes import STANDING_POSE, place_on_ground, warning_count

CONTROL_INTERVAL = 0.01  # s; a 100 Hz controller


def wall_per_sim_second(
    timestep: float, seconds: float, excite: bool, seed: int = 0, muscle: str = "rigid"
) -> tuple[float, int]:
    """Wall seconds per simulated second and MuJoCo warning count for one run."""
    gm = build_model(
        timestep=timestep, muscle_model="compliant" if muscle.startswith("compliant") else muscle
    )
    model = gm.model
    data = mujoco.MjData(model)
    place_on_ground(gm, model, data, STANDING_POSE)
    rng = np.random.default_rng(seed)
    steps_per_control = int(round(CONTROL_INTERVAL / timestep))
    controls = rng.uniform(0.0, 1.0, (int(round(seconds / CONTROL_INTERVAL)), model.nu))
    if not excite:
        controls[:] = 0.0
    if muscle.startswith("compliant"):
        mujoco.mj_forward(model, data)
        muscles = compliant.CompliantMuscles.for_model(gm)
        if muscle == "compliant-numpy":
            muscles.kernel = None
        muscles.update(data.actuator_length)  # compile (first use on this machine) outside the timing
        muscles.activate(np.zeros(model.nu))
        muscles.reset(data.actuator_length, 0.0)
        start = time.perf_counter()
        for ctrl in controls:
            compliant.step(model, data, muscles, ctrl, steps_per_control)
    else:
        start = time.perf_counter()
        for ctrl in controls:
            data.ctrl[:] = ctrl
            mujoco.mj_step(model, data, steps_per_control)
    wall = time.perf_counter() - start
    return wall / seconds, warning_count(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--timesteps", default=f"{DEFAULT_TIMESTEP},0.001", help="comma-separated, s")
    parser.add_argument(
        "--muscles", default="rigid,compliant", help="comma-separated: rigid, compliant, compliant-numpy"
    )
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    print(f"mujoco {mujoco.__version__}, single core, {args.seconds:g} s simulated per run")
    header = (
        "timestep ms",
        "muscle",
        "case",
        "us/step",
        "us/control",
        "wall s/sim s",
        "real-time x",
        "warnings",
    )
    widths = (11, 15, 8, 8, 10, 13, 12, 8)
    print(" ".join(f"{h:>{w}s}" for h, w in zip(header, widths, strict=True)))
    for timestep in (float(t) for t in args.timesteps.split(",")):
        for excite in (False, True):
            for muscle in args.muscles.split(","):
                per_second, warnings = wall_per_sim_second(timestep, args.seconds, excite, muscle=muscle)
                case = "random" if excite else "passive"
                print(
                    f"{timestep * 1000:11.2f} {muscle:>15s} {case:>8s} {per_second * timestep * 1e6:8.2f} "
                    f"{per_second * CONTROL_INTERVAL * 1e6:10.1f} {per_second:13.5f} "
                    f"{1.0 / per_second:12.0f} {warnings:8d}"
                )


if __name__ == "__main__":
    main()
