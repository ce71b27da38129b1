"""The one exception type for user mistakes."""


class UsageError(Exception):
    """A user mistake (bad flag, unknown name, unwritable output).

    The CLIs print the message as one line and exit with status 2; anything else that escapes is a
    bug and ends with a traceback and status 1.
    """
