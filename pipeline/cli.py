"""The command line: Hydra app, config validation, one-line errors (exit 2), where the results are.

Why ``HYDRA_FULL_ERROR=1``: Hydra otherwise prints its own multi-line report and exits with 1;
letting its exceptions through lets us print one line naming the key and exit with 2.
"""

from __future__ import annotations

import logging
import os
import re
import sys

import hydra
from omegaconf import DictConfig

from .config import ConfigError, register, unknown_key_message, validate

__all__ = ["main", "check", "flags_first", "shape_error", "storage_error", "version_line"]

log = logging.getLogger("pipeline")
_CONF = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "conf")


def shape_error(exc: BaseException) -> str:
    """One line for a Hydra/OmegaConf composition error: the key and what is allowed."""
    texts = [str(exc)] + [str(e) for e in (exc.__cause__, exc.__context__) if e is not None]
    text = "\n".join(texts)
    key = None
    for pat in (
        r"full_key: ([\w.\[\]]+)",
        r"Could not override '([^']+)'",
        r"Key '([\w.]+)' is not in struct",
    ):
        m = re.search(pat, text)
        if m:
            key = m.group(1)
            break
    m = re.search(r"Value '([^']*)' (?:of type '\w+' )?could not be converted to (\w+)", text)
    if m:
        return f"config error: {key} must be of type {m.group(2)} (got {m.group(1)!r})"
    m = re.search(r"Could not find '([^']+)'", text)
    if m:
        group = m.group(1).split("/")[0]
        gdir = os.path.join(_CONF, group)
        avail = sorted(p[:-5] for p in os.listdir(gdir)) if os.path.isdir(gdir) else []
        return f"config error: {m.group(1)} is not a known preset; {group} must be one of {' | '.join(avail)}"
    m = re.search(r"Error merging override ([\w.]+)=", text)
    if m:
        cause = next((t for t in texts[1:] if t.strip()), "wrong type").strip().splitlines()[0]
        return f"config error: {m.group(1)} must match the schema's type ({cause})"
    if key and ("not in struct" in text or "Could not override" in text or "Could not append" in text):
        return unknown_key_message(key)
    first = text.strip().splitlines()[0] if text.strip() else type(exc).__name__
    if key:
        return f"config error: {key} is not valid ({first})"
    return f"config error: {first}"


def storage_error(exc: OSError) -> str:
    """One line for an OSError while writing results (ENOSPC, EDQUOT, EROFS, EACCES, ...)."""
    import errno

    name = errno.errorcode.get(exc.errno, "OSError") if exc.errno else type(exc).__name__
    what = exc.strerror or str(exc) or type(exc).__name__
    where = f" ({exc.filename})" if exc.filename else ""
    return (
        f"storage error: {name}: {what}{where}; nothing incomplete is trusted: free space or fix the "
        "storage, then rerun the same command to resume"
    ).replace("\n", " ")


# Hydra's options that take the next token as their value (hydra._internal.utils.get_args_parser);
# --info's value is optional and one of these words.
_VALUED = {"-c", "--cfg", "-p", "--package", "-cp", "--config-path", "-cn", "--config-name"}
_VALUED |= {"-cd", "--config-dir", "--experimental-rerun"}
_INFO = {"-i", "--info"}
_INFO_VALUES = {"all", "config", "defaults", "defaults-tree", "plugins", "searchpath"}
_SWITCHES = {"-h", "--help", "--hydra-help", "--version", "--resolve", "-r", "--run", "-m", "--multirun"}
_SWITCHES |= {"-sc", "--shell-completion"}
_KNOWN = _VALUED | _INFO | _SWITCHES


def _option(a: str) -> tuple[str, bool]:
    """The Hydra option that token ``a`` names, as argparse reads it (``--name=value``, a unique
    prefix of a long option, a short option with its value attached: ``-cjob``), and whether its
    value is in the token; ConfigError (one line) for one Hydra does not know, which Hydra's parser
    would report under its whole usage text."""
    name, attached = (a.split("=", 1)[0], True) if "=" in a else (a, False)
    if name in _KNOWN:
        return name, attached
    if name.startswith("--"):
        matches = [k for k in _KNOWN if k.startswith(name) and k.startswith("--")]
        if len(matches) == 1:
            return matches[0], attached
    elif a[:2] in _VALUED | _INFO and "=" not in a:
        return a[:2], True
    raise ConfigError(
        f"config error: unknown or ambiguous option {name!r}; overrides are key=value, options are "
        "--multirun (-m), --cfg job|hydra|all, --info, --help (python -m pipeline --help)"
    )


def flags_first(args: list[str]) -> list[str]:
    """``args`` with Hydra's options (and their values) moved before the overrides, the order of
    each kept: Hydra's parser takes the overrides only as one run, so ``gamma=0.016,0.019 --multirun
    grid=paper`` (an override after the flag) would stop with "unrecognized arguments". (An
    override never starts with ``-``: its prefixes are ``+``, ``++`` and ``~``.) Raises
    :class:`ConfigError` for an unknown option or one without its value."""
    flags, overrides = [], []
    i = 0
    while i < len(args):
        a = args[i]
        if not a.startswith("-"):
            overrides.append(a)
            i += 1
            continue
        name, attached = _option(a)
        flags.append(a)
        nxt = args[i + 1] if i + 1 < len(args) else None
        if name in _VALUED and not attached:
            if nxt is None or nxt.startswith("-"):
                raise ConfigError(f"config error: option {name} needs a value")
            flags.append(nxt)
            i += 1
        elif name in _INFO and not attached and nxt in _INFO_VALUES:
            flags.append(nxt)
            i += 1
        i += 1
    return flags + overrides


def version_line() -> str:
    """``walkbasin <version>`` with the walker's source hash (what the result keys depend on) and the
    versions of the libraries that write and read the results."""
    from importlib.metadata import PackageNotFoundError, version

    import walker

    def v(dist: str) -> str:
        try:
            return version(dist)
        except PackageNotFoundError:
            return "not installed"

    libs = ", ".join(f"{d} {v(d)}" for d in ("numba", "numpy", "dask", "xarray", "zarr", "hydra-core"))
    return f"walkbasin {v('walkbasin')} (walker source {walker.source_version()[:12]}; {libs})"


_IN_JOB = False  # True while a job runs: exceptions outside a job are composition errors


@hydra.main(version_base=None, config_path=_CONF, config_name="config")
def _app(cfg: DictConfig) -> None:
    global _IN_JOB
    _IN_JOB = True
    _job(cfg)
    _IN_JOB = False  # not on an exception: main() must know it came from inside the job


def _job(cfg: DictConfig) -> None:
    try:
        validate(cfg)
    except ConfigError as exc:
        # SystemExit passes through Hydra's job runner without its "Error executing job" report.
        print(str(exc), file=sys.stderr)
        raise SystemExit(2) from None
    from hydra.core.hydra_config import HydraConfig

    from .tasks import run_task

    run_dir = HydraConfig.get().runtime.output_dir
    try:
        results = run_task(cfg, run_dir)
    except OSError as exc:
        # A full disk, a quota, a file system gone read-only: one line, exit 2. Stores being written
        # are left incomplete (never read as results) and resumable: rerun the same command.
        print(storage_error(exc), file=sys.stderr)
        raise SystemExit(2) from None
    counts = {s: sum(r.status == s for r in results) for s in ("computed", "resumed", "cached")}
    from .store import normalize_root

    root = normalize_root(cfg.output.root) + "/store"
    print(
        f"results: {root} ({counts['computed']} computed, {counts['resumed']} resumed, "
        f"{counts['cached']} cached)"
    )
    for r in results:
        print(f"  {r.stage:<10} {r.status:<8} {r.path}")
    print(f"run dir (logs, figures): {os.path.abspath(run_dir)}")


def check(overrides=(), *, check_dask: bool = False):
    """Compose ``overrides`` as the CLI would (Hydra's compose API) and validate the result.

    Returns the composed DictConfig; any mistake raises :class:`ConfigError` with the one line the
    CLI prints. Touches no storage (the ``output.root`` check removes what it creates).
    """
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    register()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=_CONF, version_base=None):
            cfg = compose(config_name="config", overrides=list(overrides))
        validate(cfg, check_dask=check_dask)
    except ConfigError:
        raise
    except (HydraException, OmegaConfBaseException) as exc:
        inner = exc.__cause__ or exc.__context__
        raise ConfigError(str(inner) if isinstance(inner, ConfigError) else shape_error(exc)) from None
    except Exception as exc:  # unwrapped conversion errors (OverflowError), as in main()
        raise ConfigError(shape_error(exc)) from None
    finally:
        GlobalHydra.instance().clear()
    return cfg


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status (2 for configuration errors). On Ctrl-C it exits the
    process at once with 130 (after one line), not waiting for tiles still computing."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    os.environ["HYDRA_FULL_ERROR"] = "1"
    register()
    try:
        args = flags_first(list(sys.argv[1:] if argv is None else argv))
        if any(a.startswith("-") and _option(a)[0] == "--version" for a in args):
            print(version_line())  # Hydra's own --version prints only Hydra's
            return 0
        sys.argv = [sys.argv[0], *args]
        _app()
    except ConfigError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # Ctrl-C: what was being written is incomplete and never trusted (tiles without their done
        # mark, stores without complete); the tiles already done are kept and a rerun resumes.
        print(
            "interrupted: finished stores and tiles are kept, nothing incomplete is trusted; rerun "
            "the same command to resume",
            file=sys.stderr,
        )
        # Now, not after the tiles still computing on dask's threads (interpreter exit joins them:
        # a tile's time, and a second Ctrl-C there prints a traceback). Killing them is as safe as
        # SIGKILL, which the crash tests cover at every write; the main thread has unwound its
        # locks and temp dirs already.
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    except (HydraException, OmegaConfBaseException) as exc:
        inner = exc.__cause__ or exc.__context__
        if isinstance(inner, ConfigError):
            print(str(inner), file=sys.stderr)
        else:
            print(shape_error(exc), file=sys.stderr)
        return 2
    except Exception as exc:
        if _IN_JOB:
            raise
        # OmegaConf lets a few conversion errors through unwrapped (OverflowError for 1e400 digits).
        print(shape_error(exc), file=sys.stderr)
        return 2
    return 0
