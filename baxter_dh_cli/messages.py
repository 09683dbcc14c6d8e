"""Messages for people on stderr: styled through rich on a terminal, plain lines elsewhere.

In a pipe, a log file or CI, rich would print the same words without styles, only wrapped at
100 columns, and importing ``rich.console`` costs ~20 ms of every run. There each message is
one plain line, whole (a log is read with grep). ``FORCE_COLOR`` asks for styles anyway, as
it does of rich.
"""

from __future__ import annotations

import os
import sys


def styled() -> bool:
    """Whether stderr gets rich's styles: a terminal, or ``FORCE_COLOR`` set."""
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):  # replaced or closed
        tty = False
    return tty or bool(os.environ.get("FORCE_COLOR"))


def console():
    """A rich console on stderr (tables, markup): as wide as the terminal, else 100 columns."""
    from rich.console import Console

    return Console(stderr=True, highlight=False, width=None if sys.stderr.isatty() else 100)


class Stderr:
    """Lines to stderr, each styled as a whole (``style`` is a rich style) where styles show.

    A stderr that is closed or gone (``2>&-``, a pipe into ``head``) loses the messages, not
    the conversion: the result is still written and the exit code still says how it went.
    """

    def __init__(self):
        self.styled = styled()
        self._console = None
        self.gone = False

    def line(self, text: str, style: str | None = None) -> None:
        if self.styled:
            from rich.text import Text

            self._print(Text(text, style=style or ""))
        else:
            self.write(text + "\n")

    def lines(self, items) -> None:
        """``(text, style)`` pairs, as ``export.table.lines`` gives them."""
        for text, style in items:
            self.line(text, style)

    def error(self, message: str) -> None:
        """``error: message`` on one line (never wrapped), the word red on a terminal."""
        if self.styled:
            from rich.text import Text

            self._print(Text.assemble(("error:", "bold red"), " ", message), soft_wrap=True)
        else:
            self.write(f"error: {message}\n")

    def write(self, text: str) -> None:
        """Text as it is (no style), unless stderr is gone."""
        if self.gone:
            return
        try:
            sys.stderr.write(text)
        except (AttributeError, OSError, ValueError):  # None, broken pipe, closed
            self.gone = True

    def _print(self, renderable, **options) -> None:
        if self.gone:
            return
        if self._console is None:
            self._console = console()
        try:
            self._console.print(renderable, **options)
        except (OSError, ValueError):
            self.gone = True
