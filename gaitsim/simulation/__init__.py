"""gaitsim.simulation: one controlled walk of the model, from an initial state to a trajectory.

``episode`` (MuJoCo reset/step), ``initial_state`` (the paper's 12 start values), ``reward`` (the
paper's Eq. 1), ``rollout`` (model + controller + reward: the objective), ``trajectory`` (recorded
time series) and ``replay`` (a stored solution simulated again into a results file).
"""
