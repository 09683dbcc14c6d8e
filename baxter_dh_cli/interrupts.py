"""Ctrl-C and SIGTERM held back across a step that must not be cut midway.

An interrupt raised inside a compiled extension's initialisation does not unwind: importing
yourdfpy imports trimesh and, through it, manifold3d, whose nanobind module aborts the whole
process ("Critical nanobind error", SIGABRT) when a KeyboardInterrupt lands while it creates
its types. Such an import runs with the signals held; one that arrives meanwhile is delivered
when the import ends, and unwinds as it always does (exit 130 on Ctrl-C, 143 on SIGTERM).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

HELD = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def deferred(signals: tuple[int, ...] = HELD) -> Iterator[None]:
    """Run the block with ``signals`` held back: each one that arrives is raised again, to the
    handler in place before, once the block ends (normally or not). Where no handler can be
    set (a thread other than the main one, which never receives them), the block runs as is."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    before: dict[int, object] = {}

    def hold(signum, frame) -> None:
        caught.append(signum)

    try:
        for number in signals:
            before[number] = signal.signal(number, hold)
    except (ValueError, OSError):  # not settable here: leave the others as they were too
        _restore(before)
        yield
        return
    try:
        yield
    finally:
        _restore(before)
        for number in dict.fromkeys(caught):  # once each, in the order they came
            signal.raise_signal(number)


def _restore(before: dict[int, object]) -> None:
    for number, handler in before.items():
        # None: a handler set outside Python; the default is the nearest that can be set again
        signal.signal(number, signal.SIG_DFL if handler is None else handler)  # type: ignore[arg-type]
