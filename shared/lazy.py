"""`cached_property` without a lock.

Python 3.11's `functools.cached_property` takes a re-entrant lock, shared by all instances, on
every first access of every instance (3.12 dropped it). The strategy makes a fresh situation
each cycle and asks some twenty of its facts for the first time, so the lock is paid twenty
times a cycle for nothing: a robot process decides on one thread.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Generic, TypeVar, overload

T = TypeVar("T")

__all__ = ["cached_property"]


class cached_property(Generic[T]):  # noqa: N801 - the name of the functools descriptor it replaces
    """Computed on first access, then stored in the instance's ``__dict__`` under the same
    name, where the attribute is found from then on without calling the descriptor."""

    def __init__(self, func: Callable[[Any], T]) -> None:
        self.func = func
        self.attrname: str | None = None
        self.__doc__ = func.__doc__

    def __set_name__(self, owner: type, name: str) -> None:
        self.attrname = name

    @overload
    def __get__(self, instance: None, owner: type | None = None) -> "cached_property[T]": ...

    @overload
    def __get__(self, instance: object, owner: type | None = None) -> T: ...

    def __get__(self, instance: object | None, owner: type | None = None) -> Any:
        if instance is None:
            return self
        if self.attrname is None:
            raise TypeError("cached_property used without __set_name__")
        value = instance.__dict__[self.attrname] = self.func(instance)
        return value
