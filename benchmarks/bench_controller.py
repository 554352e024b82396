"""Cost of the 100 Hz controller path: ``SensorAdapter.read`` + ``ReflexController.step`` per call.

Run: ``python benchmarks/bench_controller.py [--calls N]``. Prints microseconds per call (CPU time,
best of 5 repeats, one core) for the shipped osim-rl parameters, without and with neural delays, next to the
cost of the physics it controls (one 10 ms control interval of mj_step). Target: well under 40 us.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from gaitsim.control import ReflexController, SensorAdapter
from gaitsim.model import build_model
from gaitsim.paths import reference_file


def _best_us(fn, calls: int, repeats: int = 5) -> float:
    """Best of ``repeats`` in CPU time of this process (the 2 shared cores make wall time noisy)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(calls):
            fn()
        best = min(best, time.process_time() - t0)
    return best / calls * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args()

    gm = build_model()
    data = mujoco.MjData(gm.model)
    data.qpos[gm.qpos_adr["pelvis_ty"]] = 1.0
    data.qpos[gm.qpos_adr["hip_flexion_l"]] = 0.4
    data.qpos[gm.qpos_adr["knee_angle_l"]] = -0.6
    mujoco.mj_kinematics(gm.model, data)
    data.qpos[gm.qpos_adr["pelvis_ty"]] -= gm.foot_lowest_point(data) + 0.002
    data.qvel[:] = np.linspace(-1.0, 1.0, gm.model.nv)
    data.act[:] = 0.3
    mujoco.mj_forward(gm.model, data)

    params = np.loadtxt(reference_file("controller", "osim-rl_params_2D.txt"))
    adapter = SensorAdapter(gm)
    read_us = _best_us(lambda: adapter.read(data), args.calls)
    print(f"adapter.read                    {read_us:6.2f} us/call")
    for delays in (False, True):
        ctrl = ReflexController(params, delays=delays)
        ctrl.reset(adapter.read(data))
        obs = adapter.read(data)
        step_us = _best_us(lambda c=ctrl, o=obs: c.step(o), args.calls)
        both_us = _best_us(lambda c=ctrl: c.step(adapter.read(data)), args.calls)
        print(f"ctrl.step (delays={delays!s:5})        {step_us:6.2f} us/call")
        print(f"read + step (delays={delays!s:5})      {both_us:6.2f} us/call")

    per_control = max(1, round(0.01 / gm.model.opt.timestep))
    sim = mujoco.MjData(gm.model)
    sim.qpos[:] = data.qpos

    def physics() -> None:
        if sim.time > 0.5:  # the uncontrolled model falls; restart before it can go unstable
            mujoco.mj_resetData(gm.model, sim)
            sim.qpos[:] = data.qpos
        for _ in range(per_control):
            mujoco.mj_step(gm.model, sim)

    phys_us = _best_us(physics, max(1, args.calls // 20))
    step_ms = gm.model.opt.timestep * 1e3
    print(f"physics per 10 ms ({per_control} x mj_step at {step_ms:g} ms)  {phys_us:6.2f} us")


if __name__ == "__main__":
    main()
