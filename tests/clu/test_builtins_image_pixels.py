"""Images as values: CopyImg, ResizeImg, ReshapeImg, InsertImg, Img2Matrix, Matrix2Img, Image, Size, WriteImg and
GetLatexImg, each checked against pixels worked out by hand from CLUCalc 4.3's rules (CLUCodeBase_BMP.cpp,
OGLBitmap.cpp): rows of a matrix count from the image's top, x and y of InsertImg from its lower left."""

from __future__ import annotations

import base64

import numpy as np
import pytest
from PIL import Image as PILImage

from cgalab.clu import ScriptError
from cgalab.clu.interpreter import Interpreter
from cgalab.clu.parser import parse


def run_in(folder, source: str):
    interpreter = Interpreter()
    interpreter.folder = folder
    try:
        return interpreter.run(parse(source))
    except ScriptError as error:
        raise error.located(source) from None


def pixels_of(result, name):
    return result.variables[name].pixels


@pytest.fixture
def folder(tmp_path):
    # 3 wide, 2 high: top row red, green, blue; bottom row white, black, grey (100)
    picture = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255]],
                        [[255, 255, 255], [0, 0, 0], [100, 100, 100]]], dtype=np.uint8)
    PILImage.fromarray(picture, "RGB").save(tmp_path / "six.png")
    return tmp_path


def test_img2matrix_reads_rows_from_the_top_and_channels(folder):
    result = run_in(folder, 'I = ReadImg("six.png"); ?M = Img2Matrix(I); ?R = Img2Matrix(I, 1);'
                            '?A = Img2Matrix(I, 4); ?s = Size(I); ?t = Type(I);')
    got = result.variables
    # grey: (r + g + b) / (3 * 255)
    assert np.allclose(got["M"].array, [[1 / 3, 1 / 3, 1 / 3], [1, 0, 100 / 255]])
    assert np.allclose(got["R"].array, [[1, 0, 0], [1, 0, 100 / 255]])
    assert np.allclose(got["A"].array, 1)
    assert got["s"] == [3, 2] and got["t"] == "image"


def test_matrix2img_grey_single_channel_and_channel_lists(folder):
    result = run_in(folder, 'M = Matrix([[0, 0.5, 1], [-2, 2, 0.25]]); G = Matrix2Img(M); B = Matrix2Img(M, 3);'
                            'T = Matrix2Img(M, 4); C = Matrix2Img([M, 1 - M], [1, 2]); O = Matrix2Img([M], [2]);')
    # 0.5 * 255 = 127.5 rounds half up to 128; 0.25 * 255 = 63.75 -> 64; -2 and 2 clamp to 0 and 255
    grey = np.array([[0, 128, 255], [0, 255, 64]])
    g = pixels_of(result, "G")
    assert (g[:, :, 0] == grey).all() and (g[:, :, 1] == grey).all() and (g[:, :, 3] == 255).all()
    b = pixels_of(result, "B")
    assert (b[:, :, 2] == grey).all() and (b[:, :, :2] == 0).all() and (b[:, :, 3] == 255).all()
    t = pixels_of(result, "T")  # only alpha set: a transparent, black image
    assert (t[:, :, 3] == grey).all() and (t[:, :, :3] == 0).all()
    c = pixels_of(result, "C")
    assert (c[:, :, 0] == grey).all() and (c[:, :, 1] == [[255, 128, 0], [255, 0, 191]]).all()
    assert (c[:, :, 2] == 0).all() and (c[:, :, 3] == 255).all()
    assert (pixels_of(result, "O") == g).all()  # one matrix in a list: grey, as in CLUCalc


def test_images_are_references_and_copy_img_copies(folder):
    result = run_in(folder, 'I = ReadImg("six.png"); J = I; K = CopyImg(I); ResizeImg(I, 6, 4);'
                            '?a = Size(J); ?b = Size(K); L = ReadImg("six.png"); ?c = Size(L);')
    got = result.variables
    assert got["a"] == [6, 4] and got["b"] == [3, 2] and got["c"] == [3, 2]  # ReadImg reads afresh


def test_resize_cuts_sizes_to_whole_numbers_and_refuses_below_one(folder):
    result = run_in(folder, 'I = ReadImg("six.png"); ResizeImg(I, 4.9, 1.2); ?s = Size(I);')
    assert result.variables["s"] == [4, 1]
    with pytest.raises(ScriptError, match="greater than zero"):
        run_in(folder, 'I = ReadImg("six.png"); ResizeImg(I, 0, 3);')
    with pytest.raises(ScriptError, match="cannot make an image 0.5 pixels"):
        run_in(folder, 'I = ReadImg("six.png"); ResizeImg(I, 0.5, 3);')


def test_reshape_grows_and_cuts_the_canvas_around_the_centre(folder):
    result = run_in(folder, 'I = Matrix2Img(Matrix([[1, 0], [0, 1]])); ReshapeImg(I, 5, 3, Red); J = CopyImg(I);'
                            'ReshapeImg(J, 1, 1);')
    grown = pixels_of(result, "I")
    assert grown.shape == (3, 5, 4)
    # from the bottom: offset (3 - 2) // 2 = 0 rows, (5 - 2) // 2 = 1 column; so the top row is the clear colour
    assert (grown[0, :, :3] == [255, 0, 0]).all()
    assert (grown[1:, 1:3, 0] == [[255, 0], [0, 255]]).all() and (grown[1:, 1:3, 1] == [[255, 0], [0, 255]]).all()
    assert (grown[1:, [0, 3, 4], :3] == [255, 0, 0]).all()
    # cut to 1 x 1 from the bottom left at ((5 - 1) >> 1, (3 - 1) >> 1) = (2, 1): the bottom-up row 1, column 2
    cut = pixels_of(result, "J")
    assert cut.shape == (1, 1, 4) and (cut[0, 0, :3] == grown[1, 2, :3]).all()


def test_insert_img_counts_from_the_lower_left_and_copies_channels(folder):
    result = run_in(folder, 'T = Image(4, 3, Color(0, 0, 0, 1)); S = ReadImg("six.png"); InsertImg(T, S, 1, 0);'
                            'U = Image(4, 3); InsertImg(U, S, 0, 1, 3, 1);')
    t = pixels_of(result, "T")
    source = np.array(PILImage.open(folder / "six.png").convert("RGBA"))
    # the 3 x 2 source at x = 1, y = 0: the two bottom rows (rows 1 and 2 from the top), columns 1 .. 3
    assert (t[1:3, 1:4] == source).all() and (t[0] == [0, 0, 0, 255]).all() and (t[:, 0] == [0, 0, 0, 255]).all()
    u = pixels_of(result, "U")  # source red into target blue, at y = 1: the top two rows
    assert (u[0:2, 0:3, 2] == source[:, :, 0]).all() and (u[0:2, 0:3, :2] == 0).all() and (u[2] == [0, 0, 0, 255]).all()


@pytest.mark.parametrize("script, words", [
    ('InsertImg(T, S, 2, 0);', "does not fit"),
    ('InsertImg(T, T, 0, 0);', "into itself"),
    ('InsertImg(T, S, 0, 0, 5, 1);', "0 .. 4"),
    ('Img2Matrix(T, 5);', "1 .. 4"),
    ('Matrix2Img([Matrix([[1]]), Matrix([[1, 2]])], [1, 2]);', "differ in size"),
    ('Matrix2Img([Matrix([[1]])], [1, 2]);', "differ in length"),
    ('Img2Matrix(3);', "needs an image"),
])
def test_image_errors_name_the_problem(folder, script, words):
    with pytest.raises(ScriptError, match=words):
        run_in(folder, 'T = Image(4, 3); S = ReadImg("six.png");' + script)


def test_too_many_pixels_are_refused(folder, monkeypatch):
    from cgalab.clu import builtins_images

    monkeypatch.setattr(builtins_images, "MAX_RUN_PIXEL_BYTES", 4 * 100)
    with pytest.raises(ScriptError, match="MB of pixels"):
        run_in(folder, 'I = Image(10, 10); J = Image(1, 1);')


def test_a_changed_image_is_drawn_under_a_source_of_its_own(folder):
    result = run_in(folder, 'I = ReadImg("six.png"); :I; J = CopyImg(I); ResizeImg(J, 1, 1); :J; :I;')
    first, changed, again = result.scene
    assert first["source"] == "six.png" and "data" in first
    assert changed["source"] != "six.png" and changed["width"] == 1 and "data" in changed
    assert again["source"] == "six.png" and "data" not in again


def test_write_img_writes_a_new_file_and_reads_back(folder):
    run_in(folder, 'I = Matrix2Img(Matrix([[0, 1], [1, 0]])); WriteImg("made.png", I); WriteImg("made.bmp", I);')
    for name in ("made.png", "made.bmp"):
        back = np.array(PILImage.open(folder / name).convert("L"))
        assert (back == [[0, 255], [255, 0]]).all()


def test_write_img_refuses_the_users_files_and_the_image_first(folder):
    before = (folder / "six.png").read_bytes()
    with pytest.raises(ScriptError, match="cgalab did not write it"):
        run_in(folder, 'WriteImg("six.png", ReadImg("six.png"));')
    assert (folder / "six.png").read_bytes() == before
    with pytest.raises(ScriptError, match="file name first"):
        run_in(folder, 'WriteImg(ReadImg("six.png"), "x.png");')
    with pytest.raises(ScriptError, match="ends in none of"):
        run_in(folder, 'WriteImg("x.raw", ReadImg("six.png"));')


def test_latex_images_carry_their_text_and_colour(folder):
    result = run_in(folder, r':Red; SetLatexMagStep(6); I = GetLatexImg("$\int_0^1 f$", "int"); :I; ?s = Size(I);')
    entry, = result.scene
    image = result.variables["I"]
    assert image.latex == r"$\int_0^1 f$" and image.colour == [1, 0, 0, 1]
    assert entry["kind"] == "image" and entry["data"].startswith("data:image/svg+xml;base64,")
    svg = base64.b64decode(entry["data"].split(",", 1)[1]).decode()
    assert ">01 f</text>" in svg and 'fill="rgb(255,0,0)"' in svg
    # the estimate: the visible characters "0 1 f" (commands, $, ^, _ dropped) -> "01 f" is 4 wide, one line
    assert result.variables["s"] == [40, 20]
    with pytest.raises(ScriptError, match="no pixels here"):
        run_in(folder, 'I = GetLatexImg("x", "x"); Img2Matrix(I);')
    with pytest.raises(ScriptError, match="empty string"):
        run_in(folder, 'GetLatexImg("", "x");')
