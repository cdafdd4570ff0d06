"""The command line: Hydra app, config validation, one-line errors (exit 2), where the results are.

Why ``HYDRA_FULL_ERROR=1``: Hydra otherwise prints its own multi-line report and exits with 1;
letting its exceptions through lets us print one line naming the key and exit with 2.
"""

from __future__ import annotations

import logging
import os
import sys

import hydra
from omegaconf import DictConfig

from .config import CONF_DIR, ConfigError, register, shape_error, validate

__all__ = [
    "main",
    "check",
    "check_sweep",
    "sweep_jobs",
    "flags_first",
    "help_page",
    "storage_error",
    "version_line",
]

log = logging.getLogger("pipeline")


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
# Options of a run whose config is conf/config.yaml: the CLI checks it before Hydra writes anything.
_RUN_OPTIONS = {"-m", "--multirun", "-r", "--run"}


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
    import walker

    from .store import versions

    v = versions()
    libs = ", ".join(f"{d} {v[d]}" for d in v if d != "walkbasin")
    return f"walkbasin {v['walkbasin']} (walker source {walker.source_version()[:12]}; {libs})"


_IN_JOB = False  # True while a job runs: exceptions outside a job are composition errors


@hydra.main(version_base=None, config_path=str(CONF_DIR), config_name="config")
def _app(cfg: DictConfig) -> None:
    global _IN_JOB
    _IN_JOB = True
    _job(cfg)
    _IN_JOB = False  # not on an exception: main() must know it came from inside the job


def _job(cfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig

    from .config import apply_grid_choice
    from .tasks import check_plan, read_sections, run_summary, run_task, unused_line

    overrides = HydraConfig.get().overrides.task
    try:
        c = apply_grid_choice(validate(cfg, sections=read_sections), overrides)
        check_plan(c)
    except ConfigError as exc:
        # SystemExit passes through Hydra's job runner without its "Error executing job" report.
        print(str(exc), file=sys.stderr)
        raise SystemExit(2) from None
    unused = unused_line(c, overrides)
    if unused:  # before the run, which may take minutes
        print(unused, flush=True)
    run_dir = HydraConfig.get().runtime.output_dir
    from .engine import ClusterError

    try:
        runner = run_task(c, run_dir)
    except ClusterError as exc:
        print(str(exc), file=sys.stderr)
        raise SystemExit(2) from None
    except OSError as exc:
        # A full disk, a quota, a file system gone read-only: one line, exit 2. Stores being written
        # are left incomplete (never read as results) and resumable: rerun the same command.
        print(storage_error(exc), file=sys.stderr)
        raise SystemExit(2) from None
    stores, findings, error = run_summary(c, runner)
    print("\n".join(stores))
    print(f"run dir (logs, figures): {os.path.abspath(run_dir)}")
    if findings:
        print("\n".join(findings))
    if error:  # gamma_c not found: exit 1, the store kept
        print(error, file=sys.stderr)
        raise SystemExit(1)


def check(overrides=(), *, check_dask: bool = False):
    """Compose ``overrides`` as the CLI would and check them as a run would before it writes
    anything (:func:`pipeline.config.compose`, the sections the task reads, then
    :func:`pipeline.tasks.check_plan`); returns the composed DictConfig. Any mistake raises
    :class:`~pipeline.config.ConfigError` with the one line the CLI prints."""
    from .config import apply_grid_choice, compose, to_plain
    from .config.preflight import check_run_dirs
    from .tasks import check_plan, read_sections

    check_run_dirs(overrides)
    cfg = compose(overrides, check_dask=check_dask, sections=read_sections)
    check_plan(apply_grid_choice(to_plain(cfg), overrides))
    return cfg


def _is_multirun(args: list[str]) -> bool:
    return any(a.startswith("-") and _option(a)[0] in ("-m", "--multirun") for a in args)


def sweep_jobs(overrides: list[str]) -> list[list[str]]:
    """The overrides of every job of a ``--multirun`` sweep (Hydra's basic sweeper's cartesian
    product of the comma lists and ranges), each a list of ``key=value`` strings."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    try:
        parsed = OverridesParser.create().parse_overrides(overrides)
    except HydraException as exc:
        raise ConfigError(shape_error(exc)) from None
    return [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]


def check_sweep(args: list[str]) -> None:
    """Every job of a ``--multirun`` sweep checked as its run would be, before the first one starts
    (a bad value in one job must not leave the others' stores half made), and no two jobs alike
    (``gamma=0.016,0.016``). ConfigError otherwise."""
    from .config import to_plain

    overrides = [a for a in args if not a.startswith("-")]
    seen: list[tuple[dict, list[str]]] = []
    for job in sweep_jobs(overrides):
        try:
            cfg = to_plain(check(job, check_dask=True))
        except ConfigError as exc:
            raise ConfigError(f"{exc} [in the sweep's job {' '.join(job)}]") from None
        twin = next((j for c, j in seen if c == cfg), None)
        if twin is not None:
            what = (
                f"the sweep would run its job {' '.join(job)} twice"
                if twin == job
                else f"the sweep's jobs {' '.join(twin)} and {' '.join(job)} are the same run"
            )
            raise ConfigError(f"config error: {what}; give each value of a comma list once")
        seen.append((cfg, job))


def help_page() -> str:
    """``--help``: the tasks, config groups, keys set most and quick forms
    (:func:`pipeline.config.help.help_text` with the composed defaults)."""
    from .config import compose, to_plain
    from .config.help import help_text

    return help_text(to_plain(compose([], preflight=False)))


def _kernel_cache() -> None:
    """A writable directory for numba's compiled kernels before a run starts (a temporary one, with
    a one-line notice, where neither the package directory nor the user cache is writable);
    ConfigError (one line: set NUMBA_CACHE_DIR) where none is. --help, --version and config errors
    never get here: they load no numba."""
    from walker._cache_guard import KernelCacheError, prepare_kernel_cache

    try:
        prepare_kernel_cache()
    except KernelCacheError as exc:
        raise ConfigError(f"setup error: {exc}") from None


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit status (2 for configuration errors). On Ctrl-C it exits the
    process at once with 130 (after one line), not waiting for tiles still computing."""
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    os.environ["HYDRA_FULL_ERROR"] = "1"
    register()
    try:
        args = flags_first(list(sys.argv[1:] if argv is None else argv))
        options = {_option(a)[0] for a in args if a.startswith("-")}
        if "--version" in options:
            print(version_line())  # Hydra's own --version prints only Hydra's
            return 0
        if options & {"-h", "--help"}:
            print(help_page())  # Hydra's would print the whole config: 180 lines
            return 0
        if options <= _RUN_OPTIONS:  # a run (not --cfg, --info, another config dir): checked first
            if _is_multirun(args):
                check_sweep(args)
            else:
                # The scheduler's handshake is left to the job: distributed imported before Hydra
                # sets up logging keeps a handler of its own, and its log lines would go to stderr.
                check([a for a in args if not a.startswith("-")])
            _kernel_cache()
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
