"""The compiler: from a CGA algorithm to dependency-free C, NumPy and JavaScript (thesis sec. 2.13.2-2.13.3, 7.3).

``compile(fn, inputs=...)`` traces ``fn`` through the engine's own kernels on symbolic inputs
(:mod:`~cgalab.compiler.trace`), records a typed expression graph (:mod:`~cgalab.compiler.graph`), runs the
optimisation passes (:mod:`~cgalab.compiler.passes`), emits C (:mod:`~cgalab.compiler.emit_c`), NumPy
(:mod:`~cgalab.compiler.emit_numpy`) or JavaScript (:mod:`~cgalab.compiler.emit_js`) and builds the C with the
system compiler, cached on disk (:mod:`~cgalab.compiler.jit`).
"""

from cgalab.compiler.compiled import CompiledFunction, compile
from cgalab.compiler.graph import Graph, InvalidNameError, TracingError
from cgalab.compiler.jit import CompilerError
from cgalab.compiler.passes import count_operations, optimize
from cgalab.compiler.trace import multivector, trace

__all__ = [
    "CompiledFunction",
    "CompilerError",
    "Graph",
    "InvalidNameError",
    "TracingError",
    "compile",
    "count_operations",
    "multivector",
    "optimize",
    "trace",
]
