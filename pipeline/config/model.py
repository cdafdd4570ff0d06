"""The walker model a config selects (the ``model`` group, ``conf/model/``) as a
:class:`walker.models.Model`: :func:`model_of` builds it once from the config, and every stage passes
it to walker as ``model=``; :func:`model_record` is what store keys and provenance hold.

:mod:`walker.models` imports no numba, so this module may be imported by the config layer.
"""

from __future__ import annotations

from walker.models import MODELS, Model, build

from .checks import ConfigError

__all__ = ["MODEL_KEYS", "model_of", "model_params", "model_record", "model_overrides"]

# The parameter keys of the model section (every model's parameters; ``name`` selects the model).
MODEL_KEYS = tuple(dict.fromkeys(p.name for ctor in MODELS.values() for p in ctor().parameters))


def model_params(section: dict) -> dict:
    """The parameter values a ``model`` section sets (``null``: not set, the model's default)."""
    return {k: v for k, v in section.items() if k != "name" and v is not None}


def model_of(cfg: dict) -> Model:
    """The :class:`walker.models.Model` of the plain config ``cfg`` (its ``model`` section);
    :class:`ConfigError` (one line) for an unknown model, parameter or a value out of range."""
    section = cfg["model"]
    try:
        return build(section["name"], **model_params(section))
    except ValueError as exc:
        raise ConfigError(f"config error: model: {exc}") from None


def model_record(cfg: dict) -> dict:
    """The model of ``cfg`` as a JSON-able record (``{"name": ..., **parameters}``): what every store
    key and provenance holds, so that stores of different models never share a key and the key of
    a model does not depend on keys of another model's parameters."""
    return model_of(cfg).key()


def model_overrides(model) -> list[str]:
    """Command-line overrides selecting ``model`` (None: none, the default model; a model's name; or
    a :class:`walker.models.Model`, with its parameters)."""
    if model is None:
        return []
    if isinstance(model, str):
        return [f"model={model}"]
    if not isinstance(model, Model):
        raise ValueError(f"model must be None, a model's name or a walker.models.Model, got {model!r}")
    return [f"model={model.name}", *(f"model.{k}={float(v)!r}" for k, v in model.params.items())]
