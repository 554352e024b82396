"""gaitsim: clinical gait analysis by predictive simulation.

A 2D, 9-DoF, 18-muscle model (the OpenSim-RL ``gait9dof18musc``) rebuilt in MuJoCo, driven by a
Song & Geyer (2015) reflex controller whose parameters CMA-ES finds without motion-capture data.
The library never imports Typer; the command line lives in ``gaitsim_cli``.
"""

__version__ = "0.1.0"
