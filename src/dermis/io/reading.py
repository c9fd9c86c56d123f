"""Reading a user's input file whole, with the errors a user can fix turned into DermisError."""

from __future__ import annotations

from pathlib import Path

from dermis.errors import DermisError


def read_input_bytes(path, what: str) -> bytes:
    """The bytes of ``path``; ``what`` names the file in messages (e.g. ``"texture file"``).

    Raises
    ------
    DermisError
        If the file is missing, is a folder, or cannot be read.
    """
    path = Path(path)
    try:
        return path.read_bytes()
    except FileNotFoundError:
        raise DermisError(f"{what} not found: {path}") from None
    except IsADirectoryError:
        raise DermisError(f"{path} is a folder, not a {what}") from None
    except OSError as error:
        raise DermisError(f"cannot read {path}: {error.strerror}") from None


def read_input_text(path, what: str) -> str:
    """The UTF-8 text of ``path``, with the same errors as :func:`read_input_bytes`."""
    try:
        return read_input_bytes(path, what).decode("utf-8")
    except UnicodeDecodeError:
        raise DermisError(f"{path} is not a UTF-8 text {what}") from None
