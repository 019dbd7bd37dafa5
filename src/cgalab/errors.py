"""The error types of cgalab.

Every error that cgalab raises on bad input is a :class:`CGAError`, and is raised as one of its subclasses,
which also derive from the built-in exception a Python user would expect: ``ValueError`` for a value the
function does not accept (a shape mismatch, an unknown option, a degenerate configuration), ``TypeError`` for an
argument of the wrong type or a wrong set of arguments, ``KeyError`` for an unknown blade name,
``ZeroDivisionError`` for an element with no inverse. So ``except ValueError`` keeps working in code that does
not know cgalab, and ``except CGAError`` catches them all. (A script's errors are one kind,
:class:`cgalab.clu.ScriptError`: whatever went wrong, it carries the line and column.)
"""

from __future__ import annotations


def batch_entries(mask) -> str:
    """The text ' (k of n batch entries)' for a boolean mask of offending entries, or '' for a single entry."""
    import numpy as np

    return "" if np.ndim(mask) == 0 else f" ({int(np.sum(mask))} of {np.size(mask)} batch entries)"


class CGAError(Exception):
    """Base class of every error raised by cgalab on bad input."""


class OperandTypeError(CGAError, TypeError):
    """An argument of the wrong type, or the wrong set of arguments, as Python's ``TypeError``: a multivector where
    coordinates are expected, a string where a multivector is, two of three mutually exclusive arguments, a
    missing input of a compiled function, ``float()`` of a vector."""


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
    """An operation got an element of a grade it is not defined for (e.g. ``exp`` of a vector), or with blades
    outside those it takes (a multivector input of a compiled function beyond its declared blades)."""


class DegenerateError(CGAError, ValueError):
    """A geometric construction has no unique answer: coincident or collinear points, parallel planes, a zero axis,
    too few points for a fit, a point at infinity where a finite one is needed."""


class ImaginaryError(CGAError, ValueError):
    """A real result was asked for where the geometry is imaginary (e.g. the points of a non-meeting point pair; an
    inverse-kinematics target out of reach, where the spheres of the links do not meet)."""


class ParameterError(CGAError, ValueError):
    """An argument is not a value the function accepts: complex or non-numeric where real numbers are needed,
    non-finite coordinates, a parameter outside its range (a negative threshold, a non-positive number of
    iterations), or an option that is not one of those offered (an unknown method, backend or representation)."""


class NotSupportedError(CGAError, NotImplementedError):
    """cgalab does not provide the operation here: a symbolic logarithm outside the compiler, an operation that
    a code emitter has no form for."""


class MissingDependencyError(CGAError, ImportError):
    """A feature needs what is not installed: an optional package (anywidget for ``cgalab.show``), or the
    viewer's bundle, which ``make demo`` builds."""
