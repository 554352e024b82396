"""gaitsim vs the paper's engine, measured in one run on this machine.

OpenSim 4.6 forward-simulates ``gait9dof18musc.osim`` as osim-rl does (Python loop, excitations set
every 0.01 s, Manager.integrate with integrator accuracy 5e-5) for ~1 s; gaitsim simulates a
controlled walk of the shipped free-speed solution for 10 s on one core. Prints wall seconds per
simulated second for both and their ratio. OpenSim is a benchmark dependency only
(``pip install opensim``); without it the script says so and prints the gaitsim half.

    python benchmarks/bench_vs_opensim.py [--opensim-seconds 1.0] [--solution PATH]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from gaitsim.paths import reference_file

OSIM = Path(__file__).resolve().parents[1] / "tests" / "data" / "models" / "gait9dof18musc.osim"


def opensim_wall_per_sim_second(model_path: Path, seconds: float, accuracy: float = 5e-5) -> float:
    """Wall s per simulated s of OpenSim stepping every 0.01 s with constant excitations (osim-rl style)."""
    import opensim

    opensim.Logger.setLevelString("Off")  # its per-integrate log would dominate the timing
    model = opensim.Model(str(model_path))
    brain = opensim.PrescribedController()
    muscles = model.getMuscles()
    functions = []
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        brain.addActuator(m)
        f = opensim.Constant(0.05)
        brain.prescribeControlForActuator(m.getName(), f)
        functions.append(f)
    model.addController(brain)
    state = model.initSystem()
    model.equilibrateMuscles(state)
    manager = opensim.Manager(model)
    manager.setIntegratorAccuracy(accuracy)
    manager.initialize(state)
    rng = np.random.default_rng(0)
    n = int(round(seconds / 0.01))
    t0 = time.perf_counter()
    for k in range(n):
        # osim-rl sets new excitations every step; do the same with a small random pattern
        for f in functions:
            f.setValue(float(0.05 + 0.1 * rng.random()))
        state = manager.integrate(0.01 * (k + 1))
    return (time.perf_counter() - t0) / seconds


def gaitsim_wall_per_sim_second(
    solution: Path, seconds: float = 10.0, repeats: int = 3
) -> tuple[float, float]:
    """(wall s per simulated s, simulated s survived) of a controlled walk, best of ``repeats``."""
    from gaitsim.results import read_results
    from gaitsim.scenario import scenario_from_toml
    from gaitsim.simulation.rollout import model_for, run_episode

    src = read_results(solution)
    scenario = scenario_from_toml(src.scenario_toml)
    model_for(scenario)  # build outside the timing
    best = np.inf
    survived = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = run_episode(scenario, src.params, src.init_state, duration=seconds)
        wall = time.perf_counter() - t0
        survived = out.duration
        best = min(best, wall / out.duration)
    return best, survived


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--opensim-seconds", type=float, default=1.0)
    ap.add_argument("--solution", type=Path, default=None)
    args = ap.parse_args()
    solution = args.solution or sorted(reference_file("solutions").glob("free_speed*.h5"))[0]
    g, survived = gaitsim_wall_per_sim_second(solution)
    print(
        f"gaitsim  : {g * 1e3:8.2f} ms wall per simulated s ({1 / g:7.0f}x real time), "
        f"controlled walk of {solution.name}, {survived:.1f} s, 1 core"
    )
    try:
        import opensim  # noqa: F401
    except ImportError:
        print("OpenSim  : not installed (pip install opensim) - ratio not measured")
        return
    o = opensim_wall_per_sim_second(
        OSIM if OSIM.exists() else Path("/work/shared/reference/models/gait9dof18musc.osim"),
        args.opensim_seconds,
    )
    print(
        f"OpenSim  : {o * 1e3:8.0f} ms wall per simulated s ({1 / o:7.2f}x real time), "
        f"{args.opensim_seconds:.1f} s, accuracy 5e-5, stepped every 0.01 s from Python"
    )
    print(f"ratio    : gaitsim is {o / g:,.0f}x faster than OpenSim per simulated second")


if __name__ == "__main__":
    main()
