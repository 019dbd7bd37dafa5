"""Tracing: run an algorithm once on symbolic inputs and record its typed expression graph (sec. 2.13.2-2.13.3).

Inputs are declared per argument: ``"scalar"``, ``"vector"`` (3 coordinates), a shape tuple such as ``(4,)``,
or :func:`multivector` (an algebra and a blade set). The function runs on object arrays of
:class:`~cgalab.compiler.graph.Traced` nodes, through the engine's own kernels, so every multivector it makes
has a static blade set: those types are recorded (the Gaigen 2 specialisation, derived rather than declared).
It may return arrays, numbers, multivectors, and tuples, lists or dicts of them.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from cgalab.algebra.forms import check as check_form
from cgalab.algebra.multivector import TYPE_OBSERVER, MultiVector
from cgalab.algebra.numeric import is_symbolic, unchecked
from cgalab.compiler.graph import Builder, Graph, Leaf, Traced, TracingError, check_leaf_name, is_kernel_name
from cgalab.errors import CGAError, ParameterError


@dataclass(frozen=True)
class MultivectorInput:
    """An input multivector of a fixed blade set (the thesis's ``quaternion``, ``Sphere`` ... types).

    Its array form lists the coefficients on ``blades`` in the order and with the orientation given
    (``"e3^e2"`` is minus the ``e2^e3`` coefficient), as ``algebra.multivector(values, blades=blades)``.
    ``form`` is the form the traced input carries (:mod:`cgalab.algebra.forms`), so that the outputs get theirs.
    """

    algebra: Any
    blades: tuple[str, ...]
    form: str | None = None


def multivector(algebra: Any, blades: Any, form: str | None = None) -> MultivectorInput:
    """Declare a multivector input: ``multivector(CGA, "1 e2^e3 e3^e1 e1^e2")`` or a list of blade names, with
    the form it stands for (``"standard"``, ``"direct"``, ``"both"``; default None, no form)."""
    names = tuple(blades.split() if isinstance(blades, str) else blades)
    for b in names:
        algebra.parse_blade(b)  # an unknown blade fails here, with its name
    return MultivectorInput(algebra, names, check_form(form))


def input_shape(spec: Any, name: str) -> tuple[int, ...]:
    """The per-entry shape of an array input spec."""
    if spec == "scalar" or spec == ():
        return ()
    if spec == "vector":
        return (3,)
    if isinstance(spec, int):
        return (spec,)
    if isinstance(spec, tuple) and all(isinstance(n, int) and n > 0 for n in spec):
        return spec
    raise ParameterError(
        f"input {name!r}: unknown spec {spec!r}; use 'scalar', 'vector', a shape tuple, "
        "or cgalab.compiler.multivector(algebra, blades)"
    )


def _traced_input(builder: Builder, name: str, spec: Any) -> tuple[Any, Leaf]:
    check_leaf_name(name)
    if isinstance(spec, MultivectorInput):
        nodes = [builder.input(name, (k,)) for k in range(len(spec.blades))]
        values = np.array([Traced(builder, n) for n in nodes], dtype=object)
        value = spec.algebra.multivector(values, blades=spec.blades).with_form(spec.form)
        return value, Leaf(
            name, (len(spec.blades),), tuple(nodes), "multivector", spec.blades, spec.algebra, form=spec.form
        )
    shape = input_shape(spec, name)
    indices = list(np.ndindex(*shape)) if shape else [()]
    nodes = [builder.input(name, index) for index in indices]
    array = np.empty(shape, dtype=object)
    for index, node in zip(indices, nodes):
        array[index] = Traced(builder, node)
    return (array[()] if shape == () else array), Leaf(name, shape, tuple(nodes))


def _node_of(builder: Builder, x: Any, where: str) -> int:
    if isinstance(x, Traced):
        return x.index
    if isinstance(x, (bool, np.bool_)):
        return builder.const(1.0 if x else 0.0)
    try:
        return builder.const(float(x))
    except CGAError:
        raise  # the library's own words (float() of a vector)
    except (TypeError, ValueError):
        raise TracingError(f"output {where}: {type(x).__name__} is not a number or traced value") from None


def _output_leaf(builder: Builder, name: str, value: Any) -> Leaf:
    if isinstance(value, MultiVector):
        if value.batch_shape:
            raise TracingError(f"output {name}: a batched multivector (traced values are single entries)")
        nodes = tuple(_node_of(builder, v, name) for v in value.values)
        return Leaf(name, (len(nodes),), nodes, "multivector", value.type.names, value.algebra, form=value.form)
    array = np.asarray(value, dtype=object)
    nodes = tuple(_node_of(builder, v, name) for v in array.flat)
    dtypes = {builder.nodes[k].dtype for k in nodes}
    return Leaf(name, array.shape, nodes, dtype="b" if dtypes == {"b"} else "f")


def _flatten(builder: Builder, value: Any, name: str, leaves: list[Leaf]) -> Any:
    """The output structure with leaves replaced by their positions in ``leaves``."""
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return tuple(_flatten(builder, v, f"{name}_{k}", leaves) for k, v in enumerate(value))
    if isinstance(value, list):
        return [_flatten(builder, v, f"{name}_{k}", leaves) for k, v in enumerate(value)]
    if isinstance(value, Mapping):
        return {key: _flatten(builder, v, str(key), leaves) for key, v in value.items()}
    leaves.append(_output_leaf(builder, name, value))
    return len(leaves) - 1


def _distinct(outputs: list[Leaf]) -> list[Leaf]:
    """The output leaves with distinct names: two dicts of a tuple may share a key, but the emitted code names
    each output once (``out_a``), so a later one becomes ``a_2`` (``a_3`` ...)."""
    seen: set[str] = set()
    distinct = []
    for leaf in outputs:
        name, k = leaf.name, 1
        while name in seen:
            k += 1
            name = f"{leaf.name}_{k}"
        seen.add(name)
        distinct.append(leaf if name == leaf.name else replace(leaf, name=name))
    return distinct


def trace(fn: Callable[..., Any], inputs: Mapping[str, Any], name: str | None = None) -> Graph:
    """The expression graph of ``fn`` called with symbolic ``inputs`` (argument name -> spec)."""
    if not inputs:
        raise ParameterError("compile needs at least one input, e.g. inputs={'x': 'vector'}")
    signature = inspect.signature(fn)
    unknown = [
        n
        for n in inputs
        if n not in signature.parameters and not any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values())
    ]
    if unknown:
        raise ParameterError(f"inputs {unknown} are not parameters of {getattr(fn, '__name__', fn)}{signature}")
    builder = Builder()
    arguments, leaves = {}, []
    for arg, spec in inputs.items():
        arguments[arg], leaf = _traced_input(builder, arg, spec)
        leaves.append(leaf)
    seen: dict[tuple[str, ...], MultiVector] = {}

    def observe(mv: MultiVector) -> None:
        if is_symbolic(mv.values):
            seen.setdefault(mv.type.names, mv)

    token = TYPE_OBSERVER.set(observe)
    try:
        with np.errstate(all="ignore"), unchecked():  # the checks on values are the interpreted run's
            result = fn(**arguments)
    finally:
        TYPE_OBSERVER.reset(token)
    outputs: list[Leaf] = []
    structure = _flatten(builder, result, "out", outputs)
    for o in outputs:
        check_leaf_name(o.name)
    outputs = _distinct(outputs)
    types = [(f"{len(blades)} blades", blades) for blades in seen]
    if name is None:
        name = getattr(fn, "__name__", "kernel")
        name = name if is_kernel_name(name) else "kernel"  # a lambda
    return Graph(builder.nodes, leaves, outputs, structure, types, name)
