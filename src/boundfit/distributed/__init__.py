"""Running pavings and global least squares on a Dask cluster (docs/distributed.md).

``feasible_set(..., client=...)`` and ``global_lsq(..., client=...)`` take a
``dask.distributed.Client`` or a scheduler address ("tcp://host:8786"); :func:`cluster` is
the context manager the command line uses for ``--scheduler`` and ``--local-workers``.
dask.distributed is optional (``pip install boundfit[dask]``): without it, asking for a
cluster raises an ImportError that says so.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
import re
import time
from typing import Any, Iterator

from .. import checks

__all__ = ["SchedulerUnreachable", "cluster", "connect", "require_distributed"]

INSTALL_HINT = "pip install 'boundfit[dask]'"
CONNECT_TIMEOUT = 10.0          # seconds to reach a scheduler, by default
PROBE_THREAD = "boundfit scheduler probe"      # the name of _probe's thread


class SchedulerUnreachable(ValueError):
    """The scheduler at an address could not be reached within the timeout."""

    def __init__(self, address: str, timeout: float, reason: str = ""):
        self.address, self.timeout = address, timeout
        tail = f" ({reason})" if reason else ""
        super().__init__(f"cannot reach the Dask scheduler at {address} within {timeout:g} s"
                         f"{tail}; start one with 'dask scheduler' and workers with "
                         f"'dask worker {address}', or check the address")


def require_distributed():
    """The dask.distributed module, or an ImportError saying what to install."""
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(f"running on a Dask cluster needs dask.distributed: "
                          f"{INSTALL_HINT}") from exc
    return distributed


def connect(client: Any, timeout: float = CONNECT_TIMEOUT):
    """(Client, owned) for ``client``: a ``distributed.Client`` as it is (owned False), or a
    scheduler address (a str "tcp://host:port" or "host:port"), connected within
    ``timeout`` seconds (owned True: the caller closes it). ValueError for text that is
    not such an address, :class:`SchedulerUnreachable` when nothing that speaks Dask's
    protocol answers there in time, TypeError for anything else. Other deployments
    (tls://, ws://, inproc://) take a Client made with their configuration."""
    distributed = require_distributed()
    if isinstance(client, distributed.Client):
        return client, False
    if not isinstance(client, str):
        raise TypeError(f"client must be a dask.distributed.Client, a scheduler address "
                        f"such as 'tcp://host:8786', or None, got {client!r}")
    timeout = _seconds(timeout)
    address = client.strip()
    host_port = _host_and_port(distributed, client)
    _probe(distributed, address, host_port, timeout)
    try:
        return distributed.Client(address, timeout=timeout), True
    except (OSError, TimeoutError) as exc:
        raise SchedulerUnreachable(address, timeout, type(exc).__name__) from None


def _host_and_port(distributed: Any, text: str) -> tuple[str, int]:
    """(host, port) of a scheduler address ("tcp://host:8786", or "host:8786": tcp is
    Dask's default scheme); ValueError, naming the text, for anything else ("", "tcp://host"
    without a port, a port that is not a number in 1..65535, another scheme). Checked
    before any Client is made: a Client that fails to start can leave Dask's IO loop
    runner in a state where the next one fails with a bare AssertionError."""
    def refused(why: str) -> ValueError:
        return ValueError(f"{text!r} is not a scheduler address such as 'tcp://host:8786' "
                          f"({why})")
    address = text.strip()
    if not address:
        raise refused("it is blank")
    scheme = address.split("://", 1)[0] if "://" in address else "tcp"
    if scheme != "tcp":
        raise refused(f"boundfit connects to tcp:// addresses; for {scheme}://, pass a "
                      f"dask.distributed.Client made with its configuration")
    location = address.split("://")[-1]
    try:
        host, port = distributed.comm.addressing.parse_host_port(location)
    except ValueError as exc:
        raise refused(str(exc)) from None
    if not re.fullmatch(r"[0-9]+", location.rsplit(":", 1)[-1]):
        raise refused("its port must be written in the digits 0-9")
    if not host or not 0 < port < 65536:
        raise refused("it needs a host and a port in 1..65535")
    return host.strip("[]"), port


def _probe(distributed: Any, address: str, host_port: tuple[str, int],
           timeout: float) -> None:
    """SchedulerUnreachable unless a Dask scheduler answers at ``address`` within
    ``timeout`` seconds (about): a socket connection first (nobody listening, a host that
    does not resolve), then Dask's comm handshake and its identity request (a server that
    accepts but does not speak Dask's protocol, or never answers, would otherwise hang the
    Client's start, whose timeout does not cover the handshake; a worker's address answers
    with type "Worker"). Runs in a thread of its own with its own event loop (so that a
    name lookup that hangs is bounded too, and it works where the caller already runs a
    loop, as in Jupyter), left behind if it does not return in time."""
    import asyncio
    import socket
    import threading
    outcome: dict = {}

    async def identity() -> str:
        comm = await distributed.comm.connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            reply = await comm.read()
        finally:
            await comm.close()
        return str(reply.get("type")) if isinstance(reply, dict) else repr(reply)[:40]

    def attempt() -> None:
        try:
            with socket.create_connection(host_port, timeout=timeout):
                pass
            outcome["type"] = asyncio.run(asyncio.wait_for(identity(), timeout))
        except BaseException as exc:      # reported by the caller below
            outcome["error"] = type(exc).__name__

    thread = threading.Thread(target=attempt, name=PROBE_THREAD, daemon=True)
    thread.start()
    thread.join(timeout + 1.0)
    kind = outcome.get("type")
    if kind == "Scheduler":
        return
    if kind is not None:
        raise ValueError(f"{address!r} is not a scheduler address: a Dask {kind} answers "
                         f"there; give the scheduler's ('dask scheduler' prints it)")
    raise SchedulerUnreachable(address, timeout, outcome.get("error", "no answer"))


@contextlib.contextmanager
def cluster(scheduler: str | None = None, local_workers: int | None = None,
            timeout: float = CONNECT_TIMEOUT, threads_per_worker: int = 1) -> Iterator[Any]:
    """The Client for a command-line run, or None (in process) when neither is given.

    ``scheduler``: the address of a running scheduler (``dask scheduler`` prints it);
    ``local_workers``: start a ``LocalCluster`` of that many worker processes, each with
    ``threads_per_worker`` threads, for the call (to try it on one machine). Not both.
    Raises :class:`SchedulerUnreachable` (a ValueError, naming the address and the timeout)
    when the scheduler does not answer within ``timeout`` seconds; the client (and a local
    cluster) are closed on leaving."""
    if scheduler is not None and local_workers is not None:
        raise ValueError("give a scheduler address or a number of local workers, not both")
    if scheduler is None and local_workers is None:
        yield None
        return
    distributed = require_distributed()
    if scheduler is not None:
        client, _ = connect(scheduler, timeout)
        with client:
            yield client
        return
    workers = checks.whole_number("local_workers", local_workers, 1)
    with distributed.LocalCluster(n_workers=workers, processes=True,
                                  threads_per_worker=threads_per_worker,
                                  dashboard_address=None) as local, \
            distributed.Client(local, timeout=_seconds(timeout)) as client:
        yield client


@contextlib.contextmanager
def client_for(client: Any, timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """:func:`connect` as a context manager: a client made from an address is closed on
    leaving, a given one is left open."""
    resolved, owned = connect(client, timeout)
    try:
        yield resolved
    finally:
        if owned:
            resolved.close()


@dataclass
class RunStats:
    """What a distributed run did, in the counters both drivers keep: tasks sent (0: it
    stayed in process), bytes of boxes shipped out and back, seconds in process first and
    inside tasks (wall, and CPU of the worker processes, summed)."""

    tasks: int = 0
    box_bytes_out: int = 0
    box_bytes_back: int = 0
    local_seconds: float = 0.0
    task_seconds: float = 0.0
    task_cpu_seconds: float = 0.0

    def as_dict(self) -> dict:
        return dict(self.__dict__)


SCATTER_TRIES = 5               # scatters of a job retried when a worker dies meanwhile


def scatter_everywhere(client: Any, value: Any, timeout: float = 60.0):
    """``value`` on every worker of the cluster (one Future to pass to tasks), sent once;
    retried when a worker dies during the scatter (a worker that joins later fetches it
    from a peer when a task needs it)."""
    for attempt in range(SCATTER_TRIES):
        try:
            client.wait_for_workers(1, timeout=timeout)
            return client.scatter(value, broadcast=True, hash=False)
        except OSError:                 # CommClosedError: a worker went away meanwhile
            if attempt == SCATTER_TRIES - 1:
                raise
            time.sleep(0.2 * (attempt + 1))
    raise AssertionError("unreachable")


def worker_count(client: Any) -> int:
    """The threads of the cluster's workers (at least 1): the tasks it runs at once."""
    workers = client.scheduler_info(n_workers=-1).get("workers", {})
    return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))


MAX_TIMEOUT = 86400.0           # seconds: a day (sockets take no more than about 2**31 ms)


def _seconds(value: Any) -> float:
    seconds = checks.real_number("timeout (seconds)", value, 0.0, strict=True)
    if seconds > MAX_TIMEOUT:
        raise checks.Invalid("timeout (seconds)", f"at most {MAX_TIMEOUT:g}", value)
    return seconds
