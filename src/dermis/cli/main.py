"""Entry point of the ``dermis`` command.

The CLI is thin: each command group (one module each) parses its options, calls the public API and
prints. Every mistake a user can make ends as one line on stderr and exit code 2.
"""

from __future__ import annotations

import sys
from importlib import import_module

import click

from dermis import __version__
from dermis.errors import DermisError

#: Command groups and commands, by the module that defines them (attribute ``command``, or
#: ``commands``, a sequence, for a module that defines several top-level commands).
COMMAND_MODULES = (
    "dermis.cli.bake",
    "dermis.cli.profile",
    "dermis.cli.sh",
    "dermis.cli.render",
    "dermis.cli.demo",
)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dermis")
def cli() -> None:
    """dermis: skin shading for real-time graphics.

    Distances are in mm, curvature in 1/mm, colours linear unless a format says sRGB.
    """


def _register_commands() -> None:
    for module_name in COMMAND_MODULES:
        module = import_module(module_name)
        for command in getattr(module, "commands", (module.command,)):
            cli.add_command(command)


_register_commands()


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 success, 2 bad input)."""
    try:
        cli.main(args=argv, prog_name="dermis", standalone_mode=False)
    except DermisError as error:
        click.echo(f"dermis: error: {error}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("dermis: aborted", err=True)
        return 130
    except click.ClickException as error:
        click.echo(f"dermis: error: {error.format_message()}", err=True)
        return 2
    except click.exceptions.Exit as exit_:
        return exit_.exit_code
    except BrokenPipeError:
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
