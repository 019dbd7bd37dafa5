"""cgalab: Conformal Geometric Algebra for computer graphics and robotics.

The layers, lowest first: :mod:`cgalab.algebra` (the metric-generic engine), :mod:`cgalab.cga` (the
conformal model) and :mod:`cgalab.compiler` (``cgalab.compile``), then the applications :mod:`cgalab.fit` and
:mod:`cgalab.kinematics`. Importing cgalab builds no
kernels and reads no files; kernels are generated on first use and cached.
"""

from cgalab.algebra import CGA, G3, P3, Algebra, MultiVector
from cgalab.compiler import compile
from cgalab.compiler.threads import threads
from cgalab.errors import (
    AlgebraMismatchError,
    BatchShapeError,
    CGAError,
    DegenerateError,
    GradeError,
    ImaginaryError,
    NotInvertibleError,
    UnknownBladeError,
)

__version__ = "0.1.0"


def show(what, q=None, *, width: int = 640, height: int = 420, representation: str | None = None):
    """Draw a scene, a script's result or multivectors inline in Jupyter (:func:`cgalab.viewer.widget.show`),
    each multivector in the form it carries unless ``representation`` ("IPNS" or "OPNS") says otherwise; or a
    robot (a :class:`~cgalab.kinematics.Chain`) at joint values ``q``."""
    from cgalab.viewer.widget import show as show_

    return show_(what, q, width=width, height=height, representation=representation)


__all__ = [
    "CGA",
    "G3",
    "P3",
    "Algebra",
    "AlgebraMismatchError",
    "BatchShapeError",
    "CGAError",
    "DegenerateError",
    "GradeError",
    "ImaginaryError",
    "MultiVector",
    "NotInvertibleError",
    "UnknownBladeError",
    "compile",
    "threads",
    "show",
]
