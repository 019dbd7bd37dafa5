"""Random requests against a live server: every answer is JSON (or the page and its files), the server keeps
answering, and the script file is always whole: the old text, or the text of a save that was answered 200.

The requests come from :func:`fuzzing.raw_request` (tests/fuzzing.py); ``benchmarks/fuzz.py --requests N``
sends many more.
"""

from __future__ import annotations

import json
import random
import time

import fuzzing
import pytest


@pytest.fixture
def server(raw_server):
    return raw_server


def check_answers(answers: list[tuple[int, str, bytes]], request: bytes) -> None:
    for status, content_type, body in answers:
        if content_type.startswith("application/json"):
            value = json.loads(body)
            assert status < 400 or value["error"]["message"], (status, body[:300], request[:300])
        else:  # the page, its bundle, the icon: only ever with success
            assert status in (200, 204), (status, content_type, request[:300])


def saved_source(request: bytes) -> str | None:
    """The source a save request sends, where it is one that could succeed."""
    head, _, body = request.partition(b"\r\n\r\n")
    if b" /api/save " not in head.split(b"\r\n")[0]:
        return None
    try:
        return json.loads(body.decode("utf-8", "surrogatepass")).get("source")
    except (ValueError, AttributeError, UnicodeError):
        return None


def test_random_requests_get_json_and_leave_the_file_whole(server):
    rng = random.Random(13)
    script = server.script
    expected = script.read_text()
    started, sent = time.perf_counter(), 0
    while time.perf_counter() - started < 6.0 and sent < 400:
        request = fuzzing.raw_request(rng, server.port, server.token)
        answers = fuzzing.exchange(server.port, request, timeout=5.0)
        sent += 1
        check_answers(answers, request)
        if any(status == 200 for status, _, _ in answers) and saved_source(request) is not None:
            expected = saved_source(request)
        assert script.read_text(encoding="utf-8") == expected, request[:300]
        if sent % 25 == 0:  # the server still answers a plain request
            good = fuzzing.exchange(server.port, (
                f"GET /api/script HTTP/1.1\r\nHost: 127.0.0.1:{server.port}\r\nX-Cgalab-Token: {server.token}\r\n"
                "Connection: close\r\n\r\n").encode())
            assert good[0][0] == 200 and json.loads(good[0][2])["source"] == expected
    assert sent >= 50
