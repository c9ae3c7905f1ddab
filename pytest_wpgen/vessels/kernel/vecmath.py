"""Vector maths for the batched kernels: ``sin``, ``cos``, ``atan2``, ... that LLVM can vectorise.

numba 0.68 leaves ``math.sin`` & co. scalar inside a vectorised loop: the arithmetic
around them runs 8 lanes at a time, each transcendental is a scalar libm call per lane
(NOTES §7).  The functions here are numba intrinsics with the signatures of their
``math`` namesakes (float64 in, float64 out).  Each call goes to a small scalar wrapper
that carries LLVM's ``vector-function-abi-variant`` attribute naming glibc's libmvec
version of the function (``_ZGVeN8v_sin``: 8 doubles, AVX-512; ``_ZGVdN4v_sin``: 4
doubles, AVX2; ``_ZGVbN2v_sin``: 2, SSE2).  When LLVM vectorises the lane loop it calls
that vector function directly.  No extra package: libmvec is part of glibc (>= 2.22; the
inverse trigonometric functions since 2.35).

Every lane gets the same bits wherever it sits.  The scalar wrapper (used where LLVM
does not vectorise: a batch of one, or the remainder lanes of a batch) calls the *same*
vector function with its argument broadcast and takes lane 0, and libmvec computes each
element on its own.  So a plan gives bit-identical results in any lane of any batch,
and a batch lane equals the single run exactly.  libmvec is accurate to < 4 ulp; these
results differ from ``math.*`` (libm, < 1 ulp) in the last bits, which is why the
kernels that use them compare to MSS by tolerance, as always.

The vector path is chosen once per process from the CPU numba compiles for (its
features are part of numba's cache key, so a cache never serves code for another CPU):

* ``"512"``: AVX-512F; the kernel functions get ``"prefer-vector-width"="512"`` (LLVM
  otherwise keeps to 256-bit vectors on these CPUs, ``prefer-256-bit``);
* ``"256"``: AVX2 (or AVX);
* ``"128"``: SSE2 only;
* ``"scalar"``: libmvec missing (non-glibc systems): plain libm calls, nothing vectorised
  around the transcendentals (the arithmetic still is).

``WPGEN_VECMATH=auto|512|256|128|scalar`` overrides the choice (for benchmarks; a width
the CPU lacks falls back to the widest it has).  The choice changes the machine code but
neither numba's cache key (signature and CPU) nor the sources' digest that
:func:`~pytest_wpgen.vessels.kernel.jit.refresh_stale_cache` keeps: every cache entry is
keyed by it instead (:class:`~pytest_wpgen.vessels.kernel.jit.SerialisedCacheFile`), so
processes on different paths keep their kernels side by side and never load each other's.

Use these inside the lane loops of the batched kernels only; scalar code keeps ``math``.
Kernels using them must not use ``fastmath`` (it broke NaN divergence detection).
"""

from __future__ import annotations

import ctypes.util
import functools
import os

import llvmlite.binding as llvm
from llvmlite import ir
from numba import types
from numba.core import cgutils, config
from numba.extending import intrinsic

__all__ = ["sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "log", "sinh", "cosh", "tanh",
           "pow", "hypot", "wide_vectors", "vector_path", "vector_width", "supported_paths", "PATHS"]

#: the vector paths, widest first: (name, libmvec ISA letter, doubles per vector, CPU feature needed)
PATHS = (("512", "e", 8, "avx512f"), ("256", "d", 4, "avx2"), ("128", "b", 2, "sse2"))

_ENV = "WPGEN_VECMATH"


def _target_features() -> set[str]:
    """The CPU features numba compiles for (``NUMBA_CPU_FEATURES`` or the host's)."""
    if config.CPU_FEATURES:
        return {f[1:] for f in config.CPU_FEATURES.split(",") if f.startswith("+")}
    return {name for name, on in llvm.get_host_cpu_features().items() if on}


@functools.cache
def _libmvec() -> bool:
    """Load glibc's libmvec into the process (the JIT resolves its symbols there); False if absent."""
    name = ctypes.util.find_library("mvec")
    if name is None:
        return False
    try:
        llvm.load_library_permanently(name)
    except RuntimeError:
        return False
    return True


@functools.cache
def vector_path() -> str:
    """The vector path of this process: ``"512"``, ``"256"``, ``"128"`` or ``"scalar"`` (see the module)."""
    wanted = os.environ.get(_ENV, "auto").strip().lower() or "auto"
    names = [p[0] for p in PATHS]
    if wanted not in ("auto", "scalar", *names):
        raise ValueError(f"{_ENV} must be one of auto, {', '.join(names)}, scalar; got {wanted!r}")
    available = _libmvec()        # loaded even on the scalar path: code cached for another path still links
    if wanted == "scalar" or not available:
        return "scalar"
    features = _target_features()
    start = 0 if wanted == "auto" else names.index(wanted)
    for name, _, _, feature in PATHS[start:]:
        if feature in features:
            return name
    return "scalar"


def supported_paths() -> tuple[str, ...]:
    """The vector paths a process on this machine can take, widest first, ``"scalar"`` last.

    A result is reproducible bit for bit on the path it was made on; a process gets
    another supported path with ``WPGEN_VECMATH`` set in its environment before it starts.
    """
    if not _libmvec():
        return ("scalar",)
    features = _target_features()
    return (*(name for name, _, _, feature in PATHS if feature in features), "scalar")


def vector_width() -> int:
    """Doubles per vector on this path (1 for ``"scalar"``)."""
    path = vector_path()
    return next((width for name, _, width, _ in PATHS if name == path), 1)


def _raw_attribute(attributes, text: str) -> None:
    # llvmlite only knows a fixed list of attribute names; string attributes
    # ("key"="value") and newer keywords are written into the IR as given.
    set.add(attributes, text)


def _vector_variant(module: ir.Module, name: str, n_args: int) -> ir.Function:
    """The scalar wrapper ``wpgen_vm_<name>`` in ``module``, tagged with its libmvec variant."""
    double = ir.DoubleType()
    scalar_type = ir.FunctionType(double, [double] * n_args)
    path = vector_path()
    if path == "scalar":
        return cgutils.get_or_insert_function(module, scalar_type, name)
    wrapper_name = f"wpgen_vm_{name}"
    wrapper = cgutils.get_or_insert_function(module, scalar_type, wrapper_name)
    if wrapper.blocks:
        return wrapper
    isa, width = next((isa, width) for p, isa, width, _ in PATHS if p == path)
    vector = ir.VectorType(double, width)
    vector_name = f"_ZGV{isa}N{width}{'v' * n_args}_{name}"
    vector_function = cgutils.get_or_insert_function(module, ir.FunctionType(vector, [vector] * n_args),
                                                     vector_name)
    # An unused declaration would be dropped before the loop vectoriser looks for it:
    # a (weak, so one per process) constant holding its address keeps it in the module.
    keep = ir.GlobalVariable(module, vector_function.type, f"wpgen_vm_keep.{vector_name}")
    keep.linkage = "weak"
    keep.global_constant = True
    keep.initializer = vector_function

    # The wrapper computes lane 0 of the vector function: the same bits as a vector lane.
    wrapper.linkage = "linkonce_odr"
    builder = ir.IRBuilder(wrapper.append_basic_block("entry"))
    undefined = ir.Constant(vector, ir.Undefined)
    zero = ir.Constant(ir.IntType(32), 0)
    mask = ir.Constant(ir.VectorType(ir.IntType(32), width), [0] * width)
    args = []
    for arg in wrapper.args:
        first = builder.insert_element(undefined, arg, zero)
        args.append(builder.shuffle_vector(first, undefined, mask))
    builder.ret(builder.extract_element(builder.call(vector_function, args), zero))
    for attribute in ("noinline", "nounwind", "readnone"):
        wrapper.attributes.add(attribute)
    _raw_attribute(wrapper.attributes, "willreturn")   # no side effects: the vectoriser may widen it
    _raw_attribute(wrapper.attributes, f'"min-legal-vector-width"="{64 * width}"')
    _raw_attribute(wrapper.attributes,
                   f'"vector-function-abi-variant"="_ZGV{isa}N{width}{"v" * n_args}_{wrapper_name}'
                   f'({vector_name})"')
    return wrapper


def _prefer_width(builder: ir.IRBuilder) -> None:
    """Let LLVM use the path's vector width in the function being compiled."""
    path = vector_path()
    if path != "scalar":
        bits = 64 * vector_width()
        _raw_attribute(builder.function.attributes, f'"prefer-vector-width"="{bits}"')
        _raw_attribute(builder.function.attributes, f'"min-legal-vector-width"="{bits}"')


@intrinsic
def wide_vectors(typingctx):
    """Let LLVM use this path's vector width in the calling function (returns nothing).

    Call it at the top of a function that holds a lane loop when the vector maths is in
    helpers inlined by LLVM (the width is a function attribute; every ``vecmath`` call sets
    it on the function it is compiled into, and LLVM's inliner does not carry it over).
    """

    def codegen(context, builder, signature, args):
        _prefer_width(builder)
        return context.get_dummy_value()

    return types.none(), codegen


def _unary(name: str):
    def codegen(context, builder, signature, args):
        _prefer_width(builder)
        return builder.call(_vector_variant(builder.module, name, 1), args)

    @intrinsic
    def function(typingctx, x):
        if isinstance(x, types.Float):
            return types.float64(types.float64), codegen
        if isinstance(x, types.Integer):
            return types.float64(types.float64), codegen

    function.__name__ = function.__qualname__ = name
    function.__doc__ = f"``math.{name}(x)``, vectorisable with libmvec (float64)."
    return function


def _binary(name: str):
    def codegen(context, builder, signature, args):
        _prefer_width(builder)
        return builder.call(_vector_variant(builder.module, name, 2), args)

    @intrinsic
    def function(typingctx, x, y):
        if isinstance(x, (types.Float, types.Integer)) and isinstance(y, (types.Float, types.Integer)):
            return types.float64(types.float64, types.float64), codegen

    function.__name__ = function.__qualname__ = name
    function.__doc__ = f"``math.{name}(x, y)``, vectorisable with libmvec (float64)."
    return function


@intrinsic
def sqrt(typingctx, x):
    """``math.sqrt(x)`` as LLVM's ``llvm.sqrt`` (IEEE, the same bits as libm): vectorisable.

    numba calls libm's ``sqrt`` (which may set ``errno``), and LLVM does not widen that call.
    """
    if not isinstance(x, (types.Float, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        (value,) = args
        value = context.cast(builder, value, signature.args[0], types.float64)
        double = ir.DoubleType()
        function = cgutils.get_or_insert_function(builder.module, ir.FunctionType(double, [double]),
                                                  "llvm.sqrt.f64")
        return builder.call(function, [value])

    return types.float64(x), codegen


sin = _unary("sin")
cos = _unary("cos")
tan = _unary("tan")
asin = _unary("asin")
acos = _unary("acos")
atan = _unary("atan")
exp = _unary("exp")
log = _unary("log")
sinh = _unary("sinh")
cosh = _unary("cosh")
tanh = _unary("tanh")
atan2 = _binary("atan2")
pow = _binary("pow")
hypot = _binary("hypot")

vector_path()       # load libmvec now: cached kernels resolve its symbols when they are loaded
