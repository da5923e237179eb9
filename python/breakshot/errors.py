"""errors.py — the exceptions of the breakshot package.

Every failure of the library is a breakshot.Error carrying the library's status name (`status`:
"input", "nomem", "io", "limit", "unsupported") and its message; where the message points at a
place in a file ("FILE:LINE:COL: what is wrong") `file`, `line` and `col` hold it (else None).
Each kind is also the built-in exception a Python caller would catch for it:

    Error
    +-- InputError (ValueError)          bad input: a def out of range, a ball the scene lacks
    |   +-- SceneError                   a bad scene file or YAML text
    |   +-- TrajectoryError              a bad trajectory CSV or key array
    +-- FileError (OSError)              a file that cannot be read or written
    +-- OutOfMemory (MemoryError)        memory ran out inside the library
    +-- LimitError                       a limit stopped the work (the simulator's event cap:
    |                                    .trajectory holds what was simulated; an image larger
    |                                    than the machine's memory)
    +-- UnsupportedError (NotImplementedError)
    +-- CancelledError                   the caller stopped the work (bs_render_def.cancel)
"""
import re

_PLACE = re.compile(r"^(.+?):(\d+):(\d+): ")


class Error(Exception):
    """A failure reported by libbreakshot."""

    status = None

    def __init__(self, message):
        Exception.__init__(self, message)
        self.message = message
        m = _PLACE.match(message)
        self.file = m.group(1) if m else None
        self.line = int(m.group(2)) if m else None
        self.col = int(m.group(3)) if m else None

    def __str__(self):
        return self.message


class InputError(Error, ValueError):
    status = "input"


class SceneError(InputError):
    pass


class TrajectoryError(InputError):
    pass


class FileError(Error, OSError):
    status = "io"

    def __init__(self, message):  # OSError's own constructor would read (errno, strerror)
        Error.__init__(self, message)


class OutOfMemory(Error, MemoryError):
    status = "nomem"


class LimitError(Error):
    status = "limit"
    trajectory = None


class UnsupportedError(Error, NotImplementedError):
    status = "unsupported"


class CancelledError(Error):
    status = "cancelled"


_BY_STATUS = {"input": InputError, "io": FileError, "nomem": OutOfMemory, "limit": LimitError,
              "unsupported": UnsupportedError, "cancelled": CancelledError}


def error_from_status(status, message, kind=None, **extra):
    cls = _BY_STATUS.get(status, Error)
    if cls is InputError and kind == "scene":
        cls = SceneError
    elif cls is InputError and kind == "trajectory":
        cls = TrajectoryError
    e = cls(message)
    e.status = status
    for k, v in extra.items():
        setattr(e, k, v)
    return e
