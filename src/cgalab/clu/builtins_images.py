"""CLUCalc's images: reading, drawing, placing, changing and writing them.

The semantics follow CLUCalc 4.3's CLUCodeBase_BMP.cpp and OGLBitmap.cpp (CLULibs 2.3.0), where images are RGBA
bitmaps of bytes whose rows run from the bottom up (OpenGL's order): "x, y" of an image below count from its
lower left corner, and the rows of a matrix from its top.

**Values.** An image is a reference: ``Img2 = Img`` names the same image, and ``ResizeImg(Img, ...)`` changes
what both names show; ``CopyImg(Img)`` is a new image with the same pixels. ``Type(Img)`` is ``"image"``,
``Size(Img)`` is ``[width, height]``. An image drawn with ``:`` and changed afterwards is drawn as it is at the
end of the run (CLUCalc draws it as it was: a difference only for a script that changes an image after drawing
it).

**Reading.** ``ReadImg("name.png")`` reads an image file *next to the script* through the sandbox of
:mod:`cgalab.clu.script_files` (a relative name inside the script's folder, at most
:data:`~cgalab.clu.script_files.MAX_FILE_BYTES`, of :data:`MAX_PIXELS` pixels). Pillow decodes it (BMP, PNG,
JPEG, GIF ...); every ReadImg is a new image (CLUCalc loads the file again), read from the disk once per run.
``Image(w, h[, colour])`` is a new image of ``w`` x ``h`` pixels of the colour (default opaque black).

**Drawing.** ``:Img;`` or ``DrawImg(x, y, z, image)`` / ``DrawImg(P, image)`` (an image value, or a file name
read first) is an ``image`` entry of the scene at the image position (``SetImgPos(x, y, z)`` or
``SetImgPos(P)``), alignment (``SetImgAlign(h, v)``, 0 .. 1: which point of the image's box sits on the
position) and scale (``SetImgScale(s)``: one pixel is :data:`PIXEL` s units) then in effect. The scene carries
an image's PNG data once, in its first entry; later entries of the same ``source`` leave ``data`` out (an image
changed by a script has a ``source`` of its own). ``GetImgCoords(image)`` = ``[x0, y0, z0, x1, y1, z1]``: the
lower left and upper right corners of that box.

**Pixels and matrices** (CLUCalc's BMP2MatrixFunc and Matrix2BMPFunc):

- ``Img2Matrix(img)``: a height x width matrix of the mean of red, green and blue / 255 (row 1: the top row);
  ``Img2Matrix(img, c)``: channel ``c`` (1 red, 2 green, 3 blue, 4 alpha) / 255;
- ``Matrix2Img(M)``: a grey, opaque image of M's entries (clamped to [0, 1], times 255, rounded; NaN is 0);
  ``Matrix2Img(M, c)``: only channel ``c`` set, the others 0, and opaque unless ``c`` is 4 (alpha);
  ``Matrix2Img([M1, M2, ...], [c1, c2, ...])``: up to four matrices of one size into the channels given, the rest
  0 and alpha 255 unless set. As in CLUCalc, lists of one matrix make a grey image (its channel is not read).

**Changing an image in place** (OGLBitmap.cpp):

- ``ResizeImg(img, w, h)``: scaled to ``w`` x ``h`` pixels (bilinear, DevIL's triangle filter; the sizes are
  cut to whole numbers and must be at least 1);
- ``ReshapeImg(img, w, h[, colour])``: the canvas made ``w`` x ``h`` around the image's centre, cut where it
  shrinks and filled with the colour (default opaque black) where it grows; along each axis the extra or cut
  pixels split with the odd one at the top or right;
- ``InsertImg(target, source, x, y[, tc, sc])``: ``source`` written into ``target`` with its lower left corner at
  pixel (x, y); with channels (1 .. 4), only the source's channel ``sc`` into the target's ``tc`` (a channel 0:
  whole pixels). The source must fit inside the target and be another image.

**Writing.** ``WriteImg("name.png", img)`` writes the image next to the script in the format of the name's
extension (:data:`FORMATS`), under the rules of :mod:`cgalab.clu.script_files`: only a new file, or one that
cgalab wrote and nobody changed since; a file the user has is never replaced (an error says so).

**LaTeX.** ``GetLatexImg(latex, name)`` is the image of a LaTeX text in the current colour (CLUCalc runs LaTeX
and dvips and fills the glyphs with the colour; cgalab runs no external program): the image keeps the text
(``latex``) and colour (``colour``), and its scene entry's ``data`` is an SVG of the text's visible characters
(LaTeX's commands, braces and ``$ ^ _`` left out), as the viewer draws DrawLatex's text until it typesets LaTeX.
Its size is an estimate (:func:`latex_size`) at the scale of ``SetLatexMagStep``; what needs its pixels
(Img2Matrix, ResizeImg, InsertImg, WriteImg ...) says that it has none here.
"""

from __future__ import annotations

import base64
import io
import math
import re
from typing import Any

import numpy as np

from cgalab.clu import scene, script_files
from cgalab.clu.builtins_session import Session, number
from cgalab.clu.builtins_spaces import euclidean
from cgalab.clu.limits import HeldList
from cgalab.clu.values import Colour, OperandError, describe, integer, is_number

MAX_PIXELS = 2048 * 2048  # of one image
MAX_RUN_PIXEL_BYTES = 128 << 20  # of all the images a run makes (4 bytes a pixel)
#: one pixel's width in scene units at SetImgScale(1)
PIXEL = 0.01
#: WriteImg's file formats by extension (Pillow's names); CLUCalc's DevIL also wrote .raw, .eps and .jps
FORMATS = {
    ".bmp": "BMP",
    ".png": "PNG",
    ".jpg": "JPEG",
    ".jpeg": "JPEG",
    ".tga": "TGA",
    ".tif": "TIFF",
    ".tiff": "TIFF",
    ".pcx": "PCX",
    ".sgi": "SGI",
    ".gif": "GIF",
    ".ppm": "PPM",
}
_WITHOUT_ALPHA = ("JPEG", "PCX", "PPM", "GIF")


class Image(scene.Image):
    """A script's image: RGBA pixels (``pixels``, rows from the top, uint8, shared until changed) and the name
    the scene knows it by, or a LaTeX text (``latex``) without pixels. A :class:`cgalab.clu.scene.Image`, so
    that ``:`` draws it; its ``name``, ``width``, ``height`` and ``data`` are read when the scene is built."""

    source: str
    pixels: np.ndarray | None
    _data: str | None
    pristine: bool
    latex: str | None
    colour: list[float] | None
    _size: tuple[int, int]

    def __init__(
        self,
        source: str,
        pixels: np.ndarray | None,
        data: str | None = None,
        *,
        pristine: bool = False,
        latex: str | None = None,
        colour: list[float] | None = None,
        size: tuple[int, int] = (0, 0),
    ) -> None:
        object.__setattr__(self, "source", source)
        object.__setattr__(self, "pixels", pixels)
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "pristine", pristine)  # the pixels of the file ``source`` as read
        object.__setattr__(self, "latex", latex)
        object.__setattr__(self, "colour", colour)
        object.__setattr__(self, "_size", size if pixels is None else (pixels.shape[1], pixels.shape[0]))

    @property
    def name(self) -> str:
        return self.source if self.pristine else f"{self.source}#{id(self):x}"

    @property
    def width(self) -> int:
        return int(self._size[0])

    @property
    def height(self) -> int:
        return int(self._size[1])

    @property
    def data(self) -> str | None:  # type: ignore[override]  # None: an image with neither pixels nor LaTeX
        """The pixels as a PNG data URL (made once per change); a LaTeX image's text as an SVG data URL."""
        if self._data is None and self.latex is not None:
            object.__setattr__(
                self, "_data", _latex_svg(self.latex, self.colour or [0, 0, 0, 1], self.width, self.height)
            )
        if self._data is None and self.pixels is not None:
            from PIL import Image as PILImage

            encoded = io.BytesIO()
            PILImage.fromarray(self.pixels, "RGBA").save(encoded, format="PNG")
            object.__setattr__(
                self, "_data", "data:image/png;base64," + base64.b64encode(encoded.getvalue()).decode("ascii")
            )
        return self._data

    def change(self, pixels: np.ndarray) -> None:
        """Give the image new pixels (ResizeImg, ReshapeImg, InsertImg change it in place)."""
        object.__setattr__(self, "pixels", pixels)
        object.__setattr__(self, "_data", None)
        object.__setattr__(self, "pristine", False)
        object.__setattr__(self, "_size", (pixels.shape[1], pixels.shape[0]))


def _made(session: Session, width: int, height: int, what: str) -> None:
    """Count an image of ``width`` x ``height`` a built-in is about to make (limits :data:`MAX_PIXELS` and
    :data:`MAX_RUN_PIXEL_BYTES`)."""
    if width * height > MAX_PIXELS:
        raise OperandError(f"{what}: an image of {width} x {height} pixels is more than the {MAX_PIXELS} allowed")
    session.pixel_bytes += 4 * width * height
    if session.pixel_bytes > MAX_RUN_PIXEL_BYTES:
        raise OperandError(
            f"{what}: the script's images exceed the {MAX_RUN_PIXEL_BYTES >> 20} MB of pixels a run may make"
        )


def _image(session: Session, value: Any, what: str = "this") -> Image:
    if isinstance(value, Image):
        return value
    if isinstance(value, str):
        return read_img(session, value)
    raise OperandError(f"{what} needs an image or an image file name, got {describe(value)}")


def _pixels(value: Any, what: str) -> np.ndarray:
    """The pixels of an image value, or an error (not an image; a LaTeX image, which has none here)."""
    if not isinstance(value, Image):
        raise OperandError(f"{what} needs an image, got {describe(value)}")
    if value.pixels is None:
        raise OperandError(f"{what}: GetLatexImg's image has no pixels here (the viewer draws its LaTeX)")
    return value.pixels


# ------------------------------------------------------------------------------------------------ reading
def read_img(session: Session, name: Any) -> Image:
    """ReadImg(name): the image file ``name`` next to the script (see the module)."""
    if isinstance(name, str) and name in session.images:
        pixels, data = session.images[name]
        return Image(name, pixels, data, pristine=True)
    path = script_files.readable(session.folder, name, "ReadImg")
    try:
        from PIL import Image as PILImage
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib here
        raise OperandError(
            "ReadImg: images are not supported here (Pillow, which decodes them, is not installed)"
        ) from None
    data = path.read_bytes()
    script_files.count_read(session, len(data), "ReadImg")
    try:
        with PILImage.open(io.BytesIO(data)) as opened:
            width, height = opened.size
            if width * height > MAX_PIXELS:
                raise OperandError(f"ReadImg: {name!r} has {width} x {height} pixels, more than {MAX_PIXELS}")
            pixels = np.array(opened.convert("RGBA"), dtype=np.uint8)
    except OperandError:
        raise
    except Exception as error:  # Pillow's errors for what it cannot decode
        raise OperandError(f"ReadImg: {name!r} is not an image Pillow can read ({type(error).__name__})") from None
    _made(session, width, height, "ReadImg")
    pixels.setflags(write=False)
    image = Image(str(name), pixels, pristine=True)
    session.images[str(name)] = (pixels, image.data)
    return image


def new_image(session: Session, width: Any, height: Any, colour: Any = None) -> Image:
    """Image(w, h[, colour]): a new image of ``w`` x ``h`` pixels of one colour (default opaque black)."""
    w = integer(width, "Image's width", 1, MAX_PIXELS)
    h = integer(height, "Image's height", 1, MAX_PIXELS)
    fill = _bytes_of(colour if colour is not None else Colour(0, 0, 0, 1), "Image")
    _made(session, w, h, "Image")
    return Image("Untitled.png", np.broadcast_to(fill, (h, w, 4)).copy())


# ------------------------------------------------------------------------------------------------ drawing
def draw_img(session: Session, *args: Any) -> None:
    """DrawImg(x, y, z, image) or DrawImg(P, image) (image: an image value or a file name next to the script)."""
    if len(args) == 4 and all(is_number(a) for a in args[:3]):
        position = [float(number(a, "DrawImg's position")) for a in args[:3]]
    elif len(args) == 2:
        position = [float(v) for v in euclidean(args[0], "DrawImg")]
    else:
        raise OperandError("DrawImg takes (x, y, z, image) or (P, image)")
    image = _image(session, args[-1], "DrawImg")
    session.set_state(image_position=tuple(position))
    session._draw(image, "DrawImg")


def set_img_pos(session: Session, *args: Any) -> None:
    """SetImgPos(x, y, z) or SetImgPos(P): where images drawn next are placed."""
    if len(args) == 3:
        position = tuple(float(number(a, "SetImgPos")) for a in args)
    else:
        position = tuple(float(v) for v in euclidean(args[0], "SetImgPos"))
    session.set_state(image_position=position)


def set_img_align(session: Session, horizontal: Any, vertical: Any) -> None:
    """SetImgAlign(h, v): 0 .. 1, the point of the image's box at its position (0, 0: lower left)."""
    session.set_state(image_align=(float(number(horizontal, "SetImgAlign")), float(number(vertical, "SetImgAlign"))))


def set_img_scale(session: Session, scale: Any) -> None:
    """SetImgScale(s): the size of images drawn next (1: one pixel is 0.01 units)."""
    s = float(number(scale, "SetImgScale"))
    if not 0 < s < 1e6:
        raise OperandError(f"SetImgScale needs a scale > 0, got {s:g}")
    session.set_state(image_scale=s)


def get_img_coords(session: Session, image: Any) -> HeldList:
    """GetImgCoords(image) = [x0, y0, z0, x1, y1, z1]: the corners of its box (see the module)."""
    image = _image(session, image, "GetImgCoords")
    state = session.current_state()
    x, y, z = state.get("image_position", (0.0, 0.0, 0.0))
    h, v = state.get("image_align", (0.0, 0.0))
    scale = state.get("image_scale", 1.0)
    width, height = image.width * PIXEL * scale, image.height * PIXEL * scale
    x0, y0 = x - h * width, y - v * height
    return HeldList([x0, y0, z, x0 + width, y0 + height, z])


def img_size(image: Any) -> HeldList:
    """Size(image) = [width, height] in pixels (CLUCalc's SizeFunc)."""
    if not isinstance(image, Image):
        raise OperandError(f"an image is needed, got {describe(image)}")
    return HeldList([float(image.width), float(image.height)])


# ------------------------------------------------------------------------------------------------ matrices
def _matrix_module() -> Any:
    from cgalab.clu import builtins_matrices

    return builtins_matrices


def _channel(value: Any, what: str) -> int:
    return integer(value, f"{what}'s channel (1 red, 2 green, 3 blue, 4 alpha)", 1, 4)


def img_to_matrix(session: Session, image: Any, channel: Any = None) -> Any:
    """Img2Matrix(img[, c]): see the module."""
    pixels = _pixels(image, "Img2Matrix")
    session.reserve(pixels.shape[0] * pixels.shape[1], "Img2Matrix")
    if channel is None:
        values = pixels[:, :, :3].astype(float).sum(axis=2) / (3 * 255.0)
    else:
        values = pixels[:, :, _channel(channel, "Img2Matrix") - 1] / 255.0
    return _matrix_module().Matrix(values)


def _to_bytes(values: np.ndarray) -> np.ndarray:
    """Matrix entries as bytes: clamped to [0, 1], times 255, rounded half up (NaN: 0)."""
    scaled = np.nan_to_num(values * 255.0, nan=0.0)
    return np.floor(np.clip(scaled, 0.0, 255.0) + 0.5).astype(np.uint8)


def _matrix_array(value: Any, what: str) -> np.ndarray:
    if not isinstance(value, _matrix_module().Matrix):
        raise OperandError(f"{what} needs a matrix, got {describe(value)}")
    return value.array


def matrix_to_img(session: Session, matrices: Any, channels: Any = None) -> Image:
    """Matrix2Img(M), Matrix2Img(M, c), Matrix2Img([M1, ...], [c1, ...]): see the module."""
    if isinstance(matrices, list) and isinstance(channels, list):
        if len(matrices) != len(channels):
            raise OperandError("Matrix2Img: the list of matrices and the list of channels differ in length")
        if not 1 <= len(matrices) <= 4:
            raise OperandError(f"Matrix2Img takes one to four matrices, got {len(matrices)}")
        arrays = [_matrix_array(m, f"Matrix2Img's entry {k + 1}") for k, m in enumerate(matrices)]
        picked = [_channel(c, "Matrix2Img") for c in channels]
        if any(a.shape != arrays[0].shape for a in arrays):
            raise OperandError("Matrix2Img: the matrices differ in size")
        if len(arrays) == 1:  # CLUCalc: one matrix in a list is grey, its channel unread
            return matrix_to_img(session, matrices[0])
        rows, cols = arrays[0].shape
        _made(session, cols, rows, "Matrix2Img")
        pixels = np.zeros((rows, cols, 4), dtype=np.uint8)
        pixels[:, :, 3] = 255
        for array, channel in zip(arrays, picked):
            pixels[:, :, channel - 1] = _to_bytes(array)
        return Image("Matrix2Img", pixels)
    array = _matrix_array(matrices, "Matrix2Img")
    rows, cols = array.shape
    _made(session, cols, rows, "Matrix2Img")
    pixels = np.zeros((rows, cols, 4), dtype=np.uint8)
    if channels is None:
        pixels[:, :, :3] = _to_bytes(array)[:, :, None]
        pixels[:, :, 3] = 255
    else:
        channel = _channel(channels, "Matrix2Img")
        pixels[:, :, channel - 1] = _to_bytes(array)
        if channel < 4:
            pixels[:, :, 3] = 255
    return Image("Matrix2Img", pixels)


# ------------------------------------------------------------------------------------------------ changes
def copy_img(session: Session, image: Any) -> Image:
    """CopyImg(img): a new image with the same pixels (or LaTeX text)."""
    if not isinstance(image, Image):
        raise OperandError(f"CopyImg needs an image, got {describe(image)}")
    return Image(
        image.source,
        image.pixels,
        image._data,
        pristine=image.pristine,
        latex=image.latex,
        colour=image.colour,
        size=(image.width, image.height),
    )


def _new_size(width: Any, height: Any, what: str) -> tuple[int, int]:
    """CLUCalc's sizes: numbers > 0, cut to whole numbers, which must then be at least 1."""
    sizes = []
    for value, side in ((width, "width"), (height, "height")):
        x = float(number(value, what))
        if not x > 0:
            raise OperandError(f"{what}: the new {side} of the image must be greater than zero, got {x:g}")
        if not math.isfinite(x) or int(x) < 1 or int(x) > MAX_PIXELS:
            raise OperandError(f"{what}: cannot make an image {x:g} pixels in {side}")
        sizes.append(int(x))
    return sizes[0], sizes[1]


def resize_img(session: Session, image: Any, width: Any, height: Any) -> None:
    """ResizeImg(img, w, h): see the module."""
    pixels = _pixels(image, "ResizeImg")
    w, h = _new_size(width, height, "ResizeImg")
    _made(session, w, h, "ResizeImg")
    from PIL import Image as PILImage

    scaled = PILImage.fromarray(pixels, "RGBA").resize((w, h), PILImage.Resampling.BILINEAR)
    image.change(np.array(scaled, dtype=np.uint8))


def _bytes_of(colour: Any, what: str) -> np.ndarray:
    """A colour as RGBA bytes (DevIL's clear colour: each component times 255, cut)."""
    if not isinstance(colour, Colour):
        raise OperandError(f"{what} needs a colour (Red, Color(r, g, b) ...), got {describe(colour)}")
    return np.array([int(min(max(c, 0.0), 1.0) * 255) for c in colour.rgba()], dtype=np.uint8)


def reshape_img(session: Session, image: Any, width: Any, height: Any, colour: Any = None) -> None:
    """ReshapeImg(img, w, h[, colour]): see the module."""
    pixels = _pixels(image, "ReshapeImg")
    w, h = _new_size(width, height, "ReshapeImg")
    fill = _bytes_of(colour if colour is not None else Colour(0, 0, 0, 1), "ReshapeImg")
    _made(session, w, h, "ReshapeImg")
    bottom_up = pixels[::-1]
    old_h, old_w = bottom_up.shape[:2]
    canvas = np.broadcast_to(fill, (h, w, 4)).copy()
    # per axis: the old pixels at offset (new - old) // 2 where the canvas grows, cut from (old - new) // 2
    # where it shrinks, counted from the bottom and the left (DevIL's ILU_CENTER)
    y_to, y_from = max((h - old_h) // 2, 0), max((old_h - h) // 2, 0)
    x_to, x_from = max((w - old_w) // 2, 0), max((old_w - w) // 2, 0)
    rows, cols = min(h, old_h), min(w, old_w)
    canvas[y_to : y_to + rows, x_to : x_to + cols] = bottom_up[y_from : y_from + rows, x_from : x_from + cols]
    image.change(np.ascontiguousarray(canvas[::-1]))


def insert_img(session: Session, target: Any, source: Any, x: Any, y: Any, *channels: Any) -> None:
    """InsertImg(target, source, x, y[, tc, sc]): see the module."""
    into = _pixels(target, "InsertImg's target")
    piece = _pixels(source, "InsertImg's source")
    if len(channels) not in (0, 2):
        raise OperandError("InsertImg takes 4 or 6 arguments: target, source, x, y[, target channel, source channel]")
    left = integer(x, "InsertImg's x position", 0, 1 << 30)
    bottom = integer(y, "InsertImg's y position", 0, 1 << 30)
    picked = [integer(c, "InsertImg's channel (0: whole pixels, 1 .. 4)", 0, 4) - 1 for c in channels]
    if target is source:
        raise OperandError("InsertImg: cannot insert an image into itself")
    height, width = into.shape[:2]
    rows, cols = piece.shape[:2]
    if left + cols > width or bottom + rows > height:
        raise OperandError(
            f"InsertImg: a {cols} x {rows} image at ({left}, {bottom}) does not fit into a {width} x {height} image"
        )
    changed = into.copy()
    bottom_up, source_up = changed[::-1], piece[::-1]  # views: writing them writes ``changed``
    block = bottom_up[bottom : bottom + rows, left : left + cols]
    if picked and min(picked) >= 0:
        block[:, :, picked[0]] = source_up[:, :, picked[1]]
    else:
        block[:, :, :] = source_up
    target.change(changed)


# ------------------------------------------------------------------------------------------------ writing
def write_img(session: Session, name: Any, image: Any) -> None:
    """WriteImg(name, img): see the module (CLUCalc's order: the file name first)."""
    if isinstance(name, Image) and isinstance(image, str):
        raise OperandError(
            'WriteImg takes the file name first: WriteImg("name.png", image) (CLUCalc 4.3 refuses the image first too)'
        )
    if not isinstance(name, str):
        raise OperandError(f"WriteImg needs a file name first, got {describe(name)}")
    pixels = _pixels(image, "WriteImg")
    suffix = ("." + name.rsplit(".", 1)[-1].lower()) if "." in name else ""
    kind = FORMATS.get(suffix)
    if kind is None:
        raise OperandError(f"WriteImg: cannot write {name!r}: the name ends in none of {', '.join(sorted(FORMATS))}")
    from PIL import Image as PILImage

    picture = PILImage.fromarray(pixels, "RGBA")
    if kind in _WITHOUT_ALPHA:
        picture = picture.convert("RGB")
    encoded = io.BytesIO()
    try:
        picture.save(encoded, format=kind)
    except (OSError, ValueError) as error:
        raise OperandError(f"WriteImg: Pillow cannot write {name!r} as {kind} ({error})") from None
    script_files.write(session, name, encoded.getvalue(), "WriteImg")


# ------------------------------------------------------------------------------------------------ LaTeX
_COMMAND = re.compile(r"\\[A-Za-z]+\*?|\\.|[{}$^_&~]")


def latex_size(text: str, scale: float) -> tuple[int, int]:
    """An estimate of the pixels of ``text`` set by LaTeX at ``scale`` (SetLatexMagStep's, 1 at CLUCalc's
    default): 10 pixels a visible character of its longest line (lines split at ``\\\\``), 20 a line."""
    lines = [_COMMAND.sub("", line).strip() for line in text.split("\\\\")]
    widest = max((len(line) for line in lines), default=1)
    return max(1, round(10 * max(widest, 1) * scale)), max(1, round(20 * len(lines) * scale))


def _latex_svg(text: str, colour: list[float], width: int, height: int) -> str:
    """An SVG data URL of ``text``'s visible characters (:func:`latex_size`'s lines) in ``colour``, on a clear
    ground: what the viewer draws until it renders the LaTeX itself."""
    from xml.sax.saxutils import escape

    lines = [_COMMAND.sub("", line).strip() for line in text.split("\\\\")]
    step = height / max(len(lines), 1)
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in colour)
    fill = f"rgb({round(255 * r)},{round(255 * g)},{round(255 * b)})"
    rows = "".join(f'<text x="0" y="{(k + 0.8) * step:.1f}">{escape(line)}</text>' for k, line in enumerate(lines))
    svg = (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}">'
        f'<g font-family="serif" font-size="{0.8 * step:.1f}" fill="{fill}" fill-opacity="{a:g}">{rows}</g></svg>'
    )
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def get_latex_img(session: Session, text: Any, name: Any) -> Image:
    """GetLatexImg(latex, name): see the module."""
    if not isinstance(text, str) or not isinstance(name, str):
        raise OperandError(
            f"GetLatexImg takes two strings (the LaTeX text and its name), got {describe(text)} and {describe(name)}"
        )
    if not text:
        raise OperandError("GetLatexImg: an empty string cannot be rendered")
    if not name:
        raise OperandError("GetLatexImg: a name for the LaTeX text has to be given")
    text = text[:10_000]
    return Image(f"latex:{name}", None, latex=text, colour=session.colour(), size=latex_size(text, session.latex_scale))
