"""Entry point of the ``dermis`` command.

The CLI is thin: each command group (one module each) parses its options, calls the public API and
prints. Every mistake a user can make ends as one line on stderr and exit code 2.

Start-up is kept short: a command's module is imported only when that command runs or shows its
help, and the command modules import their heavy dependencies (NumPy, Numba, SciPy, the renderer)
inside the command functions, so ``dermis --help`` or ``dermis bake --help`` loads none of them.
How the process treats its output streams and signals is in :mod:`dermis.cli.process`.
"""

from __future__ import annotations

import errno
import sys
import warnings
from importlib import import_module

import click

from dermis.cli.process import (
    Interrupted,
    StdoutUnwritable,
    end_process,
    guarded_stdout,
    one_line,
    signals_as_exceptions,
)
from dermis.errors import DermisError

#: Top-level commands, as ``module:attribute`` of the click command that implements each.
COMMANDS = {
    "bake": "dermis.cli.bake:command",
    "compare": "dermis.cli.render:compare_command",
    "demo": "dermis.cli.demo:command",
    "profile": "dermis.cli.profile:command",
    "render": "dermis.cli.render:command",
    "sh": "dermis.cli.sh:command",
    "view": "dermis.cli.view:command",
}

#: OSError numbers that describe the user's files or machine (one line, exit 2), not a bug.
_USER_ERRNOS = frozenset(
    {
        errno.EACCES,
        errno.EDQUOT,
        errno.EEXIST,
        errno.EFBIG,
        errno.EISDIR,
        errno.ELOOP,
        errno.EMFILE,
        errno.ENAMETOOLONG,
        errno.ENOENT,
        errno.ENOSPC,
        errno.ENOTDIR,
        errno.EPERM,
        errno.EROFS,
        errno.ETXTBSY,
        errno.EXDEV,
    }
)


class LazyGroup(click.Group):
    """A click group whose subcommands are imported on first use (see :data:`COMMANDS`)."""

    def __init__(self, *args, lazy_commands: dict[str, str], **kwargs):
        super().__init__(*args, **kwargs)
        self.lazy_commands = dict(lazy_commands)

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*self.commands, *self.lazy_commands})

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in self.commands and cmd_name in self.lazy_commands:
            module_name, _, attribute = self.lazy_commands[cmd_name].partition(":")
            self.add_command(getattr(import_module(module_name), attribute), cmd_name)
        return self.commands.get(cmd_name)

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except EOFError:
            # click reads EOFError as "the user closed the prompt"; no dermis command prompts, so
            # it comes from a reader that met the end of a file too early.
            raise DermisError("an input file ended before its data did (empty or truncated file)") from None


@click.group(
    cls=LazyGroup,
    lazy_commands=COMMANDS,
    context_settings={"help_option_names": ["-h", "--help"]},
)
@click.version_option(package_name="dermis", prog_name="dermis")
def cli() -> None:
    """dermis: skin shading for real-time graphics.

    Distances are in mm, curvature in 1/mm, colours linear unless a format says sRGB.
    """


def _error(text: str) -> None:
    try:
        click.echo(f"dermis: {one_line(text)}", err=True)
    except (OSError, ValueError):
        pass  # stderr is gone too: the exit code is all that is left


def _usage_error(error: click.UsageError) -> str:
    command = error.ctx.command_path if error.ctx is not None else "dermis"
    if isinstance(error, click.exceptions.NoArgsIsHelpError):
        return f"no command given; run '{command} --help' to see the commands"
    return f"error: {error.format_message()} (see '{command} --help')"


def _run(argv: list[str] | None) -> int:
    try:
        with guarded_stdout():
            cli.main(args=argv, prog_name="dermis", standalone_mode=False)
    except DermisError as error:
        _error(f"error: {error}")
        return 2
    except click.UsageError as error:
        _error(_usage_error(error))
        return 2
    except click.exceptions.Abort:
        _error("aborted")
        return 130
    except click.ClickException as error:
        _error(f"error: {error.format_message()}")
        return 2
    except click.exceptions.Exit as exit_:
        return exit_.exit_code
    except StdoutUnwritable as error:
        _error(f"error: cannot write to standard output: {error}")
        return 2
    except MemoryError:
        _error("error: not enough memory for this job; make it smaller (e.g. a smaller --size)")
        return 2
    except OSError as error:
        if error.errno not in _USER_ERRNOS:
            raise
        where = f"{error.filename}: " if error.filename is not None else ""
        _error(f"error: {where}{error.strerror or error}")
        return 2
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 success, 2 bad input, 128 + signal when stopped).

    Parameters
    ----------
    argv : list of str, optional
        Arguments after ``dermis``; None (the console script) reads ``sys.argv`` and, after an
        interruption, ends the process directly (see :func:`dermis.cli.process.end_process`).
    """
    try:
        with signals_as_exceptions(), warnings.catch_warnings():
            if not sys.warnoptions:  # unless -W or PYTHONWARNINGS asks for them
                # NumPy's floating-point RuntimeWarnings and the like are not messages for a user.
                warnings.simplefilter("ignore")
            return _run(argv)
    except Interrupted as stop:
        _error(stop.word)
        if argv is None:
            end_process(stop.exit_code)
        return stop.exit_code


if __name__ == "__main__":
    sys.exit(main())
