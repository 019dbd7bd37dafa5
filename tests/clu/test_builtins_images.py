"""ReadImg reads only files next to the script (the sandboxed path check), and images draw where SetImgPos,
SetImgAlign and SetImgScale put them."""

from __future__ import annotations

import base64
import io
import os

import pytest
from PIL import Image as PILImage

from cgalab.clu import ScriptError
from cgalab.clu.interpreter import Interpreter
from cgalab.clu.parser import parse


def run_in(folder, source: str):
    """Run ``source`` as a script of ``folder`` (the interpreter's folder: where ReadImg reads)."""
    interpreter = Interpreter()
    interpreter.folder = folder
    try:
        return interpreter.run(parse(source))
    except ScriptError as error:
        raise error.located(source) from None


@pytest.fixture
def folder(tmp_path):
    picture = PILImage.new("RGB", (4, 2), (255, 0, 0))
    picture.putpixel((1, 1), (0, 0, 255))
    picture.save(tmp_path / "red.png")
    (tmp_path / "sub").mkdir()
    picture.save(tmp_path / "sub" / "red.bmp")
    (tmp_path / "not_an_image.png").write_bytes(b"hello")
    return tmp_path


def test_read_draw_and_place_an_image(folder):
    result = run_in(folder, 'Img = ReadImg("red.png"); ?s = GetImgCoords(Img); SetImgPos(1, 2, 3);'
                            'SetImgAlign(0.5, 1); SetImgScale(2); ?t = GetImgCoords(Img); :Img;'
                            'DrawImg(0, 0, 0, "sub/red.bmp"); :Img;')
    got = dict(result.values)
    assert got["s"] == [0, 0, 0, 0.04, 0.02, 0]
    assert got["t"] == pytest.approx([1 - 0.04, 2 - 0.04, 3, 1 + 0.04, 2, 3])
    first, drawn, again = result.scene
    assert first["kind"] == "image" and (first["width"], first["height"]) == (4, 2)
    assert first["position"] == [1, 2, 3] and first["align"] == [0.5, 1] and first["scale"] == 2
    decoded = PILImage.open(io.BytesIO(base64.b64decode(first["data"].split(",", 1)[1])))
    assert decoded.size == (4, 2) and decoded.getpixel((1, 1))[:3] == (0, 0, 255)
    assert drawn["source"] == "sub/red.bmp" and drawn["position"] == [0, 0, 0]
    assert "data" not in again and again["source"] == "red.png"  # the data travels once


@pytest.mark.parametrize("name, words", [
    ("../red.png", "plain relative name"),
    ("/etc/passwd", "plain relative name"),
    ("C:/x.png", "plain relative name"),
    ("missing.png", "no file"),
    ("sub", "no file"),
    ("not_an_image.png", "not an image"),
    ("", "1 to 255"),
])
def test_read_img_refuses_what_is_not_an_image_next_to_the_script(folder, name, words):
    with pytest.raises(ScriptError, match=words):
        run_in(folder, f'ReadImg("{name}");')


def test_read_img_does_not_follow_links_out_of_the_folder(folder, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside")
    PILImage.new("RGB", (1, 1)).save(outside / "secret.png")
    os.symlink(outside / "secret.png", folder / "link.png")
    with pytest.raises(ScriptError, match="outside the script's folder"):
        run_in(folder, 'ReadImg("link.png");')


def test_without_a_folder_images_cannot_be_read():
    with pytest.raises(ScriptError, match="no script folder"):
        run_in(None, 'ReadImg("red.png");')


def test_large_files_are_refused(folder, monkeypatch):
    from cgalab.clu import script_files

    monkeypatch.setattr(script_files, "MAX_FILE_BYTES", 10)
    with pytest.raises(ScriptError, match="more than the 10 allowed"):
        run_in(folder, 'ReadImg("red.png");')
