"""Recorded demonstrations (from a real arm or a simulated session): the CSV and NPZ formats, load and save.

CSV, one row per sample, header first::

    t,tcp_x,tcp_y,tcp_z,tcp_qw,tcp_qx,tcp_qy,tcp_qz,water_x,water_y,...,water_qz,...,say
    0.000,0.4012,...,teach

- ``t`` is in seconds and strictly increasing; poses are in the world frame, metres and unit quaternions
  (w, x, y, z); every ``<object>_{x,y,z,qw,qx,qy,qz}`` group names a perceived object.
- ``say`` (last column, may be empty) holds the speech heard at that sample: ``teach``, ``close``, ``open``,
  ``done``, an object cue, or any phrase the world rules know.

NPZ holds the same arrays: ``t`` (n,), ``tcp`` (n, 7), ``objects`` (k,) names, ``object_poses`` (n, k, 7),
``say_t`` (m,) and ``say`` (m,) strings.
"""

from __future__ import annotations

import csv
import io
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ktdsl.atomic_file import atomic_write_bytes
from ktdsl.errors import KtSyntaxError, RobotError, SourceLocation
from ktdsl.text_file import is_number, read_text

POSE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")


@dataclass(frozen=True)
class Recording:
    """A demonstration as sampled poses plus timed speech."""

    t: np.ndarray
    """Sample times, shape (n,), strictly increasing, s."""
    tcp: np.ndarray
    """TCP poses in the world, shape (n, 7): x, y, z, qw, qx, qy, qz."""
    objects: tuple[str, ...]
    """Names of the perceived objects (body names in the scene)."""
    object_poses: np.ndarray
    """Object poses in the world, shape (n, len(objects), 7)."""
    speech: tuple[tuple[float, str], ...]
    """(time, text) of every line heard, in time order."""

    def __post_init__(self) -> None:
        problem = sample_problem(self.t, self.tcp, self.objects, self.object_poses)
        if problem is not None:
            raise RobotError(problem[1])


def sample_problem(
    t: np.ndarray, tcp: np.ndarray, objects: tuple[str, ...], object_poses: np.ndarray
) -> tuple[int, str] | None:
    """The first thing wrong with a recording's arrays, as (sample index, message); None if nothing is."""
    n = t.shape[0] if t.ndim else 0
    if t.ndim != 1 or n < 2:
        return 0, f"A recording needs at least 2 samples, got {n}"
    if not np.all(np.diff(t) > 0):
        bad = int(np.argmax(~(np.diff(t) > 0))) + 1
        return bad, f"Recording times must strictly increase; sample {bad} is at {t[bad]:.4f} s"
    if tcp.shape != (n, 7):
        return 0, f"Expected tcp with shape ({n}, 7), got {tcp.shape}"
    if object_poses.shape != (n, len(objects), 7):
        return 0, f"Expected object_poses with shape ({n}, {len(objects)}, 7), got {object_poses.shape}"
    for name, poses in (("tcp", tcp[:, None, :]), ("object_poses", object_poses)):
        norms = np.linalg.norm(poses[..., 3:], axis=-1)
        off = ~np.isclose(norms, 1.0, atol=1e-3)
        if poses.size and off.any():
            bad = int(np.argmax(off.any(axis=1)))
            worst = norms[bad][np.argmax(abs(norms[bad] - 1))]
            return bad, f"{name} quaternions must be unit length (sample {bad} has norm {worst:.4f})"
    return None


def load_recording(path: str | Path) -> Recording:
    """Read a ``.csv`` or ``.npz`` recording; bad content raises a KtError naming the place."""
    path = Path(path)
    if not path.is_file():
        raise RobotError(f"Recording '{path}' does not exist")
    if path.suffix == ".npz":
        return _load_npz(path)
    if path.suffix == ".csv":
        return _load_csv(path)
    raise RobotError(f"Recording '{path}' must end in .csv or .npz")


def _load_npz(path: Path) -> Recording:
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = sorted({"t", "tcp", "objects", "object_poses", "say_t", "say"} - set(data.files))
            if missing:
                raise RobotError(f"{path}: missing arrays {', '.join(missing)}; it has {', '.join(data.files)}")
            speech = tuple((float(t), str(s)) for t, s in zip(_real(data, "say_t", path), data["say"], strict=True))
            return Recording(
                t=_real(data, "t", path),
                tcp=_real(data, "tcp", path),
                objects=tuple(str(name) for name in data["objects"]),
                object_poses=_real(data, "object_poses", path),
                speech=speech,
            )
    except (ValueError, OSError, EOFError, TypeError, zipfile.BadZipFile) as exc:
        # numpy raises these for a truncated or foreign file, and TypeError for 0-d arrays where rows belong.
        raise RobotError(f"{path}: not a readable NPZ recording ({type(exc).__name__}: {exc})") from None


def _real(data: np.lib.npyio.NpzFile, name: str, path: Path) -> np.ndarray:
    """Array ``name`` as floats; one of another kind (complex, text, objects) is refused, not cast."""
    array = data[name]
    if array.dtype.kind not in "biuf":
        raise RobotError(f"{path}: array {name!r} holds {array.dtype}, not real numbers")
    return np.asarray(array, float)


def _load_csv(path: Path) -> Recording:
    text = read_text(path, "recording")
    lines = text.splitlines()
    reader = csv.reader(io.StringIO(text))
    try:
        rows = list(reader)
    except csv.Error as error:
        raise KtSyntaxError(f"not a readable CSV row ({error})", SourceLocation(str(path), reader.line_num or 1, 1),
                            lines[reader.line_num - 1] if 0 < reader.line_num <= len(lines) else None) from None
    if not rows:
        raise RobotError(f"{path}: the recording is empty")
    header = [name.strip() for name in rows[0]]

    def fail(line: int, column: int, message: str) -> KtSyntaxError:
        source = lines[line - 1] if line - 1 < len(lines) else None
        return KtSyntaxError(message, SourceLocation(str(path), line, column), source)

    expected_tcp = [f"tcp_{f}" for f in POSE_FIELDS]
    if header[:8] != ["t", *expected_tcp]:
        raise fail(1, 1, f"the header must start with t,{','.join(expected_tcp)}")
    has_say = header[-1] == "say"
    object_columns = header[8 : len(header) - (1 if has_say else 0)]
    if len(object_columns) % 7:
        raise fail(1, 1, "object columns come in groups of 7: <name>_x,<name>_y,<name>_z,<name>_qw,...,<name>_qz")
    objects: list[str] = []
    for start in range(0, len(object_columns), 7):
        group = object_columns[start : start + 7]
        name = group[0].rsplit("_", 1)[0]
        if group != [f"{name}_{f}" for f in POSE_FIELDS]:
            raise fail(1, 1, f"columns {','.join(group)} are not {name}_x,...,{name}_qz")
        objects.append(name)
    values: list[list[float]] = []
    value_lines: list[int] = []
    speech: list[tuple[float, str]] = []
    width = 8 + len(object_columns)
    for number, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise fail(number, 1, f"expected {len(header)} columns, got {len(row)}")
        try:
            values.append([float(cell) for cell in row[:width]])
            value_lines.append(number)
        except ValueError:
            column = next(i for i, cell in enumerate(row[:width]) if not is_number(cell))
            raise fail(number, 1, f"column '{header[column]}' has '{row[column]}', which is not a number") from None
        if has_say and row[-1].strip():
            speech.append((values[-1][0], row[-1].strip()))
    if not values:
        raise fail(len(lines) or 1, 1, "the recording has no samples")
    array = np.asarray(values)
    object_poses = array[:, 8:].reshape(len(array), len(objects), 7)
    problem = sample_problem(array[:, 0], array[:, 1:8], tuple(objects), object_poses)
    if problem is not None:
        raise fail(value_lines[problem[0]], 1, problem[1])
    return Recording(
        t=array[:, 0],
        tcp=array[:, 1:8],
        objects=tuple(objects),
        object_poses=object_poses,
        speech=tuple(speech),
    )


def save_recording(path: str | Path, recording: Recording) -> None:
    """Write crash-safely (:func:`ktdsl.atomic_file.atomic_write_bytes`), as CSV or NPZ by the file's suffix."""
    path = Path(path)
    if path.suffix not in (".csv", ".npz"):
        raise RobotError(f"Recording '{path}' must end in .csv or .npz")
    if path.suffix == ".npz":
        buffer = io.BytesIO()
        np.savez(
            buffer,
            t=recording.t,
            tcp=recording.tcp,
            objects=np.asarray(recording.objects, dtype=str),
            object_poses=recording.object_poses,
            say_t=np.asarray([t for t, _ in recording.speech], float),
            say=np.asarray([s for _, s in recording.speech], dtype=str),
        )
        atomic_write_bytes(path, buffer.getvalue())
    else:
        atomic_write_bytes(path, _csv_text(recording).encode())


def _csv_text(recording: Recording) -> str:
    header = ["t", *(f"tcp_{f}" for f in POSE_FIELDS)]
    for name in recording.objects:
        header += [f"{name}_{f}" for f in POSE_FIELDS]
    header.append("say")
    said: dict[int, list[str]] = {}
    for time, text in recording.speech:
        # Speech lands on the first sample at or after it was heard.
        index = min(int(np.searchsorted(recording.t, time - 1e-9)), len(recording.t) - 1)
        said.setdefault(index, []).append(text)
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    for i, t in enumerate(recording.t):
        cells = [f"{t:.4f}", *(f"{v:.6f}" for v in recording.tcp[i])]
        cells += [f"{v:.6f}" for v in recording.object_poses[i].ravel()]
        texts = said.get(i, [])
        if len(texts) > 1:
            raise RobotError(f"Two speech lines at sample {i} ({t:.4f} s): {texts}; a CSV row holds one")
        cells.append(texts[0] if texts else "")
        writer.writerow(cells)
    return out.getvalue()
