"""Exceptions of smc_mm.

Every error the library raises on purpose derives from :class:`SmcMmError`, and each
specific error also derives from the builtin that fits it, so ``except ValueError`` keeps
working for callers who do not know smc_mm.  Messages are one line: what was wrong, the
offending value, and what would be valid.  The CLI prints them as ``error: <message>``
and exits non-zero.
"""

from __future__ import annotations


class SmcMmError(Exception):
    """Base class of all smc_mm errors."""


class ConfigError(SmcMmError, ValueError):
    """A parameter, gain or scenario entry is invalid (bad value, unknown key, bad shape)."""


class ArgumentTypeError(ConfigError, TypeError):
    """A library call got an argument of the wrong type (a string for a number, ``None``, ...).

    The message names the argument, what it got and what would be valid.  Both a ``TypeError``
    (what Python itself raises for a wrong type) and a :class:`ConfigError` (so a
    ``ValueError``): code that caught ``ConfigError`` for a bad argument keeps working.
    """


class ScenarioFileError(SmcMmError, ValueError):
    """A scenario file is missing or is not valid TOML."""


class UrdfError(SmcMmError, ValueError):
    """A URDF file is missing, unreadable or not a valid robot description."""


class FrameError(SmcMmError, KeyError):
    """A frame name does not exist in the model (the message lists the frames that do)."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it a plain line
        return str(self.args[0]) if self.args else ""


class UnreachableError(SmcMmError, ValueError):
    """An end-effector target is outside the arm's workspace (names the time and distance)."""


class SimulationDivergedError(SmcMmError, RuntimeError):
    """The simulated state became non-finite or ran away (names the time)."""


class ResultFileError(SmcMmError, OSError, ValueError):
    """A result or output file cannot be read or written (missing, damaged, unknown format).

    An ``OSError`` (the file cannot be read or written) and a ``ValueError`` (its content is
    invalid: a header field of the wrong type, a NaN where a finite value must be, ...), so both
    ``except OSError`` and ``except ValueError`` keep working.
    """


class ViewerError(SmcMmError, RuntimeError):
    """The meshcat viewer could not be started or fed (port busy, meshcat missing, ...)."""


class OutputFolderError(ResultFileError):
    """An output folder cannot be used: not a folder, or a folder smc_mm did not write."""
