"""A name -> object registry, loud on collisions and lazy on imports.

Entries may be ``"module:attr"`` strings, imported on first use, so that listing a registry never
imports torch or bpy. Recipes, benchmark datasets, methods and metrics all use this one class.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from typing import Any, Generic, TypeVar

from generators.errors import UsageError

T = TypeVar("T")


def resolve(reference: str) -> Any:
    """Import ``"package.module:attr"`` (attr may be dotted) and return the object."""
    module_name, sep, attr = reference.partition(":")
    if not sep or not module_name or not attr:
        raise UsageError(f"{reference!r} is not of the form 'module:attr'")
    try:
        obj: Any = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise UsageError(f"cannot import {module_name!r} for {reference!r}: {exc}") from exc
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError as exc:
            raise UsageError(f"{module_name!r} has no attribute {attr!r}") from exc
    return obj


def reference_of(obj: Any) -> str:
    """The ``"module:attr"`` string that `resolve` maps back to ``obj``."""
    return f"{obj.__module__}:{obj.__qualname__}"


class Registry(Generic[T]):
    """Maps names to objects or to lazy ``"module:attr"`` references."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._entries: dict[str, T | str] = {}

    def register(self, name: str, target: T | str) -> None:
        if name in self._entries:
            raise KeyError(f"{self.kind} {name!r} is already registered")
        self._entries[name] = target

    def unregister(self, name: str) -> None:
        del self._entries[name]

    def get(self, name: str) -> T:
        if name not in self._entries:
            choices = ", ".join(self.names()) or "none registered"
            raise UsageError(f"unknown {self.kind} {name!r} (choose from: {choices})")
        target = self._entries[name]
        if isinstance(target, str):
            target = resolve(target)
            self._entries[name] = target
        return target

    def names(self) -> list[str]:
        return sorted(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())
