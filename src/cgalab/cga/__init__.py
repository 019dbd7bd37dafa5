"""The conformal model of 3D Euclidean space (thesis ch. 2-4, 5.1, 6.1).

Entities in both representations, their classification, versors, the embedded complex numbers, quaternions,
dual quaternions and Pluecker coordinates, and the inner-product measures, all batched (the constructors,
``down``, ``classify`` and ``dissect`` on dask arrays too: :mod:`cgalab.cga.lazy`, :func:`compute`).
"""

from cgalab.cga.basis import I3, TOLERANCE, E, I, dual, e0, e1, e2, e3, einf, undual
from cgalab.cga.classify import KINDS, Classification, classify, dissect
from cgalab.cga.dual_quaternions import (
    EPSILON,
    dual_number,
    from_dual_quaternion,
    from_matrix4,
    line_from_plucker,
    plucker,
    to_dual_quaternion,
    to_matrix4,
)
from cgalab.cga.entities import (
    circle,
    circle_through,
    direct,
    down,
    join,
    line,
    line_through,
    meet,
    plane,
    plane_through,
    point,
    point_pair,
    point_pair_of,
    sphere,
    sphere_through,
    standard,
)
from cgalab.cga.lazy import compute
from cgalab.cga.measures import (
    angle,
    distance,
    inside,
    plane_sphere_distance,
    side,
    signed_distance,
    sphere_product,
)
from cgalab.cga.quaternions import (
    complex_number,
    from_matrix,
    from_rotation,
    half_angle_quaternion,
    quaternion,
    rotation_between,
    slerp,
    to_complex,
    to_matrix,
    to_quaternion,
    to_rotation,
)
from cgalab.cga.versors import apply, axis_line, from_twist, interpolate, motor, rotor, screw, translator, twist

__all__ = [
    "E", "I", "I3", "KINDS", "TOLERANCE", "Classification", "circle", "circle_through", "classify", "compute", "direct",
    "dissect", "down", "dual", "e0", "e1", "e2", "e3", "einf", "join", "line", "line_through", "meet", "plane",
    "plane_through", "point", "point_pair", "point_pair_of", "sphere", "sphere_through", "standard", "undual",
    "EPSILON", "dual_number", "from_dual_quaternion", "from_matrix4", "line_from_plucker", "plucker",
    "to_dual_quaternion", "to_matrix4", "angle", "distance", "inside", "plane_sphere_distance", "side",
    "signed_distance", "sphere_product", "complex_number", "from_matrix", "from_rotation", "half_angle_quaternion",
    "quaternion", "rotation_between", "slerp", "to_complex", "to_matrix", "to_quaternion", "to_rotation", "apply",
    "axis_line", "from_twist", "interpolate", "motor", "rotor", "screw", "translator", "twist",
]
