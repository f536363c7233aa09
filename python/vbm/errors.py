"""The exceptions vbm raises. Each carries vbm's own message: the file and line, the
configuration key, the cell or the value that was wrong, and what to do about it; an error
in one host cell also carries it as ``cell``. The class of each error kind comes from the
library's one list of kinds (``vbm._vbm.error_kinds()``), as the C status codes do."""


class VbmError(Exception):
    """Base class of every vbm error."""


class ConfigError(VbmError, ValueError):
    """The configuration or case has problems (unknown or missing keys, values out of range)."""


class ParseError(VbmError, ValueError):
    """A file could not be parsed (an airfoil table: the file and line are in the message)."""


class IoError(VbmError, OSError):
    """A file could not be read or written."""


class InputError(VbmError, ValueError):
    """A value is invalid: a NaN velocity, a bad time step, a body rate that is not finite."""


class SizeError(VbmError, ValueError):
    """An array has the wrong number of values for the cells given."""


class OrderError(VbmError, RuntimeError):
    """A call came out of order, e.g. compute_sources before set_cells."""


class RangeError(VbmError, IndexError):
    """An index is out of range, e.g. a rotor that does not exist."""


class DivergedError(VbmError, ArithmeticError):
    """An iteration diverged (inflow, flap equations in a time step, the flow solver)."""


class InternalError(VbmError, RuntimeError):
    """A bug in vbm, caught before it crossed into Python: please report it."""


class SystemError(VbmError, RuntimeError):  # noqa: A001 - vbm's own kind, not the builtin
    """The system refused (threads, memory)."""


__all__ = [
    "VbmError",
    "ConfigError",
    "ParseError",
    "IoError",
    "InputError",
    "SizeError",
    "OrderError",
    "RangeError",
    "DivergedError",
    "InternalError",
    "SystemError",
]
