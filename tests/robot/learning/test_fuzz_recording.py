"""Fuzzing CSV and NPZ recordings: mutants of a real-shaped recording load or fail with a KtError;
CSV errors are located (file:line:col), since a CSV has lines."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from ktdsl.errors import RobotError
from ktdsl.robot.learning.recording import Recording, load_recording, save_recording
from tests.fuzzing import FUZZ, assert_clean, mutants


def sample_recording() -> Recording:
    n = 6
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    return Recording(
        t=np.arange(n) * 0.1,
        tcp=np.hstack([np.linspace(0, 1, 3 * n).reshape(n, 3), quat]),
        objects=("water", "cup"),
        object_poses=np.concatenate([np.ones((n, 2, 3)), np.tile(quat[:, None, :], (1, 2, 1))], axis=2),
        speech=((0.0, "teach"), (0.2, "close"), (0.5, "done")),
    )


def saved(tmp_path_factory, suffix: str) -> bytes:
    path = tmp_path_factory.mktemp("rec") / f"demo{suffix}"
    save_recording(path, sample_recording())
    return path.read_bytes()


@settings(FUZZ, max_examples=150)
@given(data=st.data())
def test_mutated_csv_recordings_fail_cleanly_with_a_location(tmp_path_factory, data):
    text = data.draw(mutants([saved(tmp_path_factory, ".csv").decode()]))
    path = tmp_path_factory.mktemp("csv") / "demo.csv"
    path.write_text(text, encoding="utf-8")
    try:
        load_recording(path)
    except Exception as error:  # noqa: BLE001 - the point is to see any kind
        assert_clean(error, text, str(path))


ARRAYS = {"t", "tcp", "objects", "object_poses", "say_t", "say"}
DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.dtype("U5"), np.complex128])


@settings(FUZZ, max_examples=80)
@given(
    drop=st.sets(st.sampled_from(sorted(ARRAYS)), max_size=2),
    replace=st.dictionaries(
        st.sampled_from(sorted(ARRAYS)),
        hnp.arrays(DTYPES, hnp.array_shapes(min_dims=0, max_dims=3, max_side=8)),
        max_size=2,
    ),
    truncate=st.none() | st.integers(0, 400),
)
def test_mutated_npz_recordings_fail_cleanly(tmp_path_factory, drop, replace, truncate):
    with np.load(io.BytesIO(saved(tmp_path_factory, ".npz"))) as original:
        arrays = {name: original[name] for name in original.files if name not in drop}
    arrays.update(replace)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    raw = buffer.getvalue()
    path = tmp_path_factory.mktemp("npz") / "demo.npz"
    path.write_bytes(raw if truncate is None else raw[:truncate])
    try:
        load_recording(path)
    except Exception as error:  # noqa: BLE001 - the point is to see any kind
        assert_clean(error)


@settings(FUZZ, max_examples=20)
@given(junk=st.binary(max_size=200))
def test_npz_recordings_that_are_not_zip_files_fail_cleanly(tmp_path_factory, junk):
    path = tmp_path_factory.mktemp("npz") / "junk.npz"
    path.write_bytes(junk if not zipfile.is_zipfile(io.BytesIO(junk)) else b"")
    try:
        load_recording(path)
    except Exception as error:  # noqa: BLE001 - the point is to see any kind
        assert_clean(error)


def test_npz_arrays_of_complex_numbers_are_refused_not_cast(tmp_path):
    recording = sample_recording()
    path = tmp_path / "demo.npz"
    save_recording(path, recording)
    with np.load(path) as original:
        arrays = {name: original[name] for name in original.files}
    arrays["tcp"] = arrays["tcp"] + 1j
    np.savez(path, **arrays)
    with pytest.raises(RobotError, match=r"demo.npz: array 'tcp' holds complex128, not real numbers"):
        load_recording(path)
