"""How the ``dermis`` process behaves around a command: its output streams, signals and messages.

* **Standard output that goes away.** A reader that stops early (``dermis profile list | head -1``)
  closes the pipe; the command still finishes its work (files are written), the rest of its output
  is dropped, and the exit code is 0. Standard output that cannot take data (a full disk,
  ``> /dev/full``) is one line on stderr and exit code 2. A closed standard output (``>&-``) is
  treated like a closed pipe.
* **Signals.** SIGINT and SIGTERM both unwind the command as an exception, so that every
  ``finally`` and temporary-file clean-up runs, then the process says so in one line and exits
  with 128 + the signal number (130, 143).
* **One line.** Every message the CLI prints about a failure is a single line: control characters
  and line breaks in echoed paths and values are escaped.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import unicodedata
from contextlib import contextmanager

#: Signals handled like Ctrl-C, with the word the one-line message uses.
HANDLED_SIGNALS: dict[int, str] = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated"}


#: Unicode categories escaped in messages: controls, format characters, surrogates (undecodable
#: bytes of a file name), private and unassigned code points, line and paragraph separators.
_ESCAPED_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"})


class Interrupted(BaseException):  # noqa: N818 (a signal, not an error)
    """Raised in the main thread when SIGINT or SIGTERM arrives; ``exit_code`` is 128 + signal."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def word(self) -> str:
        return HANDLED_SIGNALS.get(self.signum, "stopped")


class StdoutUnwritable(Exception):
    """Standard output refused data for a reason other than a closed reader (e.g. no space left)."""

    def __init__(self, error: OSError):
        super().__init__(error.strerror or str(error))
        self.error = error


def is_standard_output(path) -> bool:
    """Whether ``path`` is the file, pipe or terminal that standard output already is (``-o
    /dev/stdout``): messages then go to stderr, so that the stream carries the written file alone."""
    try:
        return os.path.samestat(os.stat(path), os.fstat(sys.stdout.fileno()))
    except (OSError, ValueError, AttributeError):  # no such path, or a stdout without a descriptor
        return False


def one_line(text: object) -> str:
    """``str(text)`` (a message, a path) with line breaks and other control or format characters
    escaped (``\\n``, ``\\x1b``)."""
    out = []
    for char in str(text):
        if unicodedata.category(char) in _ESCAPED_CATEGORIES:
            out.append(char.encode("unicode_escape", "backslashreplace").decode("ascii"))
        else:
            out.append(char)
    return "".join(out)


def _silence_descriptor(stream) -> None:
    """Point the descriptor under ``stream`` at /dev/null, so that the interpreter's last flush at
    exit cannot fail again (and print "Exception ignored ... BrokenPipeError")."""
    try:
        descriptor = stream.fileno()
    except (AttributeError, OSError, ValueError):
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        return
    try:
        os.dup2(null, descriptor)
    except OSError:
        pass
    finally:
        os.close(null)


class GuardedStdout:
    """A text stream in front of standard output that turns its failures into the rules above."""

    def __init__(self, stream):
        self._stream = stream
        self.reader_gone = stream is None

    def _failed(self, error: OSError):
        _silence_descriptor(self._stream)
        if isinstance(error, BrokenPipeError):
            self.reader_gone = True
            return
        raise StdoutUnwritable(error) from None

    def write(self, text):
        if self.reader_gone:
            return len(text)
        try:
            return self._stream.write(text)
        except OSError as error:
            self._failed(error)
            return len(text)

    def flush(self) -> None:
        if self.reader_gone:
            return
        try:
            self._stream.flush()
        except OSError as error:
            self._failed(error)

    def isatty(self) -> bool:
        return not self.reader_gone and self._stream.isatty()

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextmanager
def guarded_stdout():
    """Replace ``sys.stdout`` by a :class:`GuardedStdout` while the block runs; yields it."""
    original = sys.stdout
    guard = GuardedStdout(original)
    sys.stdout = guard
    try:
        yield guard
        guard.flush()
    finally:
        sys.stdout = original


@contextmanager
def signals_as_exceptions():
    """Raise :class:`Interrupted` in the main thread on SIGINT or SIGTERM while the block runs.

    A second signal while the first one is unwinding ends the process at once.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def handler(signum, frame):
        if pending:
            os._exit(128 + signum)
        pending.append(signum)
        raise Interrupted(signum)

    previous = {number: signal.signal(number, handler) for number in HANDLED_SIGNALS}
    try:
        yield
    finally:
        for number, action in previous.items():
            signal.signal(number, action)


def end_process(code: int) -> None:
    """Flush both streams and leave now, without the interpreter's shutdown.

    Used after an interruption: the command has already unwound and cleaned up; what is left are
    native worker threads (the GL driver's, Numba's) that the interpreter's shutdown could tear
    down mid-task (a rare SIGABRT at exit).
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    os._exit(code)
