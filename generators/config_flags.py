"""Config dataclass fields <-> command-line flags, one to one (``num_objects`` <-> ``--num-objects``)."""

from __future__ import annotations

import argparse
import dataclasses
import typing
from typing import Any, Literal

from generators.recipe import RecipeConfig, bounds_text, flag, unwrap_optional

__all__ = ["add_config_arguments", "flag", "overrides_from_args"]


def add_config_arguments(parser: argparse.ArgumentParser, config_cls: type[RecipeConfig]) -> None:
    """Add one flag per field; every default is None so that only given flags override."""
    hints = typing.get_type_hints(config_cls)
    group = parser.add_argument_group(f"{config_cls.__name__} fields (override the preset)")
    for field in dataclasses.fields(config_cls):
        tp = unwrap_optional(hints[field.name])[0]
        bounds = [k for k in ("min", "max", "above", "below") if k in field.metadata]
        extra = f"; {bounds_text(field.metadata)}" if bounds else ""
        kwargs: dict[str, Any] = {"dest": field.name, "default": None,
                                  "help": field.metadata.get("help", "") + extra}
        origin = typing.get_origin(tp)
        if tp is bool:
            kwargs["action"] = argparse.BooleanOptionalAction
        elif origin is Literal:
            kwargs["choices"] = list(typing.get_args(tp))
            kwargs["type"] = type(kwargs["choices"][0])
        elif origin is tuple:
            kwargs["nargs"] = "+"
            kwargs["type"] = typing.get_args(tp)[0]
        elif tp in (int, float, str):
            kwargs["type"] = tp
        else:
            raise TypeError(f"{config_cls.__name__}.{field.name}: no flag for type {tp!r}")
        group.add_argument(flag(field.name), **kwargs)


def overrides_from_args(args: argparse.Namespace, config_cls: type[RecipeConfig]) -> dict[str, Any]:
    out = {}
    for field in dataclasses.fields(config_cls):
        value = getattr(args, field.name, None)
        if value is not None:
            out[field.name] = tuple(value) if isinstance(value, list) else value
    return out
