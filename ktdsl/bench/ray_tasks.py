"""Runs the bench's jobs as Ray tasks, on a local Ray instance or on a cluster."""

from __future__ import annotations

import logging
import os
import socket
from collections.abc import Callable, Hashable, Sequence

from ktdsl.bench.trials import REPO, Job, run_job
from ktdsl.errors import KtError

LOCAL_OBJECT_STORE = 128 * 1024**2
"""Bytes of shared memory for a local instance: results are small dicts, and RAM is the trials' own."""
SHIPPED_EXCLUDES = [".git", ".venv", "tests", "docs", "**/__pycache__"]
"""What ``ship_code`` leaves out of the checkout it uploads (not needed to run a trial)."""


def run_on_ray(
    planned: Sequence[Job],
    cpus: int,
    address: str | None,
    on_done: Callable[[Job], None],
    ship_code: bool = False,
    work: Callable[[Hashable], dict] = run_job,
) -> dict[Job, dict]:
    """Each job's measurements, computed by one Ray task per job; ``on_done`` as each task returns.

    Without ``address`` a private Ray instance of ``cpus`` CPUs is started on this machine (loopback
    only, no dashboard) and shut down afterwards; with one, the cluster there runs the tasks and its
    size decides how many run at once. ``ship_code`` uploads this checkout (code, tasks, scenes,
    scenarios) as the tasks' working directory, so the nodes need only the dependencies installed.
    ``work`` measures one job (the paper's trials by default).
    """
    # Ray reports usage statistics to its developers unless told not to; a bench run stays offline.
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if address is None:
        # A local instance otherwise binds to the machine's network address; with "clusters" off (this
        # variable, read when ray is imported, applies on any OS) its processes listen on loopback only.
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    try:
        import ray
        from ray.exceptions import RayError, RayTaskError
    except ImportError:
        raise KtError("--backend ray needs Ray: pip install -e '.[cluster]'") from None
    if address is None:
        # "local" starts a fresh instance even when RAY_ADDRESS or an earlier `ray start` names one.
        options: dict = {"address": "local", "num_cpus": cpus, "object_store_memory": LOCAL_OBJECT_STORE,
                         "include_dashboard": False}
    else:
        _check_reachable(address)
        options = {"address": address}
    if ship_code:
        options["runtime_env"] = {"working_dir": str(REPO), "excludes": SHIPPED_EXCLUDES}
    try:
        # The workers' own output would tear the progress bar; a failing job comes back as its exception.
        ray.init(**options, log_to_driver=False, logging_level=logging.WARNING)
    except (ConnectionError, RuntimeError, ValueError) as error:
        where = "a local Ray instance" if address is None else f"the Ray cluster at {address}"
        raise KtError(f"cannot start or reach {where}: {error}") from None
    try:
        task = ray.remote(num_cpus=1)(work)
        pending = {task.remote(job): job for job in planned}
        done: dict[Job, dict] = {}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                job = pending.pop(ref)
                try:
                    done[job] = ray.get(ref)
                except RayTaskError as error:
                    if isinstance(error.cause, KtError):
                        raise error.cause from None
                    raise KtError(f"trial {job.trial} {job.unit} failed on Ray: {error.cause!r}") from None
                except RayError as error:
                    raise KtError(f"trial {job.trial} {job.unit} was lost by Ray: {error}") from None
                on_done(job)
        return done
    finally:
        ray.shutdown()


REACH_TIMEOUT = 10.0
"""Seconds to wait for a cluster's port to answer: Ray itself retries an unreachable address for ever."""


def _check_reachable(address: str) -> None:
    """A :class:`KtError` unless ``HOST:PORT`` (or ``ray://HOST:PORT``) accepts a connection; other forms pass."""
    host, colon, port = address.removeprefix("ray://").rpartition(":")
    if not colon or not port.isdigit():
        return
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=REACH_TIMEOUT):
            pass
    except OSError as error:
        raise KtError(f"cannot reach the Ray cluster at {address}: {error.strerror or error}; "
                      "is `ray start --head` running there, and is the port open?") from None
