"""Generated MJCF files in a per-user cache, built once per source version and published atomically."""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from ktdsl.errors import RobotError

CACHE_ENV = "KTDSL_CACHE"
"""Overrides the cache root (default ``$XDG_CACHE_HOME/ktdsl`` or ``~/.cache/ktdsl``)."""


def cache_root() -> Path:
    """The folder generated robot models live under, ``<cache>/robots``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]) / "robots"
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "ktdsl" / "robots"


def source_hash(*parts: str | Path) -> str:
    """A short hash of strings and file contents: a changed generator or package gives a new cache entry."""
    digest = hashlib.sha256()
    for part in parts:
        digest.update(Path(part).read_bytes() if isinstance(part, Path) else part.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def cached_model(name: str, key: str, filename: str, build: Callable[[Path], None]) -> Path:
    """The path of ``<root>/<name>-<key>/<filename>``, calling ``build(folder)`` to make it when missing.

    ``build`` writes into a fresh temporary folder that is renamed into place in one step, so a reader
    sees the complete folder or none, and two processes building at once both end with a whole one.
    """
    final = cache_root() / f"{name}-{key}"
    target = final / filename
    if target.is_file():
        return target
    final.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=final.parent))
    try:
        build(scratch)
        if not (scratch / filename).is_file():
            raise RobotError(f"building the {name} model wrote no {filename}")
        try:
            scratch.rename(final)
        except OSError:
            # Another process published the same key first; its folder is as good as ours.
            if not target.is_file():
                raise
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return target
