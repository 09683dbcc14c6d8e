"""Messages for people on stderr: styled through rich on a terminal, plain lines elsewhere.

In a pipe, a log file or CI, rich would print the same words without styles, only wrapped at
100 columns, and importing ``rich.console`` costs ~20 ms of every run. There each message is
one plain line, whole (a log is read with grep). ``FORCE_COLOR`` asks for styles anyway, as
it does of rich.

Everything goes through ``STREAM``: a stderr that is closed or gone (``2>&-``, a pipe into
``head``) loses the messages, not the conversion; the result is still written and the exit
code still says how it went.
"""

from __future__ import annotations

import io
import os
import sys


class _Stream(io.TextIOBase):
    """``sys.stderr`` as it is at each write (tests swap it), writes dropped once it is gone."""

    def __init__(self):
        super().__init__()
        self.gone = False

    def writable(self) -> bool:
        return True

    def write(self, text: str) -> int:
        if not self.gone:
            try:
                sys.stderr.write(text)
            except (AttributeError, OSError, ValueError):  # None, broken pipe, closed
                self.gone = True
        return len(text)

    def flush(self) -> None:
        if not self.gone:
            try:
                sys.stderr.flush()
            except (AttributeError, OSError, ValueError):
                self.gone = True

    def isatty(self) -> bool:
        try:
            return not self.gone and sys.stderr.isatty()
        except (AttributeError, OSError, ValueError):
            return False


STREAM = _Stream()


def styled() -> bool:
    """Whether stderr gets rich's styles: a terminal, or ``FORCE_COLOR`` set."""
    return STREAM.isatty() or bool(os.environ.get("FORCE_COLOR"))


def console():
    """A rich console on stderr (tables, markup): as wide as the terminal, else 100 columns."""
    from rich.console import Console

    return Console(file=STREAM, highlight=False, width=None if STREAM.isatty() else 100)


class Stderr:
    """Lines to stderr, each styled as a whole (``style`` is a rich style) where styles show."""

    def __init__(self):
        self.styled = styled()
        self._console = None

    def line(self, text: str, style: str | None = None) -> None:
        if self.styled:
            from rich.text import Text

            self._rich().print(Text(text, style=style or ""))
        else:
            STREAM.write(text + "\n")

    def lines(self, items) -> None:
        """``(text, style)`` pairs, as ``export.table.lines`` gives them."""
        for text, style in items:
            self.line(text, style)

    def error(self, message: str) -> None:
        """``error: message`` on one line (never wrapped), the word red on a terminal."""
        if self.styled:
            from rich.text import Text

            self._rich().print(Text.assemble(("error:", "bold red"), " ", message), soft_wrap=True)
        else:
            STREAM.write(f"error: {message}\n")

    def _rich(self):
        if self._console is None:
            self._console = console()
        return self._console
