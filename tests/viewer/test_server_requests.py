"""The viewer's server answers every request with JSON, malformed ones included, on real sockets.

Bodies of the wrong shape, bad tokens, bad framing (no, a negative or a non-numeric ``Content-Length``, chunked,
oversize), a foreign ``Host`` and connections that stall each get a JSON error (or, for a stalled connection, a
close), and the server goes on answering afterwards.
"""

from __future__ import annotations

import json
import socket
import threading
import time

import fuzzing
import pytest

from cgalab.viewer import server as server_module


@pytest.fixture
def server(raw_server):
    return raw_server


def exchange(server, data: bytes, wait: float = 5.0) -> list[tuple[int, dict]]:
    """Send raw bytes, then read answers until the server closes: a list of (status, JSON body)."""
    return [(status, json.loads(body)) for status, _, body in fuzzing.exchange(server.port, data, wait)]


def request(server, method: str = "POST", path: str = "/api/run", body: bytes = b"", headers: dict | None = None,
            host: str | None = None, token: bool | str = True) -> bytes:
    """The bytes of one request; ``headers`` replace the defaults (a value None leaves a header out)."""
    fields = {"Host": host or f"127.0.0.1:{server.port}", "Content-Type": "application/json",
              "X-Cgalab-Token": server.token if token is True else (token or None),
              "Content-Length": str(len(body)) if method == "POST" else None}
    fields.update(headers or {})
    lines = [f"{method} {path} HTTP/1.1"] + [f"{k}: {v}" for k, v in fields.items() if v is not None]
    return "\r\n".join(lines).encode("utf-8") + b"\r\n\r\n" + body


def one(server, data: bytes) -> tuple[int, dict]:
    """The single answer to ``data``; the server must answer once and then close or wait."""
    answers = exchange(server, data)
    assert len(answers) == 1, answers
    return answers[0]


def still_answers(server) -> None:
    status, answer = one(server, request(server, body=json.dumps({"source": "?a = 1;"}).encode()))
    assert status == 200 and answer["prints"] == [["a", "1"]]


BAD_BODIES = [b"[1,2]", b'"abc"', b"12", b"null", b"{", b"\xff\xfe", b"", b"{}", b'{"source": 5}',
              b'{"source": null}', b'{"source": ["?a=1;"]}', b'{"source": "x\\ud800"}',
              b'{"source": "?a=1;", "inputs": [1]}', b'{"source": "?a=1;", "inputs": {"a": "b"}}',
              b'{"source": "?a=1;", "inputs": {"a": true}}', b'{"source": "?a=1;", "inputs": {"a": NaN}}',
              b'{"source": "?a=1;", "inputs": {"a": 1e400}}',
              b'{"source": "?a=1;", "inputs": {"a": 1' + b"0" * 400 + b"}}",
              b'{"source": "?a=1;", "inputs": {"a": 1' + b"0" * 5000 + b"}}",
              b'{"source": "?a=1;", "time": "now"}', b'{"source": "?a=1;", "time": Infinity}',
              b'{"source": "?a=1;", "time": -1e999}', b'{"source": "?a=1;", "time": null}']


@pytest.mark.parametrize("route", ["/api/run", "/api/kernel", "/api/save"])
def test_every_bad_body_shape_is_a_400_with_a_message(server, route):
    original = server.script.read_text()
    for body in BAD_BODIES:
        status, answer = one(server, request(server, path=route, body=body))
        assert status == 400 and answer["error"]["message"], body
    assert server.script.read_text() == original
    still_answers(server)


def test_a_non_ascii_token_is_refused_not_a_crash(server):
    for token in ["é", "\u20ac\u20ac", "x" * 32]:
        status, answer = one(server, request(server, token=token))
        assert status == 403 and "token" in answer["error"]["message"]
    status, answer = one(server, request(server, "GET", "/?token=%C3%A9%F0%9F%98%80"))
    assert status == 403 and "token" in answer["error"]["message"]
    status, _ = one(server, request(server, "GET", "/api/script", headers={"X-Cgalab-Token": "\u00ff" * 32}))
    assert status == 403
    still_answers(server)


@pytest.mark.parametrize("length, status", [(None, 411), ("-1", 400), ("abc", 400), ("1e3", 400), ("0x10", 400),
                                            ("", 400), ("\u00b2", 400)])
def test_a_missing_negative_or_non_numeric_content_length_is_refused(server, length, status):
    body = json.dumps({"source": "?a = 1;"}).encode()
    answer = one(server, request(server, body=body, headers={"Content-Length": length}))
    assert answer[0] == status and "Content-Length" in answer[1]["error"]["message"]
    still_answers(server)


def test_two_different_content_lengths_are_refused(server):
    data = request(server, body=b'{"source": "?a = 1;"}').replace(b"\r\n\r\n", b"\r\nContent-Length: 3\r\n\r\n", 1)
    assert one(server, data)[0] == 400


def test_a_chunked_body_is_refused_not_read_as_a_second_request(server):
    smuggled = request(server, "GET", "/api/script")
    chunk = b"%x\r\n%s\r\n0\r\n\r\n" % (len(smuggled), smuggled)
    status, answer = one(server, request(server, headers={"Transfer-Encoding": "chunked", "Content-Length": None})
                         + chunk)
    assert status == 411 and "chunked" in answer["error"]["message"]
    status, _ = one(server, request(server, headers={"Transfer-Encoding": "chunked"}, body=b"{}"))
    assert status == 411


def test_the_size_limit_cannot_be_bypassed(server):
    big = json.dumps({"source": "x" * (2 << 20)}).encode()
    assert one(server, request(server, body=big))[0] == 413
    assert one(server, request(server, body=big, headers={"Content-Length": "9" * 40}))[0] == 413
    assert one(server, request(server, body=big, headers={"Content-Length": "-1"}))[0] == 400
    still_answers(server)


def test_the_host_must_be_the_server_itself(server):
    body = json.dumps({"source": "?a = 1;"}).encode()
    for host in ["evil.example", f"evil.example:{server.port}", f"127.0.0.1:{server.port + 1}", "127.0.0.1",
                 f"127.0.0.2:{server.port}"]:
        status, answer = one(server, request(server, body=body, host=host))
        assert status == 403 and host in answer["error"]["message"], host
        status, answer = one(server, request(server, "GET", f"/?token={server.token}", host=host))
        assert status == 403 and "host" in answer["error"]["message"]
    for host in [f"127.0.0.1:{server.port}", f"localhost:{server.port}", f"LocalHost:{server.port}"]:
        assert one(server, request(server, body=body, host=host))[0] == 200
    origin = {"Origin": f"http://localhost:{server.port}"}  # the page opened as localhost posts with its origin
    assert one(server, request(server, body=body, host=f"localhost:{server.port}", headers=origin))[0] == 200
    assert one(server, request(server, body=body, headers={"Host": None}))[0] == 400


def test_a_bad_request_after_a_good_one_on_the_same_connection_is_answered(server):
    good = request(server, body=b'{"source": "?a = 1;"}')
    answers = exchange(server, good + request(server, body=b"[1,2]") + good)
    assert [status for status, _ in answers] == [200, 400]  # the connection closes after an error


def test_unknown_methods_and_malformed_request_lines_get_json(server):
    status, answer = one(server, request(server, "PUT"))
    assert status == 501 and answer["error"]["message"]
    status, answer = one(server, b"GET / extra HTTP/1.1\r\n\r\n")
    assert status == 400 and answer["error"]["message"]
    status, answer = one(server, request(server, path="/api/nothing", body=b"{}"))
    assert status == 404 and "/api/nothing" in answer["error"]["message"]
    still_answers(server)


def test_an_unexpected_failure_is_a_500_with_a_message_and_no_traceback(server, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("the interpreter broke")

    monkeypatch.setattr(server_module, "evaluate", broken)
    status, answer = one(server, request(server, body=b'{"source": "?a = 1;"}'))
    assert status == 500 and "the interpreter broke" in answer["error"]["message"]
    assert "Traceback" not in answer["error"]["message"]
    monkeypatch.undo()
    still_answers(server)


def handler_threads() -> int:
    """The threads of the servers' connections (ThreadingHTTPServer names them after their function)."""
    return sum(1 for thread in threading.enumerate() if "process_request_thread" in thread.name)


def closed_within(connection: socket.socket, seconds: float) -> tuple[bytes, float]:
    """What the server sends before it closes ``connection``, and how long that took."""
    started = time.perf_counter()
    connection.settimeout(seconds)
    received = b""
    while chunk := connection.recv(1 << 16):
        received += chunk
    return received, time.perf_counter() - started


@pytest.mark.parametrize("sent", [b"", b"POST /api/run HTTP/1.1\r\nHost: 127", "headers"], ids=["idle", "request line",
                                                                                                  "half a body"])
def test_idle_and_half_sent_connections_time_out_and_free_their_thread(server, sent):
    if sent == "headers":
        sent = request(server, body=b'{"source": "?a = 1;"}')[:-8]
    before = handler_threads()
    connections = [socket.create_connection(("127.0.0.1", server.port)) for _ in range(4)]
    try:
        for connection in connections:
            connection.sendall(sent)
        for connection in connections:
            received, seconds = closed_within(connection, 3.0)  # request_timeout is 0.5 s
            assert seconds < 2.5
            if received:  # a body on its way: 408, as JSON
                assert received.startswith(b"HTTP/1.1 408") and b'"error"' in received
    finally:
        for connection in connections:
            connection.close()
    deadline = time.perf_counter() + 2
    while handler_threads() > before and time.perf_counter() < deadline:
        time.sleep(0.02)
    assert handler_threads() <= before
    still_answers(server)


def test_a_request_sent_a_byte_at_a_time_is_cut_at_its_deadline(server):
    # slowloris: every byte comes well within the socket timeout, the whole request never does (0.5 s)
    before = handler_threads()
    data = request(server, body=b'{"source": "?a = 1;"}')
    with socket.create_connection(("127.0.0.1", server.port)) as connection:
        started = time.perf_counter()
        try:
            for k in range(len(data)):
                connection.sendall(data[k:k + 1])
                time.sleep(0.05)
                if time.perf_counter() - started > 3:
                    break
        except OSError:  # the server has closed it
            pass
        received, _ = closed_within(connection, 3.0)
    assert time.perf_counter() - started < 3.0
    assert received == b"" or received.startswith(b"HTTP/1.1 408")
    deadline = time.perf_counter() + 2
    while handler_threads() > before and time.perf_counter() < deadline:
        time.sleep(0.02)
    assert handler_threads() <= before
    still_answers(server)


@pytest.mark.parametrize("line", [b'{"source": 1}', b"garbage", b"GET /", b"\x00\xff"])
def test_a_request_line_that_is_not_http_gets_a_framed_answer(server, line):
    # e.g. the body of a GET sent without a Content-Length: HTTP reads it as the next request
    data = request(server, method="GET", path="/api/script") + line + b"\r\n\r\n"
    answers = exchange(server, data)
    assert answers[0][0] == 200 and answers[-1][0] == 400 and answers[-1][1]["error"]["message"]
    still_answers(server)
