"""A tab's undo history: the states before each edit, and those undone (to redo), as a pure class."""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from typing import Generic, TypeVar

T = TypeVar("T")

DEFAULT_DEPTH = 200  # steps kept per tab (the issue asks for at least 100)


class History(Generic[T]):
    """Undo and redo over states of type T.

    `record(state, group)` is told every new state; the one it replaces becomes an undo step. A
    run of records of one `group` (a drag's events, a slider being moved) is one step, until
    `close_group` or a record of another group. A new edit clears the redo stack; at most `depth`
    steps are kept (the oldest go first).
    """

    def __init__(self, state: T, depth: int = DEFAULT_DEPTH):
        if depth < 1:
            raise ValueError(f"depth: must be at least 1, got {depth}")
        self.current = state
        self.past: deque[T] = deque(maxlen=depth)
        self.future: list[T] = []
        self._group: Hashable | None = None

    def record(self, state: T, group: Hashable | None = None) -> bool:
        """`state` is now current; True if that made a new undo step (not a repeat, not a group's next event)."""
        if state == self.current:
            return False
        continuing = group is not None and group == self._group
        if not continuing:
            self.past.append(self.current)
        self.current = state
        self.future.clear()
        self._group = group
        return not continuing

    def close_group(self) -> None:
        """The group under way ended (a drag was let go): the next record is a step of its own."""
        self._group = None

    def reset(self, state: T) -> None:
        """Forget every step; `state` is current (a new tab's first scenario)."""
        self.current = state
        self.past.clear()
        self.future.clear()
        self._group = None

    def undo(self) -> T | None:
        """The state before the last step (now current), or None if there is nothing to undo."""
        if not self.past:
            return None
        self.future.append(self.current)
        self.current = self.past.pop()
        self._group = None
        return self.current

    def redo(self) -> T | None:
        """The state the last undo left (now current), or None if there is nothing to redo."""
        if not self.future:
            return None
        self.past.append(self.current)
        self.current = self.future.pop()
        self._group = None
        return self.current

    @property
    def can_undo(self) -> bool:
        return bool(self.past)

    @property
    def can_redo(self) -> bool:
        return bool(self.future)
