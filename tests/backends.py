"""The fixture that runs a package's every test with the batches compiled (CGALAB_BACKEND=c) and interpreted:
tests/cga's and tests/fit's conftest.py import it (autouse there only, so the other tests run once)."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True, params=["c", "interpreted"])
def backend(request, monkeypatch):
    monkeypatch.setenv("CGALAB_BACKEND", request.param)
    return request.param
