"""Every fitting test runs with the accumulation compiled and interpreted (CGALAB_BACKEND)."""

from __future__ import annotations

from backends import backend  # noqa: F401  (the shared autouse fixture, found by its name here)
