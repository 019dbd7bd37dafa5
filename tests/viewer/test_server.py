"""The viewer's server: loopback only, token and Origin checks, bounded runs, independent clients, handles sent."""

from __future__ import annotations

import json
import threading
import time
import urllib.error
import urllib.request

import pytest

from cgalab.viewer.server import ViewerServer


@pytest.fixture
def server(tmp_path):
    script = tmp_path / "s.clu"
    script.write_text(":Red;\n:s = VecN3(x, 0, 0) - 0.5*einf;\n?s;\n")
    server = ViewerServer(script, inputs={"x": 2.0}, time_limit=0.5)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server
    server.shutdown()
    server.server_close()


def call(server, path, body=None, token=True, origin=None):
    headers = {"Content-Type": "application/json"}
    if token:
        headers["X-Cgalab-Token"] = server.token if token is True else token
    if origin:
        headers["Origin"] = origin
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(f"{server.origin}{path}", data=data, headers=headers)
    try:
        with urllib.request.urlopen(request, timeout=10) as response:
            return response.status, json.loads(response.read() or b"null")
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read() or b"null")


def test_binds_to_loopback_on_a_free_port(server):
    assert server.server_address[0] == "127.0.0.1" and server.port > 0
    assert server.url == f"http://127.0.0.1:{server.port}/?token={server.token}"


def test_the_page_needs_the_token(server):
    with urllib.request.urlopen(server.url, timeout=10) as response:
        page = response.read().decode()
    assert f'content="{server.token}"' in page and "/static/app.js" in page
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(f"{server.origin}/?token=wrong", timeout=10)
    assert refused.value.code == 403


def test_wrong_token_or_foreign_origin_is_refused(server):
    body = {"source": "?a = 1;"}
    assert call(server, "/api/run", body, token=False)[0] == 403
    assert call(server, "/api/run", body, token="guess")[0] == 403
    status, answer = call(server, "/api/run", body, origin="http://evil.example")
    assert status == 403 and "origin" in answer["error"]["message"]
    assert call(server, "/api/run", body, origin=server.origin)[0] == 200
    assert call(server, "/api/script", token=False)[0] == 403


def test_runs_a_script_and_reports_errors_with_their_position(server):
    status, script = call(server, "/api/script")
    assert status == 200 and script["inputs"] == {"x": 2.0} and "VecN3(x" in script["source"]
    status, result = call(server, "/api/run", {"source": script["source"], "inputs": {"x": 3.0}})
    assert status == 200 and result["error"] is None and result["free"] == ["x"]
    assert result["scene"][0]["kind"] == "sphere" and result["scene"][0]["center"] == [3.0, 0.0, 0.0]
    status, result = call(server, "/api/run", {"source": "a = 1;\nb = a +;"})
    assert result["error"]["line"] == 2 and result["error"]["column"] == 8


def test_a_script_that_loops_forever_is_stopped(server):
    started = time.perf_counter()
    status, result = call(server, "/api/run", {"source": "loop { x = VecN3(1, 2, 3) ^ einf; }"})
    assert status == 200 and "longer than" in result["error"]["message"]
    assert time.perf_counter() - started < 5


def test_concurrent_clients_do_not_share_state(server):
    answers = {}

    def client(k):
        source = f"v = {k};\n?w = v * 2;\n"
        answers[k] = [call(server, "/api/run", {"source": source})[1]["prints"] for _ in range(5)]

    threads = [threading.Thread(target=client, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(answer == [[["w", str(2 * k)]]] * 5 for k, answer in answers.items())


def test_static_files_stay_in_their_folder_and_saving_writes_the_script(server):
    assert call(server, "/static/../server.py")[0] == 404
    status, answer = call(server, "/api/save", {"source": "?a = 2;\n"})
    assert status == 200 and server.script.read_text() == "?a = 2;\n"
    assert call(server, "/api/run", {"source": "x" * (2 << 20)})[0] == 413
    assert call(server, "/api/run", {"source": 5, "inputs": {"a": "b"}})[0] == 400


def test_cgalab_view_prints_its_url_first_and_serves_until_interrupted():
    import pathlib
    import signal
    import subprocess
    import sys

    example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "sphere_fit.clu"
    process = subprocess.Popen([sys.executable, "-m", "cgalab", "view", str(example), "--no-browser", "--port", "0"],
                               stdout=subprocess.PIPE, text=True)
    try:
        url = process.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:") and "token=" in url
        with urllib.request.urlopen(url, timeout=10) as response:
            assert response.status == 200
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=10) == 0
    finally:
        process.kill()


def test_the_scene_kernel_for_the_page(server):
    import pathlib

    arm = (pathlib.Path(__file__).resolve().parents[2] / "examples" / "arm_ik.clu").read_text()
    inputs = {"px": 0.3, "py": -0.4, "pz": 0.5, "phi": 0.7, "d1": 0.5, "d2": 0.45}
    status, answer = call(server, "/api/kernel", {"source": arm, "inputs": inputs})
    kernel = answer["kernel"]
    assert status == 200 and kernel["name"] == "scene" and kernel["js"].startswith("/* scene")
    assert set(kernel["inputs"]) == set(inputs)
    assert [entry["parameters"][0] for entry in kernel["layout"]] == ["center", "normal", "center", "center"]
    many = "i = 0; loop { i = i + 1; if (i > 5000) { break; } :VecN3(i, 0, 0); }"
    status, answer = call(server, "/api/kernel", {"source": many})
    assert answer["kernel"] is None and "steps" in answer["why"]
