"""The error types of cgalab.

Every error that cgalab raises on bad input is a :class:`CGAError`. The subclasses also derive from the
built-in exception a Python user would expect (``KeyError`` for an unknown blade name, ``ValueError`` for a
shape mismatch, ...), so ``except ValueError`` keeps working in code that does not know cgalab.
"""

from __future__ import annotations


def batch_entries(mask) -> str:
    """The text ' (k of n batch entries)' for a boolean mask of offending entries, or '' for a single entry."""
    import numpy as np

    return "" if np.ndim(mask) == 0 else f" ({int(np.sum(mask))} of {np.size(mask)} batch entries)"


class CGAError(Exception):
    """Base class of every error raised by cgalab on bad input."""


class AlgebraMismatchError(CGAError, TypeError):
    """Two operands belong to different algebras (e.g. a G3 vector times a CGA point)."""


class UnknownBladeError(CGAError, KeyError):
    """A blade name does not name a blade of the algebra (e.g. ``'e4'`` in G3, or ``'e1^e1'``)."""

    def __str__(self) -> str:  # KeyError would print the message with quotes around it
        return str(self.args[0]) if self.args else ""


class BatchShapeError(CGAError, ValueError):
    """The batch shapes of two operands do not broadcast, or an array has the wrong trailing size."""


class NotInvertibleError(CGAError, ZeroDivisionError):
    """An element has no inverse (a null vector such as ``einf``, a zero divisor, a degenerate pseudoscalar)."""


class GradeError(CGAError, ValueError):
    """An operation got an element of a grade it is not defined for (e.g. ``exp`` of a vector)."""


class DegenerateError(CGAError, ValueError):
    """A geometric construction has no unique answer: coincident or collinear points, parallel planes, a zero axis."""


class ImaginaryError(CGAError, ValueError):
    """A real result was asked for where the geometry is imaginary (e.g. the points of a non-meeting point pair)."""


class ParameterError(CGAError, ValueError):
    """An argument is not a value the function accepts: complex or non-numeric where real numbers are needed, or a
    parameter outside its range (a negative threshold, a non-positive number of iterations)."""
