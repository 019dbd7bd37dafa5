"""The viewer tests' client: one JSON call to a running server (tests/viewer)."""

from __future__ import annotations

import json
import urllib.error
import urllib.request


def call(server, path, body=None, token=True, raw=None):
    """(status, JSON answer) of a GET (no body) or a POST (``body`` as JSON, or ``raw`` bytes)."""
    headers = {"Content-Type": "application/json"}
    if token:
        headers["X-Cgalab-Token"] = server.token
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    request = urllib.request.Request(f"{server.origin}{path}", data=data, headers=headers)
    try:
        with urllib.request.urlopen(request, timeout=20) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read())
