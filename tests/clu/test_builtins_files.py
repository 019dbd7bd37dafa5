"""ReadData, ReadVar and WriteVar next to the script (CLUCalc 4.3's CLUCodeBase_File.cpp semantics), and the
sandbox's rules for writing: only new files, or files cgalab wrote and nobody changed since."""

from __future__ import annotations

import gzip
import json

import numpy as np
import pytest

from cgalab.clu import ScriptError, script_files
from cgalab.clu.interpreter import Interpreter
from cgalab.clu.parser import parse


def run_in(folder, source: str):
    interpreter = Interpreter()
    interpreter.folder = folder
    try:
        return interpreter.run(parse(source))
    except ScriptError as error:
        raise error.located(source) from None


def test_read_data_splits_lines_and_separators_as_clucalc(tmp_path):
    (tmp_path / "d.txt").write_text("1 2.5  -3e2\n4x\tabc 5\n")
    (tmp_path / "s.txt").write_text("0.5;1;\n2;3")
    got = run_in(tmp_path, '?D = ReadData("d.txt"); ?S = ReadData("s.txt", ";");').variables
    # "4x" reads as 4 (%lg's leading number), "\tabc" has none; the final line end opens an empty line
    assert got["D"] == [[1, 2.5, -300], [4, 5], []]
    assert got["S"] == [[0.5, 1], [2, 3]]


def test_read_data_refuses_what_is_not_next_to_the_script_or_not_finite(tmp_path):
    (tmp_path / "n.txt").write_text("1 inf\n")
    with pytest.raises(ScriptError, match="not a finite number"):
        run_in(tmp_path, 'ReadData("n.txt");')
    with pytest.raises(ScriptError, match="plain relative name"):
        run_in(tmp_path, 'ReadData("../n.txt");')
    with pytest.raises(ScriptError, match="no file"):
        run_in(tmp_path, 'ReadData("missing.txt");')
    with pytest.raises(ScriptError, match="no script folder"):
        run_in(None, 'ReadData("n.txt");')


def test_write_var_then_read_var_gives_the_value_back(tmp_path):
    result = run_in(tmp_path, 'DefVarsE3(); M = Matrix([[1, 2.25], [3, 4]]);'
                              'L = [1, 0.1, "a <b> & c", [M, e1 + 2*e2^e3], []];'
                              '?w = WriteVar("v.xml", L); ?z = WriteVar("v.xml.gz", L, 9);'
                              '?r = ReadVar("v.xml", X); ?q = ReadVar("v.xml.gz", Y);')
    got = result.variables
    assert got["w"] == "OK" and got["z"] == "OK" and got["r"] == "OK" and got["q"] == "OK"
    for name in ("X", "Y"):
        back = got[name]
        assert back[0] == 1 and back[1] == 0.1 and back[2] == "a <b> & c" and back[4] == []
        assert np.array_equal(back[3][0].array, [[1, 2.25], [3, 4]])
        mv = back[3][1]
        assert float(mv["e1"]) == 1 and float(mv["e2^e3"]) == 2
    assert gzip.decompress((tmp_path / "v.xml.gz").read_bytes()).startswith(b'<?xml version="1.0"?>')
    text = (tmp_path / "v.xml").read_text()
    assert '<clu_data version="1.0"><var type="list"><var type="int">1</var><var type="double">0.1</var>' in text


def test_read_var_of_a_missing_file_leaves_the_variable_and_says_why(tmp_path):
    source = ('x = 7; s = ReadVar("scene.xml", x); if (s != "OK") { x = [1, 2]; WriteVar("scene.xml", x); }'
              '?s; ?x;')
    first = run_in(tmp_path, source).variables
    assert first["s"].startswith("Cannot open file") and first["x"] == [1, 2]
    second = run_in(tmp_path, 'y = 3; ?s = ReadVar("scene.xml", y); ?y;').variables
    assert second["s"] == "OK" and second["y"] == [1, 2]
    (tmp_path / "other.xml").write_text('<?xml version="1.0"?><root/>')
    third = run_in(tmp_path, '?s = ReadVar("other.xml", z);').variables
    assert third["s"] == "No CLU data found in file."
    with pytest.raises(ScriptError, match="variable's name"):
        run_in(tmp_path, 'ReadVar("scene.xml", 1 + 2);')


def test_write_var_returns_clucalcs_message_for_what_it_cannot_write(tmp_path):
    got = run_in(tmp_path, '?a = WriteVar("c.xml", Red); ?b = WriteVar("../c.xml", 1);').variables
    assert got["a"] == "Writing variables of type 'color' is not implemented, yet."
    assert "plain relative name" in got["b"]
    with pytest.raises(ScriptError, match="0 .. 9"):
        run_in(tmp_path, 'WriteVar("c.xml", 1, 10);')


def test_a_script_replaces_only_files_cgalab_wrote_and_nobody_changed(tmp_path):
    (tmp_path / "mine.xml").write_text("the user's own")
    got = run_in(tmp_path, '?a = WriteVar("mine.xml", 1); ?b = WriteVar("new.xml", 1); ?c = WriteVar("new.xml", 2);'
                           '?d = WriteVar(".hidden.xml", 1); ?e = WriteVar("sub/x.xml", 1);').variables
    assert "cgalab did not write it" in got["a"] and (tmp_path / "mine.xml").read_text() == "the user's own"
    assert got["b"] == "OK" and got["c"] == "OK"  # its own file, unchanged since: replaced
    assert '<var type="int">2</var>' in (tmp_path / "new.xml").read_text()
    assert "hidden name" in got["d"] and "does not exist" in got["e"]
    ledger = json.loads((tmp_path / script_files.LEDGER).read_text())
    assert set(ledger) == {"new.xml"}
    (tmp_path / "new.xml").write_text("edited by the user")
    again = run_in(tmp_path, '?a = WriteVar("new.xml", 3);').variables
    assert "changed since cgalab wrote it" in again["a"]
    assert (tmp_path / "new.xml").read_text() == "edited by the user"
    assert not list(tmp_path.glob(".*.partial"))  # write_atomic left no temporary file


def test_writes_are_bounded_per_run(tmp_path, monkeypatch):
    monkeypatch.setattr(script_files, "MAX_RUN_WRITES", 2)
    got = run_in(tmp_path, '?a = WriteVar("1.xml", 1); ?b = WriteVar("2.xml", 1); ?c = WriteVar("3.xml", 1);')
    assert got.variables["b"] == "OK" and "at most 2 files" in got.variables["c"]
    monkeypatch.setattr(script_files, "MAX_WRITE_BYTES", 50)
    big = run_in(tmp_path, '?a = WriteVar("big.xml", List(100));').variables
    assert "more than the 50" in big["a"] and not (tmp_path / "big.xml").exists()


def test_a_symbolic_link_is_not_written_through(tmp_path, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside")
    (tmp_path / "link.xml").symlink_to(outside / "target.xml")
    got = run_in(tmp_path, '?a = WriteVar("link.xml", 1);').variables
    assert "outside the script's folder" in got["a"] or "symbolic link" in got["a"]
    assert not (outside / "target.xml").exists()
