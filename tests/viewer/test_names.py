"""The editor's highlighted names: generated from cgalab.clu.builtins's tables (python -m cgalab.viewer.names),
imported by web/src/language.js (checked without a browser: the file it imports and the keys it reads)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from cgalab.clu import builtins
from cgalab.clu.events import Event
from cgalab.viewer.names import INTERPRETER_VARIABLES, names

WEB = Path(__file__).resolve().parents[2] / "src" / "cgalab" / "viewer" / "web"


def test_the_names_are_the_builtins_tables():
    found = names()
    implemented = {n for n, b in builtins.FUNCTIONS.items() if not getattr(b.function, "unsupported", False)}
    assert set(found["functions"]) == implemented | set(builtins.SPECIAL) | builtins.ELSEWHERE
    assert set(found["modes"]) == set(builtins.MODES) | set(builtins.DRAW_MODES)
    assert set(found["constants"]) | set(found["modes"]) == set(builtins.CONSTANTS)
    assert set(found["colours"]) == set(builtins.COLOURS) <= set(found["constants"])
    assert set(found["variables"]) == set(Event().names()) | set(INTERPRETER_VARIABLES)
    assert all(v == sorted(v) for v in found.values())
    for colour in ("Red", "Green", "Blue", "Cyan", "Yellow", "Magenta", "Orange", "Gray", "White", "Alpha"):
        assert {colour, "M" + colour, "D" + colour} <= set(found["colours"])
    assert not set(found["functions"]) & builtins.REASONS.keys()  # the refused ones are not highlighted


def test_the_generated_file_is_what_language_js_imports(tmp_path):
    out = tmp_path / "names.json"
    subprocess.run([sys.executable, "-m", "cgalab.viewer.names", str(out)], check=True)
    generated = json.loads(out.read_text(encoding="utf-8"))
    assert generated == names()
    everything = {n for group in generated.values() for n in group}
    assert {"MRed", "DRed", "VecN3", "DrawPlane", "N3_IPNS", "E3_DRAW_VEC_AS_ARROW", "Time"} <= everything

    language = (WEB / "src" / "language.js").read_text(encoding="utf-8")
    imported = re.findall(r'^import (\w+) from "\./names\.json";$', language, re.M)
    assert imported == ["names"]
    read = set(re.findall(r"(?<![/\w])(?<!\w\.)names\.(\w+)", language))
    assert read and read <= generated.keys()
    assert "MRed" not in language  # no copy by hand left
    built = WEB / "src" / "names.json"  # the Makefile's (git-ignored), where the page is built
    if built.is_file():
        assert json.loads(built.read_text(encoding="utf-8")) == generated
