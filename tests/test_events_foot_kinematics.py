"""Kinematics-only OpenSim files (issue 12.4): events from the model's feet; IK paired with its GRF file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitsim.analysis import compare_cycles, gait_cycles
from gaitsim.analysis.events import side_events
from gaitsim.errors import InputFileError
from gaitsim.io import read_trial
from gaitsim.io.export import export_results
from gaitsim.paths import reference_file
from gaitsim.results import write_results
from gaitsim.simulation.replay import replay

OPENSIM = Path(__file__).parent / "data" / "opensim"  # subject01: OpenSim example data (README there)
IK, GRF = OPENSIM / "subject01_walk_IK.mot", OPENSIM / "subject01_walk_grf.mot"


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """The paper-recipe walk (10 s; the walk these figures were measured on) and its own .mot export."""
    folder = tmp_path_factory.mktemp("walk")
    sim = write_results(
        folder / "walk.h5", replay(reference_file("solutions") / "free_speed_paper.h5", duration=10.0)
    )
    return sim, export_results(sim, "mot", folder / "walk.mot")


def test_simulated_walk_exported_to_mot_compares_to_itself(walk):
    """Before: hip R 0.72 at lag 10 % (angle rule). Measured: hip 0.998, knee 0.995, ankle 0.983, lag 1 %."""
    sim, mot = walk
    trial = read_trial(mot)
    assert side_events(trial, "r", 20.0).source == "model foot kinematics (height)"
    result = compare_cycles(gait_cycles(trial), gait_cycles(read_trial(sim)), side="both")
    for side in ("r", "l"):
        for joint in ("hip", "knee", "ankle"):
            m = result.sides[side][joint]
            assert m.r >= 0.95, (side, joint, m.r)
            assert m.lag is not None and abs(m.lag) <= 2.0, (side, joint, m.lag)


def test_mot_foot_strikes_match_the_simulated_contacts(walk):
    sim, mot = walk
    trial, truth = read_trial(mot), read_trial(sim)
    for side in ("r", "l"):
        found, stored = side_events(trial, side, 20.0), side_events(truth, side, 20.0)
        assert stored.source == "file"
        d = [found.strikes[np.argmin(abs(found.strikes - t))] - t for t in stored.strikes[1:]]
        assert np.max(np.abs(d)) < 0.04, d  # s; measured within 27 ms


def test_subject01_events_from_grf_when_paired_and_from_feet_alone():
    """Same walk: OpenSim's example IK + GRF. Zeni strikes 18–29 ms before, offs 2–16 ms after contact."""
    alone = read_trial(IK)
    paired = read_trial(f"{IK}+{GRF.name}")
    assert paired.meta["paired_grf"] == str(GRF)
    for side in ("r", "l"):
        kinematic, force = side_events(alone, side, 20.0), side_events(paired, side, 20.0)
        assert kinematic.source == "model foot kinematics (Zeni 2008)"
        assert force.source == "grf"
        assert len(kinematic.strikes) == len(force.strikes) == 2
        assert np.allclose(kinematic.strikes, force.strikes, atol=0.035)  # s
        assert np.all(kinematic.strikes < force.strikes)  # the heel is furthest forward before contact
        assert np.allclose(kinematic.offs, force.offs, atol=0.025)  # s


def test_pairing_needs_an_ik_and_a_grf_file(tmp_path):
    with pytest.raises(InputFileError, match="no ground_force_v"):
        read_trial(f"{IK}+{IK.name}")
    with pytest.raises(InputFileError, match="no such file"):
        read_trial(f"{IK}+missing_grf.mot")
