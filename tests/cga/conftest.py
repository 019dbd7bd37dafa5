"""Every conformal-model test runs with batches compiled (CGALAB_BACKEND=c) and interpreted."""

from __future__ import annotations

from backends import backend  # noqa: F401  (the shared autouse fixture, found by its name here)
