"""EMG: label mapping, linear envelopes (band-pass, rectify, low-pass), cycles, on/off against norms."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitsim.analysis import gait_cycles
from gaitsim.analysis.emg import linear_envelope, on_intervals, on_off_agreement, windows_mask
from gaitsim.io import read_trial
from gaitsim.io.emg_labels import load_emg_map, parse_emg_label

C3D = Path(__file__).parent / "data" / "c3d"


@pytest.mark.parametrize(
    ("label", "side", "muscle"),
    [
        ("R_RF", "r", "RF"),  # Vicon PiG_Motion file: rectus femoris
        ("L_ST", "l", "HAM"),  # semitendinosus
        ("R_GL", "r", "GAS"),  # gastrocnemius lateralis
        ("R_PE", "r", None),  # peroneus: no such muscle in the model
        ("R TIB.ANT.", "r", "TA"),  # BTS style
        ("SOLEUS RT", "r", "SOL"),  # side after the name
        ("LTIB", "l", "TA"),  # Gait.c3d (French abbreviations)
        ("RJUM", "r", "GAS"),  # jumeaux = gastrocnemius
        ("Voltage.LVL", "l", "VAS"),
        ("Fz1", None, None),
    ],
)
def test_emg_labels_map_to_side_and_model_muscle(label, side, muscle):
    parsed = parse_emg_label(label)
    assert (parsed.side, parsed.muscle) == (side, muscle)


def test_envelope_of_a_modulated_burst_is_two_over_pi_of_its_amplitude():
    """A 100 Hz sine of amplitude A has a rectified mean of 2A/pi; a 1 Hz artefact is filtered out."""
    rate = 1000.0
    t = np.arange(0, 4.0, 1 / rate)
    amplitude = 0.5 + 0.4 * np.sin(2 * np.pi * 0.5 * t)  # slow (0.5 Hz) modulation, 0.1..0.9
    signal = amplitude * np.sin(2 * np.pi * 100 * t) + 2.0 * np.sin(2 * np.pi * 1.0 * t)
    env, notes = linear_envelope(signal[:, None], rate)
    inner = slice(500, -500)  # away from the filter's end transients
    assert env[inner, 0] == pytest.approx(2 / np.pi * amplitude[inner], abs=0.02)
    assert notes == []


def test_low_sampling_rate_lowers_the_band_pass_edge_with_a_note():
    env, notes = linear_envelope(np.random.default_rng(0).normal(size=(2000, 1)), 600.0)
    assert env.shape == (2000, 1) and "lowered to 270 Hz" in notes[0]


@pytest.fixture(scope="module")
def pig_cycles():
    return gait_cycles(read_trial(C3D / "PiG_Motion-FlatFoot-Full.c3d"))


def test_real_emg_tibialis_fires_in_swing_and_gastrocnemius_in_stance(pig_cycles):
    # the file's stance ends at ~58 % (its own foot-off events); physiology, not gaitsim output
    for side in ("r", "l"):
        emg = pig_cycles.side(side).emg
        assert set(emg) == {"RF", "HAM", "TA", "GAS"}
        ta, gas = emg["TA"].mean(axis=0), emg["GAS"].mean(axis=0)
        assert ta.max() == pytest.approx(1.0) and gas.max() == pytest.approx(1.0)
        assert ta[65:96].mean() > 2 * ta[20:51].mean()
        assert gas[10:51].mean() > 2 * gas[65:96].mean()
    assert pig_cycles.side("r").emg["TA"].shape == (3, 101)  # three right cycles, 0.06-3.12 s
    assert any("R_PE, L_PE" in n for n in pig_cycles.meta["notes"])


def test_bts_labelled_copy_gives_the_same_envelopes(pig_cycles):
    davis = gait_cycles(read_trial(C3D / "davis_bts.c3d"))  # same samples under BTS labels
    for muscle in ("RF", "HAM", "TA", "GAS"):
        assert np.allclose(davis.side("r").emg[muscle], pig_cycles.side("r").emg[muscle])


def test_on_off_agreement_counts_matching_samples():
    curve = np.zeros(101)
    curve[10:31] = 1.0  # on 10..30 %
    assert on_intervals(curve) == [(10.0, 30.0)]
    assert on_off_agreement(curve, [(10.0, 30.0)]) == pytest.approx(100.0)
    # on 10..30 vs 20..40: samples 10-19 and 31-40 differ, 81 of 101 agree
    assert on_off_agreement(curve, [(20.0, 40.0)]) == pytest.approx(100 * 81 / 101)
    assert windows_mask([(0.0, 13.0), (56.0, 100.0)]).sum() == 14 + 45


def test_a_user_emg_map_replaces_the_shipped_one(tmp_path):
    path = tmp_path / "map.json"
    path.write_text(json.dumps({"patterns": [["^pe$", "SOL"]]}), encoding="utf-8")
    table = load_emg_map(str(path))
    assert parse_emg_label("R_PE", table).muscle == "SOL"
    assert parse_emg_label("R_TA", table).muscle is None
    cycles = gait_cycles(read_trial(C3D / "PiG_Motion-FlatFoot-Full.c3d"), emg_map=table)
    assert set(cycles.side("r").emg) == {"SOL"}
