"""CLUCalc's data files next to the script: ``ReadData``, ``ReadVar`` and ``WriteVar`` (CLUCodeBase_File.cpp of
CLUCalc 4.3), through the sandbox of :mod:`cgalab.clu.script_files` (names inside the script's folder, size
limits; writing only new files or files cgalab wrote and nobody changed since).

``ReadData(name[, separator])``: a text file of numbers as a list of its lines, each the list of the numbers on
it. Values are split at the separator (the first character of the string; default a space) and at line ends;
each piece is read as C's ``%lg`` reads it (its leading number: ``"1.5kg"`` is 1.5; a piece without one, such as
a tab between numbers when the separator is a space, is skipped). As in CLUCalc, every line end starts a new
line, so a file that ends with one ends with an empty list. A value that is not finite is an error.

``WriteVar(name, value[, compression])``: the value as CLUCalc's XML (``<clu_data version="1.0">`` holding one
``<var type=...>``: ``int``, ``double``, ``string``, ``matrix`` (``rows``, ``cols``, the entries row by row),
``multivector`` (``bid`` E3, P3 or N3; ``idx`` and the coefficients of its non-zero blades) and ``list`` (its
entries as ``var``s)); a vertex list (what DrawCircleSurface, DrawPointSurface ... give) is cgalab's own
``<var type="shape" kind=...>`` holding its drawing's parameters as JSON, since its triangles are made by the
viewer (CLUCalc writes a ``vertex_list`` of vertices, normals and colours, which cgalab cannot read yet);
``compression`` 1 .. 9 gzips the file (libxml2's, which CLUCalc uses). cgalab writes numbers with 17 digits
(CLUCalc's doubles with ``%g``'s 6) and multivectors with cgalab's blade order in ``idx`` and the blades' names
in ``blades`` (CLUCalc's own blade order is not matched yet). The result is ``"OK"``, or, as in CLUCalc, the
message of what went wrong: a type it cannot write (colours, images ... : "Writing variables of type 'color' is
not implemented, yet."), or a file the sandbox does not let it write. The arguments
themselves (no file name, a compression outside 0 .. 9) are errors of the script.

``ReadVar(name, variable)``: reads such a file into ``variable`` (a name, made if it is new: the interpreter
passes it, :meth:`cgalab.clu.interpreter.Interpreter`) and gives ``"OK"``; where the file is missing or holds no
CLU data, the variable stays as it was and the result is CLUCalc's message, so that ``if (ReadVar("f.xml", x) !=
"OK") { ...build x...; WriteVar("f.xml", x); }`` builds the value on the first run and reads it afterwards.
"""

from __future__ import annotations

import gzip
import json
import math
import re
import xml.etree.ElementTree as ElementTree
from typing import Any

import numpy as np

from cgalab.algebra import CGA, G3, P3, MultiVector
from cgalab.clu import script_files
from cgalab.clu.builtins_session import Session
from cgalab.clu.limits import HeldList, HeldStr
from cgalab.clu.scene import Shape
from cgalab.clu.values import Colour, OperandError, describe, integer

#: the deepest nesting of lists a data file may hold
MAX_DEPTH = 64
_ALGEBRAS = {"E3": G3, "P3": P3, "N3": CGA}
_NAMES = {id(algebra): name for name, algebra in _ALGEBRAS.items()}
_LEADING = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|\s*[+-]?(?:inf(?:inity)?|nan)", re.I)


# ------------------------------------------------------------------------------------------------ ReadData
def _leading_number(piece: str) -> float | None:
    found = _LEADING.match(piece)
    return float(found.group()) if found else None


def read_data(session: Session, name: Any, separator: Any = " ") -> HeldList:
    """ReadData(name[, separator]): see the module."""
    if not isinstance(separator, str) or not separator:
        raise OperandError(f"ReadData's separator is a string of one character, got {describe(separator)}")
    path = script_files.readable(session.folder, name, "ReadData")
    raw = path.read_bytes()
    script_files.count_read(session, len(raw), "ReadData")
    text = raw.decode("latin-1")  # CLUCalc reads bytes
    session.reserve(len(text) // 2 + 1, "ReadData")
    lines = HeldList()
    for number, line in enumerate(text.split("\n"), 1):
        row = HeldList()
        for piece in line.split(separator[0]):
            value = _leading_number(piece) if piece else None
            if value is None:
                continue
            if not math.isfinite(value):
                raise OperandError(
                    f"ReadData: line {number} of {name!r} holds {piece.strip()!r}, which is not a finite number"
                )
            row.append(value)
        lines.append(row)
    return lines


# ------------------------------------------------------------------------------------------------ WriteVar
class _Unwritable(Exception):
    """A value CLUCalc's WriteVar cannot write: its message is WriteVar's result."""


def _type_name(value: Any) -> str:
    from cgalab.clu.builtins_lists import type_name

    return str(type_name(value))


def _element(value: Any, depth: int = 0) -> ElementTree.Element:
    if depth > MAX_DEPTH:
        raise _Unwritable(f"Lists nest deeper than {MAX_DEPTH}.")
    element = ElementTree.Element("var")
    if isinstance(value, bool) or (isinstance(value, float) and value.is_integer() and abs(value) < 2**31):
        element.set("type", "int")
        element.text = str(int(value))
    elif isinstance(value, float):
        if not math.isfinite(value):
            raise _Unwritable("Writing a number that is not finite is not possible.")
        element.set("type", "double")
        element.text = repr(value)
    elif isinstance(value, str):
        element.set("type", "string")
        element.text = str(value)
    elif isinstance(value, list):
        element.set("type", "list")
        element.extend([_element(entry, depth + 1) for entry in value])
    elif isinstance(value, MultiVector) and value.batch_shape == () and id(value.algebra) in _NAMES:
        element.set("type", "multivector")
        element.set("bid", _NAMES[id(value.algebra)])
        blades = [
            (k, name, float(value[name]))
            for k, name in enumerate(value.algebra.blade_names)
            if name in value.type.names and float(value[name]) != 0.0
        ]
        element.set("idx", "".join(f"{k} " for k, _, _ in blades))
        element.set("blades", " ".join(name for _, name, _ in blades))
        element.text = "".join(f"{c!r} " for _, _, c in blades)
    elif hasattr(value, "array") and getattr(value.array, "ndim", 0) == 2:
        array = np.asarray(value.array, dtype=float)
        element.set("type", "matrix")
        element.set("rows", str(array.shape[0]))
        element.set("cols", str(array.shape[1]))
        element.text = "".join(f"{float(v)!r} " for v in array.ravel())
    elif isinstance(value, Shape):  # a vertex list: cgalab's own element (its geometry is the viewer's)
        element.set("type", "shape")
        element.set("kind", value.kind)
        element.text = json.dumps(value.parameters, default=_plain_json, allow_nan=False)
    else:
        kind = "color" if isinstance(value, Colour) else _type_name(value)
        raise _Unwritable(f"Writing variables of type '{kind}' is not implemented, yet.")
    return element


def _plain_json(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return list(value)
    raise _Unwritable(f"Writing a vertex list holding {describe(value)} is not implemented, yet.")


def write_var(session: Session, name: Any, value: Any, compression: Any = 0.0) -> HeldStr:
    """WriteVar(name, value[, compression]): see the module."""
    if not isinstance(name, str):
        raise OperandError(f"WriteVar: the first argument has to be the file name, got {describe(name)}")
    level = integer(compression, "WriteVar's compression (0: none .. 9: most)", 0, 9)
    root = ElementTree.Element("clu_data", version="1.0")
    try:
        root.append(_element(value))
    except _Unwritable as error:
        return HeldStr(str(error))
    except ValueError:  # json's refusal of a value that is not finite
        return HeldStr("Writing a vertex list with a value that is not finite is not possible.")
    data = b'<?xml version="1.0"?>\n' + ElementTree.tostring(root, encoding="utf-8") + b"\n"
    if level:
        data = gzip.compress(data, compresslevel=level, mtime=0)
    try:
        script_files.write(session, name, data, "WriteVar")
    except OperandError as error:
        return HeldStr(str(error))
    return HeldStr("OK")


# ------------------------------------------------------------------------------------------------ ReadVar
class _Unreadable(Exception):
    """What ReadVar cannot read: its message is ReadVar's result."""


def _numbers(text: str | None, count: int, what: str) -> list[float]:
    pieces = (text or "").split()
    if len(pieces) < count:
        raise _Unreadable(f"Not enough data for {what}.")
    try:
        found = [float(p) for p in pieces[:count]]
    except ValueError:
        raise _Unreadable(f"The data for {what} are no numbers.") from None
    if not all(math.isfinite(v) for v in found):
        raise _Unreadable(f"The data for {what} hold a value that is not finite.")
    return found


def _value(session: Session, element: ElementTree.Element, depth: int = 0) -> Any:
    if depth > MAX_DEPTH:
        raise _Unreadable(f"Lists nest deeper than {MAX_DEPTH}.")
    kind = element.get("type", "")
    text = element.text
    if kind in ("int", "double", "float", "long", "uint"):
        return _numbers(text, 1, "a number")[0]
    if kind == "string":
        return HeldStr(text or "")
    if kind == "list":
        entries = element.findall("var")
        session.reserve(len(entries), "ReadVar")
        return HeldList(_value(session, entry, depth + 1) for entry in entries)
    if kind == "matrix":
        try:
            rows, cols = int(element.get("rows", "")), int(element.get("cols", ""))
        except ValueError:
            raise _Unreadable("A matrix without its rows and cols.") from None
        if rows < 1 or cols < 1:
            raise _Unreadable(f"Cannot create matrix of dimensions {rows}x{cols}.")
        session.reserve(rows * cols, "ReadVar")
        from cgalab.clu.builtins_matrices import Matrix

        return Matrix(np.array(_numbers(text, rows * cols, "matrix")).reshape(rows, cols))
    if kind == "multivector":
        algebra = _ALGEBRAS.get(element.get("bid", ""))
        if algebra is None:
            raise _Unreadable(f"A multivector of the space {element.get('bid')!r}, which cgalab does not have.")
        names = element.get("blades")
        if names is None:
            raise _Unreadable("A multivector written by CLUCalc (its blade order is not known here yet).")
        blades = names.split()
        if any(b not in algebra.blade_names for b in blades):
            raise _Unreadable(f"A multivector with blades {names!r} that {element.get('bid')} does not have.")
        coefficients = _numbers(text, len(blades), "multivector")
        if not blades:
            return 0.0
        return algebra.from_rows(coefficients, blades)
    if kind == "shape":
        try:
            parameters = json.loads(text or "")
        except ValueError:
            raise _Unreadable("A vertex list whose data cgalab cannot read.") from None
        if not isinstance(parameters, dict) or not element.get("kind"):
            raise _Unreadable("A vertex list without its kind and parameters.")
        return Shape(str(element.get("kind")), parameters)
    raise _Unreadable(f"Reading variables of type '{kind}' is not implemented, yet.")


def read_var(session: Session, name: Any) -> tuple[HeldStr, Any]:
    """ReadVar(name, variable): ``("OK", the value)`` or ``(CLUCalc's message, None)``; see the module."""
    if not isinstance(name, str):
        raise OperandError(f"ReadVar: the first argument has to be the file name, got {describe(name)}")
    if not script_files.exists(session.folder, name, "ReadVar"):
        return HeldStr(f"Cannot open file '{name}'."), None
    path = script_files.readable(session.folder, name, "ReadVar")
    data = path.read_bytes()
    script_files.count_read(session, len(data), "ReadVar")
    try:
        if data[:2] == b"\x1f\x8b":
            with gzip.open(path) as unpacked:
                data = unpacked.read(script_files.MAX_FILE_BYTES + 1)
            if len(data) > script_files.MAX_FILE_BYTES:
                return HeldStr(f"'{name}' unpacks to more than {script_files.MAX_FILE_BYTES} bytes."), None
        if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
            return HeldStr(f"'{name}' declares a DTD or entities, which ReadVar does not read."), None
        root = ElementTree.fromstring(data)
    except (OSError, EOFError, ElementTree.ParseError) as error:
        return HeldStr(f"Error parsing '{name}': {error}"), None
    if root.tag != "clu_data":
        return HeldStr("No CLU data found in file."), None
    if root.get("version") != "1.0":
        return HeldStr(f"Cannot read data files of version {root.get('version')}."), None
    first = root.find("var")
    if first is None:
        return HeldStr("No CLU data found in file."), None
    try:
        return HeldStr("OK"), _value(session, first)
    except _Unreadable as error:
        return HeldStr(str(error)), None
