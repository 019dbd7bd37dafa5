"""The metric-generic geometric-algebra engine (thesis sec. 2.3-2.7).

``Algebra(p, q, r)`` builds any Clifford algebra; :data:`G3`, :data:`P3` and :data:`CGA` are the three of
the thesis (Tables 2.2-2.4), :data:`C2` is CLUCalc's conic space. Multivectors are sparse and typed by their
blade sets; products run kernels generated per pair of types and cached.
"""

from cgalab.algebra.algebra import PRODUCTS, Algebra
from cgalab.algebra.bladeset import BladeSet
from cgalab.algebra.multivector import MultiVector

#: 3D Euclidean geometric algebra, 8 blades (thesis Table 2.2).
G3 = Algebra(3, name="G3")

#: 4D homogeneous (projective) algebra with e0^2 = 1, 16 blades (thesis Table 2.3, sec. 2.6).
P3 = Algebra(4, names=("e1", "e2", "e3", "e0"), name="P3")

#: 5D conformal algebra G(4,1) on e1, e2, e3, einf, e0 with einf = e- + e+, e0 = (e- - e+)/2
#: (thesis eq. 2.14, Table 2.4; CONVENTIONS.md).
CGA = Algebra.conformal(3, name="CGA")

#: CLUCalc's conic space C2 (C. Perwass, *Geometric Algebra with Applications in Engineering*, ch. 4, the
#: conic space; CLU's El2GA): G(6) Euclidean on e1 ... e6, a vector being the symmetric 3x3 matrix M of the
#: conic p^T M p = 0 as (M13, M23, M33/sqrt2, M11/sqrt2, M22/sqrt2, M12), so that X . Y = tr(M N)/2
#: (cgalab.clu.conics).
C2 = Algebra(6, name="C2")

__all__ = ["Algebra", "BladeSet", "C2", "CGA", "G3", "MultiVector", "P3", "PRODUCTS"]
