"""The ``cgalab`` command: a bad file, folder, port or output path is one line ``cgalab: error: ...`` and exit
status 2, never a traceback; ``-o`` replaces its file atomically."""

from __future__ import annotations

import pathlib
import socket
import subprocess
import sys

import pytest

from cgalab.cli import main

SCRIPT = "a = VecN3(x, 2, 3);\n?b = a * 2;\n"
PYTHON = ("from cgalab import compile\n\n"
          "@compile(inputs={'x': 'scalar'}, backend='numpy')\ndef twice(x):\n    return x * 2.0\n")


def _one_error_line(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    assert err.startswith("cgalab: error: ") and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    return err


@pytest.fixture
def files(tmp_path):
    """A missing file, a folder, a file that is not UTF-8, and good scripts, by name."""
    (tmp_path / "folder.clu").mkdir()
    (tmp_path / "folder.py").mkdir()
    (tmp_path / "latin1.clu").write_bytes("?s = 1; // caf\xe9\n".encode("latin-1"))
    (tmp_path / "latin1.py").write_bytes(b"x = '\xff'\n")
    (tmp_path / "good.clu").write_text(SCRIPT)
    (tmp_path / "good.py").write_text(PYTHON)
    return tmp_path


BAD_FILES = [("missing.clu", "No such file or directory"), ("missing.py", "No such file or directory"),
             ("folder.clu", "Is a directory"), ("folder.py", "Is a directory"),
             ("latin1.clu", "not UTF-8 text"), ("latin1.py", "not UTF-8 text")]


@pytest.mark.parametrize("command, name, why", [(command, name, why) for command in ("run", "compile", "view")
                                                 for name, why in BAD_FILES
                                                 if command == "compile" or name.endswith(".clu")])
def test_a_bad_script_file_is_one_line_and_status_2(files, capsys, command, name, why):
    argv = [command, str(files / name)] + (["--no-browser"] if command == "view" else [])
    assert main(argv) == 2
    _one_error_line(capsys, str(files / name), why)


def test_output_into_a_missing_folder_or_onto_a_folder_is_one_line_and_status_2(files, capsys):
    target = files / "no_such_folder" / "out.c"
    assert main(["compile", str(files / "good.clu"), "-o", str(target)]) == 2
    _one_error_line(capsys, f"{target}: No such file or directory")  # the output's name, not a temporary one
    assert main(["compile", str(files / "good.clu"), "-o", str(files / "folder.clu")]) == 2
    _one_error_line(capsys, "is a directory")


def test_output_replaces_the_file_atomically(files, capsys):
    target = files / "out.js"
    target.write_text("old")
    assert main(["compile", str(files / "good.py"), "--target", "js", "-o", str(target)]) == 0
    assert "function twice(" in target.read_text() and "wrote" in capsys.readouterr().out
    assert sorted(p.name for p in files.iterdir() if p.name.startswith(".")) == []  # no temporary left


def test_library_errors_are_one_line_and_status_2(files, capsys):
    assert main(["compile", str(files / "good.py"), "--function", "nothing"]) == 2
    _one_error_line(capsys, "has no compiled function 'nothing'")


def test_a_script_error_keeps_its_own_report(files, capsys):
    (files / "broken.clu").write_text("?a = ;\n")
    assert main(["run", str(files / "broken.clu")]) == 1
    assert capsys.readouterr().err.startswith(f"{files / 'broken.clu'}: ")


@pytest.mark.parametrize("argv", [["run", "x.clu", "--set", "nonsense"], ["view", "--set", "x=abc"]])
def test_bad_settings_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as exited:
        main(argv)
    assert exited.value.code == 2
    assert "error: argument --set: takes NAME=" in capsys.readouterr().err


ROBOTS = pathlib.Path(__file__).resolve().parents[1] / "examples" / "robots"


@pytest.mark.parametrize("argv, why", [
    (["--robot", "missing.urdf"], "no URDF file at"),
    (["--robot", "folder.clu"], "no URDF file at"),
    (["--robot", "good.clu"], "the URDF could not be read"),
    (["--robot", str(ROBOTS / "panda.urdf"), "--tip", "panda_nose"], "tip 'panda_nose' is not a link"),
    (["--robot", str(ROBOTS / "panda.urdf"), "--base", "panda_hand"], "has no moving joints"),
    (["--robot", str(ROBOTS / "panda.urdf"), "--home", "0,0"], "home must have 7 values"),
    (["--robot", str(ROBOTS / "panda.urdf"), "--home", "0,0,0,0,0,0,0"], "home[3] = 0 is outside the limits"),
], ids=["missing", "folder", "not-urdf", "unknown-link", "no-joints", "home-length", "home-limits"])
def test_view_of_a_bad_robot_is_one_line_and_status_2(files, capsys, monkeypatch, argv, why):
    monkeypatch.chdir(files)
    assert main(["view", "--no-browser", *argv]) == 2
    _one_error_line(capsys, why)


def test_view_of_a_robot_serves_its_chain(monkeypatch):
    import cgalab.viewer

    served = []
    monkeypatch.setattr(cgalab.viewer, "serve", lambda *args: served.append(args))
    assert main(["view", "--robot", str(ROBOTS / "panda.urdf"), "--tip", "panda_link8", "--no-browser"]) == 0
    (file, port, open_browser, inputs, robot), = served
    assert (file, port, open_browser, inputs) == (None, 0, False, {})
    assert (robot.chain.base, robot.chain.tip, robot.chain.dof) == ("panda_link0", "panda_link8", 7)
    home = [0, -0.3, 0, -2.2, 0, 2.0, 0.8]
    assert main(["view", "--robot", str(ROBOTS / "panda.urdf"), "--home", ",".join(map(str, home)),
                 "--no-browser"]) == 0
    assert served[-1][-1].description()["home"] == home  # the configuration the page shows first


@pytest.mark.parametrize("argv", [["view", "--tip", "panda_hand"], ["view", "--home", "0,0"],
                                  ["view", "x.clu", "--robot", "r.urdf"]])
def test_robot_options_without_a_robot_or_with_a_script_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as exited:
        main(argv)
    assert exited.value.code == 2 and "--robot" in capsys.readouterr().err


def test_view_on_a_port_in_use_is_one_line_and_status_2():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        done = subprocess.run([sys.executable, "-m", "cgalab", "view", "--no-browser", "--port", str(port)],
                              capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr == f"cgalab: error: 127.0.0.1:{port}: Address already in use\n"


def test_python_m_cgalab_reports_a_missing_file_without_a_traceback(tmp_path):
    done = subprocess.run([sys.executable, "-m", "cgalab", "run", str(tmp_path / "missing.clu")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr == f"cgalab: error: {tmp_path / 'missing.clu'}: No such file or directory\n"


def test_a_reader_that_stops_early_gets_no_error_report(monkeypatch, capsys):
    # `cgalab compile arm7 | head -1`: writing to a pipe whose reader has gone is no error to report
    class ClosedPipe:
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self):
            pass

    monkeypatch.setattr(sys, "stdout", ClosedPipe())
    assert main(["compile", "arm7", "--target", "js"]) == 141
    assert capsys.readouterr().err == ""
