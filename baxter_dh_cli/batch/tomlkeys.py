"""The line of each key in a TOML document, for error messages (tomllib gives values, not lines).

The document has already been parsed by tomllib, so it is valid TOML: this scanner only follows
its structure (table headers, arrays of tables, dotted and quoted keys, strings of all four
kinds, multi-line arrays and inline tables, comments) to record where each key is written.
A key path is a tuple of keys, with the element's index after an array of tables or an array
(``("robot", 1, "tip")``: the ``tip`` of the second ``[[robot]]``).
"""

from __future__ import annotations

_BARE = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")
_ESCAPES = {"b": "\b", "t": "\t", "n": "\n", "f": "\f", "r": "\r", '"': '"', "\\": "\\"}


class _Scanner:
    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0
        self.lines: dict[tuple, int] = {}
        self.array_tables: dict[tuple, int] = {}  # [[header]] path as written -> index of its last element

    def line(self, pos: int | None = None) -> int:
        return self.text.count("\n", 0, self.pos if pos is None else pos) + 1

    def peek(self, k: int = 1) -> str:
        return self.text[self.pos : self.pos + k]

    def skip_blank(self, newlines: bool) -> None:
        """Spaces and tabs (and comments and line breaks where ``newlines``)."""
        while self.pos < len(self.text):
            c = self.text[self.pos]
            if c in " \t\r" or (newlines and c == "\n"):
                self.pos += 1
            elif c == "#":
                end = self.text.find("\n", self.pos)
                self.pos = len(self.text) if end < 0 else end
            else:
                return

    def string(self) -> str:
        """A string of any of the four kinds at pos; its value as far as keys need it."""
        quote = self.text[self.pos]
        if self.peek(3) == quote * 3:
            end = self.pos + 3
            while self.text[end : end + 3] != quote * 3:
                end += 2 if quote == '"' and self.text[end] == "\\" else 1  # \" does not end it
            while self.text[end + 3 : end + 4] == quote:  # up to two quotes may end the content
                end += 1
            value = self.text[self.pos + 3 : end]
            self.pos = end + 3
            return value
        self.pos += 1
        out = []
        while self.pos < len(self.text) and self.text[self.pos] != quote:
            c = self.text[self.pos]
            if quote == '"' and c == "\\":
                nxt = self.text[self.pos + 1]
                if nxt in "uU":
                    width = 4 if nxt == "u" else 8
                    out.append(chr(int(self.text[self.pos + 2 : self.pos + 2 + width], 16)))
                    self.pos += 2 + width
                    continue
                out.append(_ESCAPES.get(nxt, nxt))
                self.pos += 2
                continue
            out.append(c)
            self.pos += 1
        self.pos += 1
        return "".join(out)

    def key(self) -> tuple[str, ...]:
        """A dotted key at pos (bare and quoted parts)."""
        parts = []
        while True:
            self.skip_blank(newlines=False)
            if self.peek() in ('"', "'"):
                parts.append(self.string())
            else:
                start = self.pos
                while self.pos < len(self.text) and self.text[self.pos] in _BARE:
                    self.pos += 1
                parts.append(self.text[start : self.pos])
            self.skip_blank(newlines=False)
            if self.peek() != ".":
                return tuple(parts)
            self.pos += 1

    def value(self, path: tuple) -> None:
        """Skip a value at pos, recording the keys of inline tables (and arrays' elements) in it."""
        c = self.peek()
        if c in ('"', "'"):
            self.string()
        elif c == "[":
            self.pos += 1
            index = 0
            while True:
                self.skip_blank(newlines=True)
                if self.peek() == "]":
                    self.pos += 1
                    return
                if self.peek() == ",":
                    self.pos += 1
                    index += 1
                    continue
                self.lines.setdefault(path + (index,), self.line())
                self.value(path + (index,))
        elif c == "{":
            self.pos += 1
            while True:
                self.skip_blank(newlines=True)
                if self.peek() == "}":
                    self.pos += 1
                    return
                if self.peek() == ",":
                    self.pos += 1
                    continue
                self.pair(path)
        else:  # a number, date, boolean: up to a delimiter
            while self.pos < len(self.text) and self.text[self.pos] not in ",]}#\n":
                self.pos += 1

    def pair(self, table: tuple) -> None:
        at = self.line()
        key = self.key()
        for k in range(1, len(key) + 1):
            self.lines.setdefault(table + key[:k], at)
        self.skip_blank(newlines=False)
        self.pos += 1  # "="
        self.skip_blank(newlines=False)
        self.value(table + key)

    def header(self) -> tuple:
        """A [table] or [[array of tables]] header at pos: the table's key path."""
        array = self.peek(2) == "[["
        self.pos += 2 if array else 1
        at = self.line()
        raw = self.key()
        self.pos += 2 if array else 1
        if array:
            self.array_tables[raw] = self.array_tables.get(raw, -1) + 1
        path: tuple = ()
        for k in range(1, len(raw) + 1):
            path += (raw[k - 1],)
            if raw[:k] in self.array_tables:  # an element of an array of tables: its index
                path += (self.array_tables[raw[:k]],)
            self.lines.setdefault(path, at)
        return path

    def scan(self) -> dict[tuple, int]:
        table: tuple = ()
        while True:
            self.skip_blank(newlines=True)
            if self.pos >= len(self.text):
                return self.lines
            if self.peek() == "[":
                table = self.header()
            else:
                self.pair(table)


def key_lines(text: str) -> dict[tuple, int]:
    """Key path -> the line (from 1) it is written on, for a valid TOML document ``text``."""
    return _Scanner(text).scan()


def line_of(lines: dict[tuple, int], path: tuple) -> int | None:
    """The line of ``path``, or of its nearest ancestor that is written (a key inside a value)."""
    while path:
        if path in lines:
            return lines[path]
        path = path[:-1]
    return None
