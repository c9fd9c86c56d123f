"""The one exception type for mistakes a user can make.

The CLI turns a :class:`DermisError` into a single line on stderr and exit code 2; anything else
is a bug in dermis and keeps its traceback.
"""


class DermisError(ValueError):
    """Invalid input that the user can fix: the message says what to change."""
