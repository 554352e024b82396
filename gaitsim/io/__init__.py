"""Readers and writers of gait data: C3D, OpenSim .mot/.sto, gaitsim results files.

Every reader returns a :class:`gaitsim.gaitdata.GaitTrial` (clinical signs, degrees, GRF per foot in N);
every problem with a file is an :class:`gaitsim.errors.InputFileError` naming the file.
"""

from gaitsim.io.dispatch import read_trial

__all__ = ["read_trial"]
