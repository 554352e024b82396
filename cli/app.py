"""The ``gaitsim`` command: one Typer app, one module per command group.

Every user-facing failure is a :class:`gaitsim.errors.GaitsimError` raised somewhere in the library;
:class:`GaitsimGroup` turns it into a one-line message and a non-zero exit code, so no command ever
shows a traceback for bad input (set ``GAITSIM_DEBUG=1`` to see one anyway).
"""

from __future__ import annotations

import os
import sys
import warnings
from typing import Annotated

import click
import typer
from typer.core import TyperGroup

import gaitsim
from gaitsim.errors import GaitsimError

EXIT_USER_ERROR = 2
EXIT_INTERNAL_ERROR = 3


# Help, exit and usage errors pass through; Typer >= 0.2x raises its own (vendored click) classes for them.
_CLICK_FLOW: tuple[type[BaseException], ...] = (
    click.exceptions.Exit,
    click.exceptions.Abort,
    click.ClickException,
    typer.Exit,
    typer.Abort,
)
try:
    from typer._click.exceptions import ClickException as _TyperClickException

    _CLICK_FLOW += (_TyperClickException,)
except ImportError:  # older Typer uses click's classes, already listed
    pass


class GaitsimGroup(TyperGroup):
    """Top-level group that reports library errors as one line on stderr."""

    def invoke(self, ctx: click.Context):  # noqa: D102
        try:
            return super().invoke(ctx)
        except _CLICK_FLOW:
            raise
        except GaitsimError as exc:
            _fail(str(exc), EXIT_USER_ERROR)
        except OSError as exc:
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            _fail(f"{where}{exc.strerror or exc}", EXIT_USER_ERROR)
        except Exception as exc:  # a bug, not bad input: still one line unless debugging
            if os.environ.get("GAITSIM_DEBUG"):
                raise
            _fail(
                f"internal error: {type(exc).__name__}: {exc} (GAITSIM_DEBUG=1 shows the traceback)",
                EXIT_INTERNAL_ERROR,
            )


def _fail(message: str, code: int) -> None:
    typer.echo(f"gaitsim: error: {message.splitlines()[0] if message else ''}", err=True)
    raise typer.Exit(code)


app = typer.Typer(
    cls=GaitsimGroup,
    help="Predictive simulation of human walking for clinical gait analysis.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"gaitsim {gaitsim.__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version_callback, is_eager=True, help="Show the version."),
    ] = False,
) -> None:
    """Predictive simulation of human walking for clinical gait analysis."""
    warnings.showwarning = _one_line_warning


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Library warnings reach the user as one line, like errors."""
    typer.echo(f"gaitsim: warning: {str(message).splitlines()[0]}", err=True)


def _register_commands() -> None:
    # Each module owns one command group and adds itself to ``app``.
    from gaitsim_cli import (
        batch_cmd,
        data_cmd,
        model_cmd,
        quality_cmd,
        report_cmd,
        robustness_cmd,
        simulate_cmd,
    )

    for module in (model_cmd, simulate_cmd, batch_cmd, robustness_cmd, quality_cmd, data_cmd, report_cmd):
        module.register(app)


_register_commands()


def main() -> None:
    """Console-script entry point."""
    sys.exit(app())
