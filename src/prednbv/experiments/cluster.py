"""The Ray cluster a benchmark's ``--executor ray`` runs on: its address checked, and reached, before Ray is asked.

``ray.init`` on an address nothing answers retries for minutes without a word, and a malformed one is a traceback;
:func:`check_ray_address` refuses both in a few seconds with a :class:`ClusterError` that names the address and
what to do.

>>> check_ray_address(None) is None  # a local Ray instance
True
"""

from __future__ import annotations

import socket

from prednbv.errors import ConfigError

CONNECT_TIMEOUT = 5.0
"""Seconds a TCP connection to the cluster's head may take to open."""
RAY_CLIENT_PORT = 10001
"""The port of a ``ray://HOST`` address that names none (Ray Client's default)."""
ADVICE = "start a cluster with `ray start --head`, or leave out --address for a local Ray instance"


class ClusterError(ConfigError):
    """A Ray address is malformed, names no running cluster, or Ray could not connect to it."""


def check_ray_address(address: str | None, timeout: float = CONNECT_TIMEOUT) -> str | None:
    """``address`` (None: a local instance; 'auto': the cluster running on this machine; 'HOST:PORT' or
    'ray://HOST[:PORT]') once a TCP connection to its head opened within ``timeout`` seconds."""
    if address is None:
        return None
    host, port = host_port(address) if address.startswith("ray://") else _resolved(address)
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else exc.strerror or str(exc)
        raise ClusterError(f"--address {address}: no Ray cluster answers at {host}:{port} ({reason}); {ADVICE}") \
            from None
    return address


def host_port(address: str) -> tuple[str, int]:
    """('HOST', PORT) of 'HOST:PORT' or 'ray://HOST[:PORT]' (IPv6 hosts in brackets); ClusterError otherwise."""
    rest = address.removeprefix("ray://")
    if rest != address and ":" not in rest:
        rest = f"{rest}:{RAY_CLIENT_PORT}"
    host, _, port = rest.rpartition(":")
    host = host.removeprefix("[").removesuffix("]")
    if not host or "://" in host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ClusterError(f"--address {address!r} is not a Ray address: pass 'auto', HOST:PORT with a port from "
                           "1 to 65535 (e.g. 10.0.0.5:6379), or ray://HOST:PORT for Ray Client")
    return host, int(port)


def _resolved(address: str) -> tuple[str, int]:
    """The head Ray itself will dial for 'auto' (RAY_ADDRESS, then the cluster ``ray start`` left) or 'HOST:PORT'
    (localhost and 127.0.0.1 become this node's IP)."""
    from ray._private.services import canonicalize_bootstrap_address

    if address != "auto":
        host_port(address)  # our message for a malformed one
    try:
        found = canonicalize_bootstrap_address(address)
    except ConnectionError:  # 'auto' found none
        found = None
    except ValueError as exc:  # RAY_ADDRESS holds no address
        raise ClusterError(f"--address {address}: {' '.join(str(exc).split())}; {ADVICE}") from None
    if found is None:
        raise ClusterError(f"--address {address}: no Ray cluster is running on this machine; {ADVICE}")
    return host_port(found)


def connect(address: str | None, **options) -> None:
    """``ray.init(address, **options)`` after :func:`check_ray_address`, Ray's errors as one ClusterError."""
    import ray

    check_ray_address(address)
    try:
        ray.init(address=address, **options)
    except (ConnectionError, ValueError, RuntimeError, TimeoutError) as exc:
        where = f"the Ray cluster at {address}" if address else "a local Ray instance"
        raise ClusterError(f"could not connect to {where}: {' '.join(str(exc).split())}; {ADVICE}") from None
