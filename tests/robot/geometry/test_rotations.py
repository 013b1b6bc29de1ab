"""Rotation matrix → quaternion: a row-major input gives the same quaternion and leaks no native memory."""

import ctypes
import ctypes.util

import numpy as np
import pinocchio as pin
import pytest

from ktdsl.robot.geometry.rotations import matrix_to_quat, quat_to_matrix

CALLS = 20_000


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in
                ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks", "fordblks",
                 "keepcost")]


def _malloc_in_use():
    """Bytes glibc's malloc has handed out and not had back (``mallinfo2().uordblks``), or None off glibc."""
    libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
    mallinfo2 = getattr(libc, "mallinfo2", None)
    if mallinfo2 is None:
        return None
    mallinfo2.restype = _MallInfo2
    return lambda: mallinfo2().uordblks


def test_row_major_and_column_major_rotations_give_the_same_quaternion():
    rng = np.random.default_rng(0)
    for _ in range(50):
        rotation = pin.exp3(rng.uniform(-3, 3, 3))
        quat = matrix_to_quat(np.ascontiguousarray(rotation))
        assert np.array_equal(quat, matrix_to_quat(np.asfortranarray(rotation)))
        assert np.allclose(quat_to_matrix(quat), rotation, atol=1e-12)


def test_matrix_to_quat_leaks_no_native_memory():
    # The 200-run soak's memory growth was eigenpy's Quaternion(R) keeping a 72-byte copy of every
    # row-major R: 20 000 calls would leave 1.4 MB with malloc; a Python-side leak would show too.
    in_use = _malloc_in_use()
    if in_use is None:
        pytest.skip("needs glibc's mallinfo2 to count native allocations")
    rotation = np.ascontiguousarray(pin.exp3(np.array([0.3, -0.2, 1.1])))
    matrix_to_quat(rotation)
    before = in_use()
    for _ in range(CALLS):
        matrix_to_quat(rotation)
    assert in_use() - before < CALLS * 72 // 10
