"""Extract the parameter tables of gait9dof18musc.osim into reference_data/model/osim_tables.json.

Run once (``python tools/extract_osim.py [path/to/model.osim]``); gaitsim never reads the .osim at runtime.
The tables keep OpenSim's names, frames and units (m, kg, kg·m², rad, N); nothing is converted here.
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

DEFAULT_OSIM = Path("/work/shared/reference/models/gait9dof18musc.osim")
OUT = Path(__file__).resolve().parents[1] / "reference_data" / "model" / "osim_tables.json"

# OpenSim 4.6 Thelen2003Muscle defaults, used where the .osim leaves a property out.
THELEN_DEFAULTS = {
    "KshapeActive": 0.45,
    "KshapePassive": 5.0,
    "FmaxMuscleStrain": 0.6,
    "Af": 0.25,
    "Flen": 1.4,
}


def _vec(text: str) -> list[float]:
    return [float(v) for v in text.split()]


def _num(elem: ET.Element, tag: str) -> float:
    found = elem.find(tag)
    if found is None or found.text is None:
        raise ValueError(f"<{elem.get('name')}> has no <{tag}>")
    return float(found.text)


def _spline(elem: ET.Element) -> dict[str, list[float]]:
    spline = elem.find("SimmSpline")
    return {"x": _vec(spline.find("x").text), "y": _vec(spline.find("y").text)}


def extract_bodies(root: ET.Element) -> list[dict]:
    """Each body with its inertial properties and the joint that attaches it to its parent."""
    bodies = []
    for body in root.iter("Body"):
        name = body.get("name")
        if name == "ground":
            continue
        joint_elem = next(iter(body.find("Joint")), None)
        joint = {
            "type": joint_elem.tag,
            "name": joint_elem.get("name"),
            "parent": joint_elem.find("parent_body").text.strip(),
            "location_in_parent": _vec(joint_elem.find("location_in_parent").text),
            "orientation_in_parent": _vec(joint_elem.find("orientation_in_parent").text),
            "coordinates": [
                {
                    "name": c.get("name"),
                    "default": _num(c, "default_value"),
                    "range": _vec(c.find("range").text),
                }
                for c in joint_elem.iter("Coordinate")
            ],
        }
        translations = {}
        for axis in joint_elem.iter("TransformAxis"):
            if axis.get("name").startswith("translation") and axis.find("function/SimmSpline") is not None:
                translations[axis.get("name")] = {
                    "axis": _vec(axis.find("axis").text),
                    **_spline(axis.find("function")),
                }
        if translations:
            joint["translation_splines"] = translations
        bodies.append(
            {
                "name": name,
                "mass": _num(body, "mass"),
                "com": _vec(body.find("mass_center").text),
                "inertia_diag": [_num(body, f"inertia_{a}") for a in ("xx", "yy", "zz")],
                "inertia_offdiag": [_num(body, f"inertia_{a}") for a in ("xy", "xz", "yz")],
                "joint": joint,
            }
        )
    return bodies


def _path_point(point: ET.Element) -> dict:
    entry = {
        "name": point.get("name"),
        "kind": point.tag,
        "body": point.find("body").text.strip(),
        "location": _vec(point.find("location").text),
    }
    if point.tag == "ConditionalPathPoint":
        entry["active_range"] = _vec(point.find("range").text)
        entry["coordinate"] = point.find("coordinate").text.strip()
    if point.tag == "MovingPathPoint":
        entry["coordinate"] = point.find("x_coordinate").text.strip()
        entry["splines"] = {a: _spline(point.find(f"{a}_location")) for a in ("x", "y", "z")}
    return entry


def extract_muscles(root: ET.Element) -> list[dict]:
    """Thelen2003 muscle parameters and path points, in file order."""
    muscles = []
    for muscle in root.iter("Thelen2003Muscle"):
        shape = {
            key: float(muscle.find(key).text) if muscle.find(key) is not None else default
            for key, default in THELEN_DEFAULTS.items()
        }
        muscles.append(
            {
                "name": muscle.get("name"),
                "max_isometric_force": _num(muscle, "max_isometric_force"),
                "optimal_fiber_length": _num(muscle, "optimal_fiber_length"),
                "tendon_slack_length": _num(muscle, "tendon_slack_length"),
                "pennation_angle_at_optimal": _num(muscle, "pennation_angle_at_optimal"),
                "max_contraction_velocity": _num(muscle, "max_contraction_velocity"),
                "activation_time_constant": _num(muscle, "activation_time_constant"),
                "deactivation_time_constant": _num(muscle, "deactivation_time_constant"),
                "FmaxTendonStrain": _num(muscle, "FmaxTendonStrain"),
                **shape,
                "path": [_path_point(p) for p in muscle.find("GeometryPath/PathPointSet/objects")],
            }
        )
    return muscles


def extract_limits(root: ET.Element) -> list[dict]:
    """CoordinateLimitForce parameters (OpenSim units: stiffness N·m/deg, damping N·m·s/deg, limits deg)."""
    keys = ("upper_stiffness", "upper_limit", "lower_stiffness", "lower_limit", "damping", "transition")
    return [
        {
            "name": f.get("name"),
            "coordinate": f.find("coordinate").text.strip(),
            **{k: _num(f, k) for k in keys},
        }
        for f in root.iter("CoordinateLimitForce")
    ]


def extract_contact(root: ET.Element) -> dict:
    """Contact spheres and the Hunt-Crossley parameters (stiffness N/m, dissipation s/m)."""
    spheres = [
        {
            "name": s.get("name"),
            "body": s.find("body_name").text.strip(),
            "location": _vec(s.find("location").text),
            "radius": _num(s, "radius"),
        }
        for s in root.iter("ContactSphere")
    ]
    params = next(root.iter("HuntCrossleyForce_ContactParameters"))
    hunt_crossley = {
        k: _num(params, k) for k in ("stiffness", "dissipation", "static_friction", "dynamic_friction")
    }
    return {"spheres": spheres, "hunt_crossley": hunt_crossley}


def main(osim: Path = DEFAULT_OSIM) -> None:
    # OpenSim 3 files name some elements "HuntCrossleyForce::ContactParameters", which is not legal XML.
    text = osim.read_text(encoding="utf-8").replace("HuntCrossleyForce::", "HuntCrossleyForce_")
    root = ET.fromstring(text)
    model = root.find("Model")
    tables = {
        "source": {
            "file": osim.name,
            "origin": "stanfordnmbl/osim-rl osim/models/gait9dof18musc.osim (snapshot 610b95c)",
            "licence": "model credits: Creative Commons CC BY 3.0 (Delp 1990, Anderson & Pandy, Seth, Ong)",
            "extracted_by": "tools/extract_osim.py",
            "units": "m, kg, kg*m^2, rad, N; CoordinateLimitForce in OpenSim's per-degree units",
        },
        "gravity": _vec(model.find("gravity").text),
        "bodies": extract_bodies(model),
        "muscles": extract_muscles(model),
        "coordinate_limits": extract_limits(model),
        "contact": extract_contact(model),
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(tables, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OSIM)
