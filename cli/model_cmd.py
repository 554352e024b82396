"""``gaitsim model``: what the musculoskeletal model is (info), its OpenSim validation table, its MJCF."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

model_app = typer.Typer(
    help="The gait9dof18musc model in MuJoCo: parameters, moment arms, MJCF.", no_args_is_help=True
)

WeaknessOption = Annotated[
    list[str] | None,
    typer.Option(
        "--weakness",
        "-w",
        help="NAME=FACTOR on max isometric force, e.g. SOL=0.6 (both legs) or gastroc_l=0.8; repeatable.",
    ),
]
TimestepOption = Annotated[float | None, typer.Option("--timestep", help="Integration step in s.")]


def _model(weakness: list[str] | None, timestep: float | None = None):
    from gaitsim.model import build_model, parse_weakness

    return build_model(parse_weakness(weakness or []), timestep=timestep)


def _info(gm) -> dict:
    """Model summary as plain data (SI units; angles of the model in OpenSim signs)."""
    model = gm.model
    return {
        "dof": int(model.nv),
        "coordinates": list(gm.qpos_adr),
        "total_mass_kg": gm.body_mass,
        "body_weight_N": gm.body_weight,
        "timestep_s": float(model.opt.timestep),
        "integrator": "implicitfast",
        "muscles": [
            {
                "name": m.name,
                "fmax_N": m.fmax,
                "fmax_nominal_N": m.fmax_nominal,
                "lopt_m": m.lopt,
                "lslack_m": m.lslack,
                "vmax_lopt_per_s": m.vmax,
                "pennation_rad": m.pennation,
            }
            for m in gm.muscles
        ],
    }


@model_app.command("info")
def info(
    weakness: WeaknessOption = None,
    timestep: TimestepOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print as JSON.")] = False,
) -> None:
    """Print DoF, total mass, timestep and every muscle's parameters."""
    summary = _info(_model(weakness, timestep))
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    typer.echo(
        f"gait9dof18musc in MuJoCo: {summary['dof']} DoF ({', '.join(summary['coordinates'])}), "
        f"{len(summary['muscles'])} muscles"
    )
    typer.echo(f"total mass {summary['total_mass_kg']:.3f} kg (weight {summary['body_weight_N']:.1f} N)")
    typer.echo(f"timestep {summary['timestep_s'] * 1000:g} ms, integrator {summary['integrator']}")
    typer.echo(
        f"{'muscle':14s} {'Fmax N':>9s} {'nominal':>9s} {'Lopt m':>7s} {'Lslack m':>8s} "
        f"{'vmax Lopt/s':>11s} {'penn deg':>8s}"
    )
    for m in summary["muscles"]:
        typer.echo(
            f"{m['name']:14s} {m['fmax_N']:9.1f} {m['fmax_nominal_N']:9.1f} {m['lopt_m']:7.3f} "
            f"{m['lslack_m']:8.3f} {m['vmax_lopt_per_s']:11.1f} {m['pennation_rad'] * 57.29577951308232:8.1f}"
        )


@model_app.command("moment-arms")
def moment_arms(
    output: Annotated[Path, typer.Option("-o", "--output", help="CSV file to write.")],
) -> None:
    """Write MTU lengths and moment arms (m, OpenSim signs) on the OpenSim reference grid and columns."""
    from gaitsim.model.moment_arms import write_moment_arm_csv

    rows = write_moment_arm_csv(_model(None), output)
    typer.echo(f"wrote {output} ({rows} rows)")


@model_app.command("mjcf")
def mjcf(
    output: Annotated[Path, typer.Option("-o", "--output", help="MJCF (XML) file to write.")],
    weakness: WeaknessOption = None,
    timestep: TimestepOption = None,
) -> None:
    """Write the generated MuJoCo model (MJCF) for viewing or use outside gaitsim."""
    from gaitsim.atomic import write_text_atomic

    write_text_atomic(output, _model(weakness, timestep).mjcf)
    typer.echo(f"wrote {output}")


def register(app: typer.Typer) -> None:
    """Add the ``model`` command group to the top-level app."""
    app.add_typer(model_app, name="model")
