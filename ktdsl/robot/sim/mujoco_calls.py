"""MuJoCo's C functions, callable from numba kernels: the control loop's physics steps without Python between.

The ``mujoco`` bindings cost about a microsecond a call from Python, and the control loop makes several a
2 ms step; from compiled code the same C functions cost nothing beyond their work. numba calls a C function
through an address passed in as an integer (a numba intrinsic emits the call), so the kernels that use them
stay in numba's on-disk cache: a ctypes function object used as a global, the other way numba knows, turns
the cache off and a ctypes object passed as an argument costs more to dispatch than the call it saves.

The addresses are those of the ``libmujoco`` the ``mujoco`` package loaded, so they act on its ``MjModel`` and
``MjData`` (``model._address``, ``data._address``).
"""

from __future__ import annotations

import ctypes
import functools
from pathlib import Path

import mujoco
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from ktdsl.errors import RobotError

STEP1, STEP2, JAC_SITE, JAC_DOT = range(4)
"""Indices into :func:`function_addresses`."""
_NAMES = ("mj_step1", "mj_step2", "mj_jacSite", "mj_jacDot")


@functools.cache
def function_addresses() -> np.ndarray:
    """The addresses of ``mj_step1``, ``mj_step2``, ``mj_jacSite`` and ``mj_jacDot``, int64 (4,)."""
    package = Path(mujoco.__file__).parent
    libraries = sorted(package.glob("libmujoco.so*")) + sorted(package.glob("libmujoco*.dylib"))
    if not libraries:
        raise RobotError(f"no libmujoco library next to the mujoco package in {package}")
    library = ctypes.CDLL(str(libraries[0]))
    addresses = [ctypes.cast(getattr(library, name), ctypes.c_void_p).value for name in _NAMES]
    return np.array(addresses, dtype=np.int64)


_POINTER = ir.IntType(8).as_pointer()


def _emit_call(builder, address, pointers, integers=()):
    """Call ``void f(void*…, int…)`` at ``address`` with the int64 ``pointers`` and ``integers``."""
    arguments = [builder.inttoptr(p, _POINTER) for p in pointers] + [builder.trunc(i, ir.IntType(32)) for i in integers]
    signature = ir.FunctionType(ir.VoidType(), [a.type for a in arguments])
    builder.call(builder.inttoptr(address, signature.as_pointer()), arguments)


@intrinsic
def float_pointer(typingctx, address):
    """The int64 ``address`` as a ``float64*``, for ``numba.carray`` over one of MuJoCo's arrays."""
    del typingctx

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.DoubleType().as_pointer())

    return types.CPointer(types.float64)(address), codegen


@intrinsic
def int_pointer(typingctx, address):
    """The int64 ``address`` as an ``int32*`` (MuJoCo's ``int`` arrays)."""
    del typingctx

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(32).as_pointer())

    return types.CPointer(types.int32)(address), codegen


@intrinsic
def call_model_data(typingctx, address, model, data):
    """``f(m, d)`` for ``mj_step1`` and ``mj_step2``; every argument an address (int64)."""
    del typingctx, model, data

    def codegen(context, builder, signature, args):
        _emit_call(builder, args[0], args[1:])
        return context.get_dummy_value()

    return types.void(address, types.int64, types.int64), codegen


@intrinsic
def call_jac_site(typingctx, address, model, data, jacp, jacr, site):
    """``mj_jacSite(m, d, jacp, jacr, site)``: addresses, then the site's id."""
    del typingctx, model, data, jacp, jacr, site

    def codegen(context, builder, signature, args):
        _emit_call(builder, args[0], args[1:5], args[5:])
        return context.get_dummy_value()

    return types.void(address, *[types.int64] * 5), codegen


@intrinsic
def call_jac_dot(typingctx, address, model, data, jacp, jacr, point, body):
    """``mj_jacDot(m, d, jacp, jacr, point, body)``: addresses, then the body's id."""
    del typingctx, model, data, jacp, jacr, point, body

    def codegen(context, builder, signature, args):
        _emit_call(builder, args[0], args[1:6], args[6:])
        return context.get_dummy_value()

    return types.void(address, *[types.int64] * 6), codegen
