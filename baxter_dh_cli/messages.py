"""Messages for people on stderr: styled through rich on a terminal, plain lines elsewhere.

In a pipe, a log file or CI, rich would print the same words without styles, only wrapped at
100 columns, and importing ``rich.console`` costs ~20 ms of every run. There each message is
one plain line, whole (a log is read with grep). ``FORCE_COLOR`` asks for styles anyway, as
it does of rich.

Everything goes through ``STREAM``: a stderr that is closed or gone (``2>&-``, a pipe into
``head``) loses the messages, not the conversion; the result is still written and the exit
code still says how it went.

Names in messages come from descriptions, which are hostile input: ``printable`` is the one
escaping for the terminal. Plain lines pass through it whole; the rich consoles made here
escape every text segment they render (their own style codes are not text, so they stay).
"""

from __future__ import annotations

import io
import os
import re
import sys

# Characters a terminal acts on or a reader cannot see: C0/C1 controls, DEL, line and
# paragraph separators, bidirectional overrides and marks.
_OTHERS = r"\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069\u200e\u200f\u061c"
_LINE = re.compile(r"[\x00-\x1f\\" + _OTHERS + "]")
_SEGMENT = re.compile(r"[\x00-\x09\x0b-\x1f" + _OTHERS + "]")  # a segment's "\n" is rich's layout
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t", "\\": "\\\\"}


def _escape(match: re.Match) -> str:
    ch = match.group()
    named = _NAMED.get(ch)
    if named is not None:
        return named
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text: str) -> str:
    """``text`` as one line that a terminal shows and never acts on.

    Controls become ``\\n``, ``\\t``, ``\\x1b``, ``\\u202e``; a backslash becomes ``\\\\``, so the
    escaped line reads back as exactly the text it came from.
    """
    return _LINE.sub(_escape, text)


def _visible(text: str) -> str:
    """A segment of rich output: as ``printable``, but line breaks are rich's own layout, and
    backslashes stay (a segment may be rendered again inside another; this is idempotent)."""
    return _SEGMENT.sub(_escape, text)


def _real_stderr():
    """``sys.stderr``, under any rich ``FileProxy`` a live display put there: a proxy's
    writes come back to our console, whose writes would go to the proxy again, forever."""
    err = sys.stderr
    for _ in range(8):
        inner = getattr(type(err), "rich_proxied_file", None)
        if inner is None:
            break
        err = err.rich_proxied_file
    return err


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
                _real_stderr().write(text)
            except (AttributeError, OSError, ValueError):  # None, broken pipe, closed
                self.gone = True
        return len(text)

    def flush(self) -> None:
        if not self.gone:
            try:
                _real_stderr().flush()
            except (AttributeError, OSError, ValueError):
                self.gone = True

    def isatty(self) -> bool:
        try:
            return not self.gone and _real_stderr().isatty()
        except (AttributeError, OSError, ValueError):
            return False


STREAM = _Stream()


def styled() -> bool:
    """Whether stderr gets rich's styles: a terminal, or ``FORCE_COLOR`` set."""
    return STREAM.isatty() or bool(os.environ.get("FORCE_COLOR"))


# Outside a terminal a line is as long as it is (a log is read with grep, not at 80 columns).
UNWRAPPED = 100_000


def console(file=None):
    """A rich console on stderr (or ``file``): as wide as the terminal, else lines are not wrapped.

    Every text it renders is escaped for the terminal (``printable``), whatever module made it.
    """
    from rich.console import Console

    class _Console(Console):
        # Strings (table cells, titles, printed text) are escaped before they are measured and
        # laid out; every other segment when it is rendered.
        def render_str(self, text, **kwargs):
            return super().render_str(_visible(text), **kwargs)

        def render(self, renderable, options=None):
            from rich.segment import Segment

            for segment in super().render(renderable, options):
                if segment.control or not _SEGMENT.search(segment.text):
                    yield segment
                else:
                    yield Segment(_visible(segment.text), segment.style, segment.control)

    target = STREAM if file is None else file
    try:
        terminal = target.isatty()
    except (AttributeError, OSError, ValueError):
        terminal = False
    return _Console(file=target, highlight=False, width=None if terminal else UNWRAPPED)


class Stderr:
    """Lines to stderr, each styled as a whole (``style`` is a rich style) where styles show."""

    def __init__(self):
        self.styled = styled()
        self._console = None

    @property
    def width(self) -> int | None:
        """The terminal's width where lines are fitted to it (styled, on a terminal), else None."""
        if not self.styled or not STREAM.isatty():
            return None
        return self._rich().width

    def line(self, text: str, style: str | None = None) -> None:
        """One message; on a terminal wrapped at words to its width, elsewhere one whole line."""
        if self.styled:
            from rich.text import Text

            self._rich().print(Text(printable(text), style=style or ""))
        else:
            STREAM.write(printable(text) + "\n")

    def lines(self, items) -> None:
        """``(text, style)`` pairs, as ``export.table.lines`` gives them."""
        for text, style in items:
            self.line(text, style)

    def error(self, message: str) -> None:
        """``error: message`` on one line (never wrapped), the word red on a terminal."""
        if self.styled:
            from rich.text import Text

            self._rich().print(Text.assemble(("error:", "bold red"), " ", printable(message)), soft_wrap=True)
        else:
            STREAM.write(f"error: {printable(message)}\n")

    def _rich(self):
        if self._console is None:
            self._console = console()
        return self._console
