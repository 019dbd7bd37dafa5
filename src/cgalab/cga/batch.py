"""The batched constructors and classifiers, run compiled where the batch is large (thesis sec. 7.3, automated).

Each function of the conformal model is written once, with the engine; :func:`run` calls it as it is
(interpreted) or, for a batch of at least :data:`~cgalab.compiler.dispatch.COMPILE_FROM` entries where a C
compiler exists, compiles it for the types of its arguments (coordinates, or multivectors of their blade sets)
and runs the kernel: one pass over the data instead of one NumPy pass per coefficient and product.
``backend`` and ``CGALAB_BACKEND`` choose as in :mod:`cgalab.compiler.dispatch`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from cgalab.algebra import MultiVector
from cgalab.compiler import dispatch, multivector


def run(fn: Callable[..., Any], name: str, arguments: dict[str, Any], backend: str = "auto") -> Any:
    """``fn(**arguments)``, interpreted or compiled for the arguments' types (``name``: the kernel's name).

    Coordinates are arrays (..., 3) and multivectors keep their blade sets and forms (so that the compiled
    results carry the forms the interpreted ones would); arguments of any other kind, or batches that do not
    broadcast, run interpreted, so that ``fn`` reports the problem with its own message.
    The compiled kernel does no checks: the caller checks its results as it would the interpreted ones.
    """
    specs, values, batches = [], {}, []
    for key, value in arguments.items():
        if isinstance(value, MultiVector):
            specs.append((key, multivector(value.algebra, value.type.names, value.form)))
            batches.append(value.batch_shape)
        else:
            value = np.asarray(value)
            if value.ndim == 0 or value.shape[-1] != 3 or value.dtype.kind not in "iuf":
                return fn(**arguments)
            specs.append((key, "vector"))
            batches.append(value.shape[:-1])
        values[key] = value
    try:
        batch = np.broadcast_shapes(*batches)
    except ValueError:
        return fn(**arguments)
    backend = dispatch.choose(backend, int(np.prod(batch, dtype=np.int64)))
    if backend == "interpreted" or batch == ():
        return fn(**arguments)
    suffix = "_".join(str(value.type.bits) for value in values.values() if isinstance(value, MultiVector))
    return dispatch.kernel(fn, tuple(specs), backend, f"{name}_{suffix}" if suffix else name)(**values)
