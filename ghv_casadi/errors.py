"""Exception types of ghv_casadi.

Every error a user can provoke with bad input derives from :class:`GHVInputError` (a
``ValueError``), carries a one-line message naming the offending parameter and its valid range,
and is turned by the CLI into exit code 2 without a traceback.
"""


class GHVInputError(ValueError):
    """Bad input: an unknown name, a wrong shape, a NaN, a value outside its valid range."""


class DataFileError(GHVInputError):
    """A malformed vehicle data file; the message names the file and the key."""

    def __init__(self, path, key, reason):
        self.path, self.key, self.reason = str(path), key, reason
        super().__init__(f"{path}: key '{key}': {reason}")


class VehicleOptionError(GHVInputError):
    """A vehicle builder refused the value of one of its options; ``option`` names it."""

    def __init__(self, option, reason):
        self.option, self.reason = option, reason
        super().__init__(f"{option}: {reason}")


class GHVDeprecationWarning(FutureWarning):
    """A former spelling (a file key, an option) that still works and will be removed: the message
    names its new spelling.  A ``FutureWarning``, so users see it by default."""
