"""The form a multivector carries: which of its two null spaces it stands for (thesis sec. 2.8, Table 2.5).

An entity is given either by its inner-product null space, the points X with X . A = 0 (the thesis's *standard*
representation, IPNS), or by its outer-product null space, X ^ A = 0 (the *direct* representation, OPNS). The
two forms of one entity are duals of each other, so the coefficients alone do not say which is meant: a
multivector remembers it in :attr:`~cgalab.algebra.MultiVector.form`, an opaque tag that the engine carries
through the operations by the rules below and never reads itself (it stays metric-generic).

The tags are :data:`STANDARD`, :data:`DIRECT`, :data:`BOTH` (a null vector such as a conformal point: its
inner- and outer-product null spaces are the same point, so it is both forms at once, eq. 2.20) and ``None``
(unknown: a multivector built from coefficients, or the result of an operation that has no rule).

=================================  ===========================================================================
operation                          form of the result
=================================  ===========================================================================
a A, -A, A / a, ~A, <A>_k, A[i]    A's (scalar multiples, reverse, grade projection, batch entries: the same
                                   entity)
V X ~V (``sandwich``)              X's: a versor moves an entity, whatever the versor's own form
A B, one operand untagged          with an untagged even operand (a scalar, rotor, translator, motor: half
                                   of a sandwich V X ~V), the other's; with an untagged pseudoscalar the
                                   flipped form (A I and A I^-1 are the undual and the dual); else None
A B, both tagged                   None (a geometric product of two entities is no entity)
A ^ B                              :data:`OUTER`: standard ^ standard is standard (intersection, eq. 2.28),
                                   direct ^ direct direct (join, eq. 2.29); a null vector joins as a direct
                                   form (P1 ^ P2, eq. 2.34); a mixed wedge has none
A + B, A - B                       :data:`SUM`: the common form; a null vector adds as a standard form (a
                                   sphere of radius zero: P - r^2/2 einf, eq. 2.24)
``dual()``, ``undual()``           :data:`DUAL`: standard <-> direct, a null vector stays both
anything else                      None (contractions, the regressive product, exp, log, ...); the inverse
                                   follows from the operations it is computed with: a blade's, a scalar
                                   multiple of its reverse, keeps the form
=================================  ===========================================================================
"""

from __future__ import annotations

from cgalab.errors import ParameterError

STANDARD, DIRECT, BOTH = "standard", "direct", "both"
#: the tags a multivector may carry (besides None)
FORMS = (STANDARD, DIRECT, BOTH)

#: the form of A ^ B for the forms of A and B; pairs not listed give None
OUTER: dict[tuple[str | None, str | None], str] = {
    (STANDARD, STANDARD): STANDARD,
    (DIRECT, DIRECT): DIRECT,
    (BOTH, BOTH): DIRECT,
    (BOTH, DIRECT): DIRECT,
    (DIRECT, BOTH): DIRECT,
}
#: the form of A + B and A - B; pairs not listed give None
SUM: dict[tuple[str | None, str | None], str] = {
    (STANDARD, STANDARD): STANDARD,
    (DIRECT, DIRECT): DIRECT,
    (BOTH, BOTH): STANDARD,
    (BOTH, STANDARD): STANDARD,
    (STANDARD, BOTH): STANDARD,
}
#: the form of dual(A) and undual(A)
DUAL = {STANDARD: DIRECT, DIRECT: STANDARD, BOTH: BOTH, None: None}


def check(form: str | None) -> str | None:
    """``form``, validated: one of :data:`FORMS` or None."""
    if form is not None and form not in FORMS:
        raise ParameterError(f"form must be one of {FORMS} or None, got {form!r}")
    return form
