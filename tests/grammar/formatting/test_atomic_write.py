"""Atomic writes: whole files only, a new file with the umask's mode, a replaced one keeping its own."""

import os

from ktdsl.atomic_file import atomic_write, atomic_write_bytes


def test_a_new_file_gets_the_umasks_mode_and_a_replaced_one_keeps_its_mode(tmp_path):
    previous = os.umask(0o027)
    try:
        fresh = tmp_path / "fresh.png"
        atomic_write_bytes(fresh, b"\x89PNG")
        assert fresh.read_bytes() == b"\x89PNG" and fresh.stat().st_mode & 0o777 == 0o640
    finally:
        os.umask(previous)
    kept = tmp_path / "task.kt"
    kept.write_text("old\n")
    kept.chmod(0o600)
    atomic_write(kept, "new ü\n")
    assert kept.read_text(encoding="utf-8") == "new ü\n" and kept.stat().st_mode & 0o777 == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh.png", "task.kt"]
