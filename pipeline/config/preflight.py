"""The probes a run makes before it writes anything: can it write its output root, and does a dask
scheduler answer at the address given. Each failure is one :class:`ConfigError` line.

These are the only checks of the configuration that touch the outside world; each is bounded in
time (``SCHEDULER_TIMEOUT``, the file system's or object store's own call) and leaves nothing behind.
"""

from __future__ import annotations

import os
import uuid

from .checks import ConfigError, fail
from .roots import ROOT_REFUSED, is_fs_root, is_url, normalize_root

__all__ = [
    "preflight",
    "check_model_gait",
    "check_root",
    "check_run_dirs",
    "check_scheduler",
    "SCHEDULER_TIMEOUT",
]

SCHEDULER_TIMEOUT = 5.0  # seconds for a dask scheduler to complete its handshake and say who it is


def _check_url(key: str, url: str) -> None:
    """An fsspec URL: its protocol known and installed, and a probe object written and removed there."""
    try:
        import fsspec

        fs, root = fsspec.core.url_to_fs(url)
    except Exception as exc:  # unknown protocol, missing package, a malformed URL: each its own type
        fail(
            key, f"a directory path or an fsspec URL whose protocol is installed ({type(exc).__name__})", url
        )
    probe = f"{root.rstrip('/')}/.walkbasin-probe-{uuid.uuid4().hex[:8]}"
    try:
        with fs.open(probe, "wb") as f:
            f.write(b"")
        fs.rm(probe)
    except Exception as exc:  # credentials, a missing bucket, no network: each backend its own type
        fail(key, f"a URL this process can write to ({type(exc).__name__})", url)


def check_root(key: str, root: str) -> None:
    """``root`` (a path or URL) can be written: not the file-system root, not an existing file, and
    a temp dir in its nearest existing ancestor (or a probe object at a URL) is created and removed
    at once."""
    absolute = normalize_root(root)
    if is_url(absolute):
        _check_url(key, root)
        return
    if is_fs_root(absolute):
        fail(key, ROOT_REFUSED, root)
    p = absolute
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            break
        p = parent
    if not os.path.isdir(p):
        fail(key, "a writable directory (or one that can be created)", root)
    import tempfile

    # Really try (access() says yes to root even on /proc).
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".walkbasin-check-", dir=p))
    except (OSError, ValueError):
        fail(key, "a writable directory (or one that can be created)", root)


# Hydra's directories a command line may set: Hydra creates them (config, log) before a job runs.
RUN_DIR_KEYS = ("hydra.run.dir", "hydra.sweep.dir")


def check_run_dirs(overrides) -> None:
    """The directories Hydra will write, where ``overrides`` (``key=value`` strings) set them: each
    must pass :func:`check_root` (not ``/``, not a file, writable). Values with an interpolation
    (``${now:...}``) are checked by Hydra when it resolves them. Raises :class:`ConfigError`."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    for o in overrides:
        key = o.lstrip("+~").split("=", 1)[0]
        if key not in RUN_DIR_KEYS or "=" not in o:
            continue
        try:
            value = OverridesParser.create().parse_override(o).value()
        except HydraException:
            continue  # composing reports it, with its own line
        for v in getattr(value, "list", [value]):  # a sweep's choices (a,b), or the one value
            if not isinstance(v, str) or "${" in v:
                continue
            if not v.strip():
                fail(key, "a non-empty directory path", v)
            check_root(key, v)


def check_scheduler(key: str, address: str, timeout: float = SCHEDULER_TIMEOUT) -> None:
    """A dask scheduler answers at ``address``: distributed's handshake and an ``identity`` call that
    says ``Scheduler``, all within ``timeout`` seconds (a port that accepts TCP but speaks another
    protocol is refused, not waited on)."""
    import asyncio

    async def identity():
        from distributed.comm import connect

        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    try:
        ident = asyncio.run(asyncio.wait_for(identity(), timeout))
    except (Exception, asyncio.TimeoutError) as exc:
        why = (
            f"no answer within {timeout:g} s"
            if isinstance(exc, (asyncio.TimeoutError, TimeoutError))
            else type(exc).__name__
        )
        fail(key, f"empty (local threads) or tcp://host:port of a running dask scheduler ({why})", address)
    if not isinstance(ident, dict) or ident.get("type") != "Scheduler":
        fail(
            key,
            "empty (local threads) or tcp://host:port of a running dask scheduler (not a scheduler)",
            address,
        )


def check_model_gait(c: dict) -> None:
    """A model with push-off feedback (``model.push_off_gain > 0``) needs the period-1 gait the
    feedback holds, at ``gamma`` and at each of ``experiment.gammas``
    (:func:`walker.feedback.energy_target`: compiles and runs numba kernels, so only here, and only
    for such a model). Raises :class:`ConfigError` (one line) where there is none."""
    from .model import model_of

    model = model_of(c)
    if not model.feedback:
        return
    from walker.feedback import energy_target

    for key, g in [("gamma", c["gamma"]), *(("experiment.gammas", g) for g in c["experiment"]["gammas"])]:
        try:
            energy_target(model, g)
        except ValueError as exc:
            raise ConfigError(f"config error: model.push_off_gain at {key}={g:g}: {exc}") from None


def preflight(c: dict, *, check_dask: bool = True) -> None:
    """The probes of a validated plain config: ``output.root`` writable; the gait a feedback model
    needs (:func:`check_model_gait`); with ``check_dask``, a scheduler at ``dask.address`` (when
    set). Raises :class:`ConfigError`."""
    check_root("output.root", c["output"]["root"])
    check_model_gait(c)
    if check_dask and c["dask"]["address"]:
        check_scheduler("dask.address", c["dask"]["address"])
