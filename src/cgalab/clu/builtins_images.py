"""CLUCalc's images: ``ReadImg``, ``DrawImg``, ``SetImgPos``, ``SetImgAlign``, ``SetImgScale``, ``GetImgCoords``.

``ReadImg("name.png")`` reads an image file *next to the script* and nothing else: the name must be a relative
path inside the script's folder (no ``..``, no absolute path, no drive, nothing that resolves, through symbolic
links, outside the folder), of at most :data:`MAX_FILE_BYTES` bytes and :data:`MAX_PIXELS` pixels, and a run
reads at most :data:`MAX_RUN_BYTES` of images in all. A script run without a folder (``clu.run(source)`` of a
string) cannot read images. Decoding uses Pillow (BMP, PNG, JPEG, GIF ...); where it is not installed, ReadImg
says so. The image is kept as a PNG data URL; drawn with ``:Img;`` or ``DrawImg(...)`` it becomes an ``image``
entry of the scene at the image position (``SetImgPos(x, y, z)`` or ``SetImgPos(P)``), alignment
(``SetImgAlign(h, v)``, 0 .. 1: where the image's box sits on its position) and scale (``SetImgScale(s)``, one
pixel is 0.01 s units) then in effect. The scene carries an image's data once, in its first entry; later
entries of the same ``source`` leave ``data`` out.

``DrawImg(x, y, z, image)`` / ``DrawImg(P, image)`` draws an image value, or reads a file name first.
``GetImgCoords(image)`` = ``[x0, y0, z0, x1, y1, z1]``: the lower left and upper right corners of the image's
box at the position, alignment and scale in effect, one pixel 0.01 units wide at scale 1 (the viewer's size).
"""

from __future__ import annotations

import base64
import io
import pathlib
from typing import Any

from cgalab.clu.builtins_session import Session, number
from cgalab.clu.builtins_spaces import euclidean
from cgalab.clu.limits import HeldList
from cgalab.clu.scene import Image
from cgalab.clu.values import OperandError, describe, is_number

MAX_FILE_BYTES = 8 << 20
MAX_PIXELS = 2048 * 2048
MAX_RUN_BYTES = 32 << 20  # of image files read, and again of their PNG data, per run
#: one pixel's width in scene units at SetImgScale(1)
PIXEL = 0.01


def safe_path(folder: pathlib.Path | None, name: Any) -> pathlib.Path:
    """The file ``name`` in ``folder``, or an :class:`OperandError`: a relative name, no ``..``, inside the
    folder after resolving symbolic links, a regular file of at most :data:`MAX_FILE_BYTES`."""
    if not isinstance(name, str):
        raise OperandError(f"ReadImg needs a file name (a string), got {describe(name)}")
    if folder is None:
        raise OperandError("ReadImg reads files next to the script: this run has no script folder (run a file)")
    if not name or "\x00" in name or len(name) > 255:
        raise OperandError("ReadImg needs a file name of 1 to 255 characters")
    relative = pathlib.PurePosixPath(name.replace("\\", "/"))
    if relative.is_absolute() or ":" in name or any(part in ("..", "") for part in relative.parts):
        raise OperandError(f"ReadImg reads only files in the script's folder: {name!r} is not a plain relative name")
    root = folder.resolve()
    path = (root / pathlib.Path(*relative.parts)).resolve()
    if root != path and root not in path.parents:
        raise OperandError(f"ReadImg: {name!r} leads outside the script's folder")
    if not path.is_file():
        raise OperandError(f"ReadImg: there is no file {name!r} next to the script")
    size = path.stat().st_size
    if size > MAX_FILE_BYTES:
        raise OperandError(f"ReadImg: {name!r} has {size} bytes, more than the {MAX_FILE_BYTES} allowed")
    return path


def read_img(session: Session, name: Any) -> Image:
    """ReadImg(name): the image file ``name`` next to the script (see the module)."""
    if isinstance(name, str) and name in session.images:
        return session.images[name]
    path = safe_path(session.folder, name)
    try:
        from PIL import Image as PILImage
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib here
        raise OperandError("ReadImg: images are not supported here (Pillow, which decodes them, is not "
                           "installed)") from None
    data = path.read_bytes()
    if session.image_bytes + len(data) > MAX_RUN_BYTES:
        raise OperandError(f"ReadImg: the script's images exceed {MAX_RUN_BYTES >> 20} MB")
    try:
        with PILImage.open(io.BytesIO(data)) as opened:
            width, height = opened.size
            if width * height > MAX_PIXELS:
                raise OperandError(f"ReadImg: {name!r} has {width} x {height} pixels, more than {MAX_PIXELS}")
            picture = opened.convert("RGBA")
            encoded = io.BytesIO()
            picture.save(encoded, format="PNG")
    except OperandError:
        raise
    except Exception as error:  # Pillow's errors for what it cannot decode
        raise OperandError(f"ReadImg: {name!r} is not an image Pillow can read ({type(error).__name__})") from None
    session.image_bytes += len(data) + len(encoded.getvalue())
    if session.image_bytes > 2 * MAX_RUN_BYTES:
        raise OperandError(f"ReadImg: the script's images exceed {MAX_RUN_BYTES >> 20} MB")
    image = Image(str(name), int(width), int(height),
                  "data:image/png;base64," + base64.b64encode(encoded.getvalue()).decode("ascii"))
    session.images[str(name)] = image
    return image


def _image(session: Session, value: Any) -> Image:
    if isinstance(value, Image):
        return value
    if isinstance(value, str):
        return read_img(session, value)
    raise OperandError(f"an image or an image file name is needed, got {describe(value)}")


def draw_img(session: Session, *args: Any) -> None:
    """DrawImg(x, y, z, image) or DrawImg(P, image) (image: a ReadImg value or a file name next to the script)."""
    if len(args) == 4 and all(is_number(a) for a in args[:3]):
        position = [float(number(a, "DrawImg's position")) for a in args[:3]]
    elif len(args) == 2:
        position = [float(v) for v in euclidean(args[0], "DrawImg")]
    else:
        raise OperandError("DrawImg takes (x, y, z, image) or (P, image)")
    session.set_state(image_position=tuple(position))
    session._draw(_image(session, args[-1]), "DrawImg")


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
    image = _image(session, image)
    state = session.current_state()
    x, y, z = state.get("image_position", (0.0, 0.0, 0.0))
    h, v = state.get("image_align", (0.0, 0.0))
    scale = state.get("image_scale", 1.0)
    width, height = image.width * PIXEL * scale, image.height * PIXEL * scale
    x0, y0 = x - h * width, y - v * height
    return HeldList([x0, y0, z, x0 + width, y0 + height, z])


def img_size(image: Any) -> HeldList:
    """Size of an image: [width, height] in pixels."""
    if not isinstance(image, Image):
        raise OperandError(f"an image is needed, got {describe(image)}")
    return HeldList([float(image.width), float(image.height)])
