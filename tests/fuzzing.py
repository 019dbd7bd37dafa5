"""Random CLUScripts for the fuzz tests and the long fuzz run (benchmarks/fuzz.py): one generator for both.

``script(rng)`` writes a script from CLUScript's grammar with hostile leaves (huge and non-finite numbers, deep
nesting, long chains, lists that double, macros that recurse, every built-in with any number of arguments), and
``mangled(rng, source)`` edits a real script at random places. Every script must end in a result or a
``ScriptError``: anything else is a bug. ``raw_request(rng, port, token)`` writes an HTTP request for the
viewer's server (every method, path, header and framing, mostly almost right), which must answer it with JSON.
"""

from __future__ import annotations

import json
import pathlib
import random

from cgalab.clu import builtins
from cgalab.clu.lexer import OPERATORS

EXAMPLES = sorted((pathlib.Path(__file__).resolve().parents[1] / "examples").glob("*.clu"))
NUMBERS = ["0", "1", "2", "-1", "0.5", "3.25", "1e300", "1e999", "-1e999", "1e-320", "(1e999 - 1e999)", "1e308",
           "4294967296", "Pi", "id"]
NAMES = ["a", "b", "x", "l", "s", "_DoAnimate", "Time", "pwx"]
CONSTANTS = sorted(n for n in builtins.CONSTANTS if n not in builtins.COLOURS) + ["Red", "Blue"]
FUNCTIONS = sorted(builtins.FUNCTIONS) + ["M", "N", "_P", "SetMode", "DefVarsN3", "l"]
BINARY = ["+", "-", "*", "/", "%", ".", "^", "^^", "==", "!=", "<", ">", "<=", ">=", "&&", "||"]
UNARY = ["-", "+", "*", "~", "!"]
EDITS = ["", ";", "(", ")", "{", "}", "[", "]", "^", "^^", ".", "*", "!", "~", "0", "1e999", "einf", "if", "else",
         "loop", "break", "\n", "/*", "//", '"', ",", "=", "::", "_P(1)", "M(", "a + a"]


def expression(rng: random.Random, depth: int = 0) -> str:
    """A random expression; deeper ones are rarer, but a chain or a nest now and then goes past every limit."""
    roll = rng.random()
    if depth > 6 or roll < 0.25:
        return rng.choice(NUMBERS + NAMES + CONSTANTS + ['"text"', "[]"])
    if roll < 0.45:
        return f"{expression(rng, depth + 1)} {rng.choice(BINARY)} {expression(rng, depth + 1)}"
    if roll < 0.55:
        return f"{rng.choice(UNARY)}{expression(rng, depth + 1)}"
    if roll < 0.75:
        arguments = ", ".join(expression(rng, depth + 1) for _ in range(rng.choice([0, 1, 1, 2, 3, 4, 5])))
        return f"{rng.choice(FUNCTIONS)}({arguments})"
    if roll < 0.83:
        return "[" + ", ".join(expression(rng, depth + 1) for _ in range(rng.randint(0, 4))) + "]"
    if roll < 0.9:
        return f"({expression(rng, depth + 1)})"
    if roll < 0.95:  # a long chain of one operator, or deep parentheses
        n = rng.choice([10, 100, 300, 600])
        if rng.random() < 0.5:
            return f" {rng.choice(BINARY)} ".join(rng.choice(NUMBERS[:6] + NAMES[:3]) for _ in range(n))
        return "(" * n + expression(rng, 7) + ")" * n
    return f"{rng.choice(NAMES[:3])}({expression(rng, depth + 1)})"  # indexing a list


def statement(rng: random.Random, depth: int = 0) -> str:
    roll = rng.random()
    if depth > 3 or roll < 0.4:
        prefix = rng.choice(["", "", ":", "?", "::"])
        return f"{prefix}{rng.choice(NAMES[:5])} = {expression(rng)};"
    if roll < 0.5:
        return f"{rng.choice([':', '?'])}{expression(rng)};"
    if roll < 0.6:
        links = rng.choice([0, 1, 3, 300] if depth == 0 else [0, 1, 3])
        chain = "".join(f" else if ({expression(rng, 4)}) {{ {statement(rng, 4)} }}" for _ in range(links))
        return f"if ({expression(rng, 3)}) {{ {block(rng, depth + 1)} }}{chain} else {{ {statement(rng, depth + 1)} }}"
    if roll < 0.7:
        return f"loop {{ {block(rng, depth + 1)} if ({expression(rng, 4)}) {{ break; }} }}"
    if roll < 0.8:
        return f"{rng.choice(['M', 'N'])} = {{ {block(rng, depth + 1)} }}"
    if roll < 0.87:  # a value that doubles
        return rng.choice(["l = [1]; loop { l = l + l; }", 's = "ab"; loop { s = s + s; }',
                           "l = [1]; loop { l = [l, l]; }", "M = { M(_P(1)) }", "M = { [_P(1), _P(1)] }"])
    return f"{rng.choice(['M', 'N'])}({expression(rng)});"


def block(rng: random.Random, depth: int) -> str:
    return " ".join(statement(rng, depth) for _ in range(rng.randint(1, 3)))


def script(rng: random.Random) -> str:
    """A random script of a few statements, after ``DefVarsN3();`` most of the time."""
    head = "DefVarsN3();\n" if rng.random() < 0.8 else ""
    return head + "\n".join(statement(rng) for _ in range(rng.randint(1, 6)))


def mangled(rng: random.Random, source: str) -> str:
    """``source`` with a few random insertions and replacements of tokens and fragments."""
    for _ in range(rng.randint(1, 6)):
        at = rng.randint(0, len(source))
        text = rng.choice(EDITS + list(OPERATORS))
        source = source[:at] + text + source[at + rng.choice([0, 0, 1, 3]):]
    return source


def any_script(rng: random.Random) -> str:
    """A generated script, or an example script mangled."""
    if EXAMPLES and rng.random() < 0.3:
        return mangled(rng, rng.choice(EXAMPLES).read_text())
    return script(rng)


# ---------------------------------------------------------------------------------------------- requests
PATHS = ["/api/run", "/api/kernel", "/api/save", "/api/script", "/", "/static/app.js", "/static/../x", "/nope",
         "/api/run?x=1", "//api/run", "/%00", "/api/" + "a" * 3000]
METHODS = ["POST", "POST", "POST", "GET", "PUT", "DELETE", "HEAD", "OPTIONS", "BREW", "G\x00T"]


def json_value(rng: random.Random, depth: int = 0) -> object:
    """A random JSON value: the right shape now and then, any other shape often."""
    roll = rng.random()
    if depth > 2 or roll < 0.3:
        return rng.choice([None, True, False, 0, -1, 1.5, 1e308, 10**30, "", "x", "\u00e9\u20ac", "\ud800",
                           "VecN3(1,0,0)", float("nan"), float("inf")])
    if roll < 0.6:
        return {rng.choice(["source", "inputs", "time", "x", ""]): json_value(rng, depth + 1)
                for _ in range(rng.randint(0, 3))}
    if roll < 0.8:
        return [json_value(rng, depth + 1) for _ in range(rng.randint(0, 3))]
    return {"source": any_script(rng), "inputs": {"x": rng.choice([1.0, -2.0, "1", None, [1]]),
                                                  "pwx": rng.random()}, "time": rng.choice([0, 1.5, "t", None])}


def raw_request(rng: random.Random, port: int, token: str) -> bytes:
    """The bytes of one random HTTP request to the server at ``port``: a right request (a script to run,
    compile or save) half of the time, else one with one to three faults: method, path, headers, token, host,
    origin, framing or the body's shape."""
    method, path = "POST", rng.choice(["/api/run", "/api/run", "/api/kernel", "/api/save"])
    body_value: object = {"source": any_script(rng), "inputs": {"pwx": rng.random(), "x": 1.0},
                          "time": rng.random()}
    headers = {"Host": f"127.0.0.1:{port}", "X-Cgalab-Token": token, "Content-Type": "application/json"}
    length_fault, chunked = None, False
    for _ in range(rng.choice([0, 0, 0, 1, 2, 3])):
        fault = rng.randrange(8)
        if fault == 0:
            method = rng.choice(METHODS)
        elif fault == 1:
            path = rng.choice(PATHS)
        elif fault == 2:
            headers["Host"] = rng.choice([f"localhost:{port}", "evil.example", "", "\u00e9", f"127.0.0.1:{port + 1}"])
        elif fault == 3:
            headers["X-Cgalab-Token"] = rng.choice(["", "wrong", "\u00e9\u00e9", token + "x"])
        elif fault == 4:
            headers["Origin"] = rng.choice(["http://evil.example", f"http://127.0.0.1:{port}", "null"])
        elif fault == 5:
            length_fault = rng.choice(["", "-1", "abc", "99999999999999999999", "+10", "0", "1, 2"])
        elif fault == 6:
            chunked = True
        else:
            body_value = json_value(rng)
    try:
        body = json.dumps(body_value).encode("utf-8", "surrogatepass")
    except (TypeError, ValueError):
        body = b"{"
    if rng.random() < 0.05:
        body = rng.choice([body[: len(body) // 2], b"", b"\xff\xfe", b"[1,2]", b'"abc"', b"null"])
    length = str(len(body)) if length_fault is None else length_fault
    if length and method == "POST" or length_fault:
        headers["Content-Length"] = length
    if chunked:
        headers["Transfer-Encoding"] = "chunked"
    lines = [f"{method} {path} HTTP/1.1"] + [f"{k}: {v}" for k, v in headers.items()]
    return "\r\n".join(lines).encode("utf-8", "surrogatepass") + b"\r\n\r\n" + body


def exchange(port: int, data: bytes, timeout: float = 5.0) -> list[tuple[int, str, bytes]]:
    """Send ``data`` to 127.0.0.1:``port``, then read answers until the server closes: (status, content type,
    body) each. A connection closed without an answer gives []; a read that stalls past ``timeout`` raises."""
    import socket

    answers = []
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as connection:
        try:
            connection.sendall(data)
            connection.shutdown(socket.SHUT_WR)
        except OSError:  # the server answered and closed before taking it all
            pass
        stream = connection.makefile("rb")
        while status_line := stream.readline():
            headers = {}
            while (line := stream.readline()) not in (b"\r\n", b""):
                name, _, value = line.decode("latin-1").partition(":")
                headers[name.strip().lower()] = value.strip()
            body = stream.read(int(headers.get("content-length", "0")))
            answers.append((int(status_line.split()[1]), headers.get("content-type", ""), body))
    return answers
