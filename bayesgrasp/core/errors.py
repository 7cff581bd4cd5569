"""Exception hierarchy shared by every bayesgrasp package.

Messages are one line, name the bad value and say what is allowed, so the command line can
print them as they are and exit with status 2.
"""


class BayesgraspError(Exception):
    """Base class of every error bayesgrasp raises on purpose."""


class InputError(BayesgraspError, ValueError):
    """A user-supplied value (argument, file, config field) is not allowed."""


class UnknownNameError(InputError, KeyError):
    """A name (object, policy, preset ...) is not registered; the message lists valid names."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class MissingExtraError(InputError, ModuleNotFoundError):
    """A command or module needs an optional extra that is not installed (``pip install
    'bayesgrasp[learn]'``, ``[ray]``): the command line says so in one line, exit status 2."""


class SimulationError(BayesgraspError, RuntimeError):
    """The simulation went unstable or could not be set up."""


def check_range(name: str, value: float, low: float, high: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and in ``[low, high]``, else raise InputError."""
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    u = f" {unit}" if unit else ""
    if not math.isfinite(v) or not (low <= v <= high):
        raise InputError(f"{name} must be in [{low:g}, {high:g}]{u}, got {value!r}")
    return v


def check_positive(name: str, value: float, unit: str = "") -> float:
    """Return ``value`` as float if it is finite and > 0, else raise InputError."""
    import math

    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    u = f" {unit}" if unit else ""
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{name} must be a finite number > 0{u}, got {value!r}")
    return v


def check_count(name: str, value, low: int = 1, high: int | None = None, why: str = "") -> int:
    """Return ``value`` if it is an integer in ``[low, high]``, else raise InputError.

    ``why`` says what the upper bound protects (a memory or time estimate); it ends the message."""
    if not (isinstance(value, int) and not isinstance(value, bool)) or value < low:
        raise InputError(f"{name} must be an integer >= {low}, got {value!r}")
    if high is not None and value > high:
        reason = f": {why}" if why else ""
        raise InputError(f"{name} must be at most {high}, got {value!r}{reason}")
    return value
