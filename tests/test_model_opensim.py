"""Optional checks against OpenSim itself (skipped unless the ``opensim`` package is installed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitsim.model.joint_limits import osim_limit_torque
from gaitsim.model.tables import osim_tables

osim = pytest.importorskip("opensim")
pytestmark = pytest.mark.opensim

OSIM_FILE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "models" / "gait9dof18musc.osim"


@pytest.mark.skipif(not OSIM_FILE.exists(), reason="reference .osim not available")
def test_limit_torque_formula_equals_opensim():
    model = osim.Model(str(OSIM_FILE))
    state = model.initSystem()
    for limit in osim_tables()["coordinate_limits"]:
        force = osim.CoordinateLimitForce.safeDownCast(model.getForceSet().get(limit["name"]))
        coord = model.getCoordinateSet().get(limit["coordinate"])
        for deg in (limit["lower_limit"] - 25, limit["lower_limit"] - 4, 0.0, limit["upper_limit"] + 6):
            coord.setValue(state, np.radians(deg))
            coord.setSpeedValue(state, 0.0)
            model.realizeVelocity(state)
            assert force.calcLimitForce(state) == pytest.approx(
                float(osim_limit_torque(np.radians(deg), limit)), abs=1e-9
            )
