"""Regenerate the Rajagopal-convention OpenSim files (run from the repository root).

No public Rajagopal 2015 IK file of the OpenSim example walk is shipped here, so one is made from
``subject01_walk_IK.mot`` (gait10dof18musc, knee flexion negative) by re-expressing it in the
Rajagopal 2015 conventions: ``knee_angle_{r,l}`` negated (flexion positive, range 0…120°) and the
family's coupled ``knee_angle_{r,l}_beta`` columns added (equal to the knee angle, as the model's
coordinate coupler sets them). Every other column is unchanged.

* ``rajagopal_walk_IK.mot``: the file above (the coordinate names identify the family);
* ``rajagopal_named_IK.mot``: the same values without the ``_beta`` columns, with
  ``model=rajagopal_knee.osim``
  in the header;
* ``rajagopal_knee.osim``: a minimal model file holding only the knee coordinates with the
  Rajagopal 2015 ranges (0 to 2.0944 rad).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitsim.io.opensim import read_storage, write_storage

HERE = Path(__file__).parent
OSIM = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- Minimal extract in the Rajagopal 2015 conventions: knee coordinates and their ranges only. -->
<OpenSimDocument Version="40000">
  <Model name="rajagopal_knee">
    <JointSet><objects>
      <CustomJoint name="walker_knee_r"><coordinates><Coordinate name="knee_angle_r">
        <default_value>0</default_value><range>0 2.0943951</range></Coordinate></coordinates></CustomJoint>
      <CustomJoint name="walker_knee_l"><coordinates><Coordinate name="knee_angle_l">
        <default_value>0</default_value><range>0 2.0943951</range></Coordinate></coordinates></CustomJoint>
    </objects></JointSet>
  </Model>
</OpenSimDocument>
"""


def main() -> None:
    st = read_storage(HERE / "subject01_walk_IK.mot")
    labels, data = list(st.labels), st.data.copy()
    for side in ("r", "l"):
        data[:, labels.index(f"knee_angle_{side}")] *= -1.0
    named_labels, named_data = list(labels), data.copy()
    for side in ("r", "l"):
        labels.append(f"knee_angle_{side}_beta")
        data = np.column_stack([data, data[:, labels.index(f"knee_angle_{side}")]])
    write_storage(HERE / "rajagopal_walk_IK.mot", "Coordinates", labels, data, in_degrees=True)
    write_storage(
        HERE / "rajagopal_named_IK.mot",
        "Coordinates",
        named_labels,
        named_data,
        in_degrees=True,
        model="rajagopal_knee.osim",
    )
    (HERE / "rajagopal_knee.osim").write_text(OSIM, encoding="utf-8")


if __name__ == "__main__":
    main()
