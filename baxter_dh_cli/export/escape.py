"""One escaping function per destination: every name, path or command line that an exporter
writes goes through the one for the place it lands in, and nothing else.

Names come from a description and are hostile input: a quote, a backslash, a line break (also
CR, U+0085, U+2028, U+2029, \\v, \\f, which Python, MATLAB or TeX may read as one), a NUL or a
bidi control must not end a string or a comment, start a statement, a cell or a formula. Each
function is exact where the text must come back (string literals, cells) and a reversible,
visible one-line form where it is only shown (comments, messages). tests/test_escaping.py
proves each by round trip: Python's parser, Octave, the csv and json readers, a Markdown row's
cell count and the inverse of the LaTeX mapping; tests/test_urdf_writer.py the XML ones, through
lxml.
"""

from __future__ import annotations

_SHORT = {"\t": "\\t", "\n": "\\n", "\r": "\\r"}


def _code(c: str) -> str:
    """\\xNN, \\uNNNN or \\UNNNNNNNN for one character (\\t, \\n, \\r for those three)."""
    if c in _SHORT:
        return _SHORT[c]
    n = ord(c)
    if n < 0x100:
        return f"\\x{n:02x}"
    if n < 0x10000:
        return f"\\u{n:04x}"
    return f"\\U{n:08x}"


def one_line(text: str) -> str:
    """Printable text on one line, reversibly: a backslash is doubled, and every character that
    is not printable (controls, line and paragraph separators, format characters such as bidi
    overrides, spaces other than ' ', surrogates, unassigned) is written as \\t, \\n, \\r,
    \\xNN, \\uNNNN or \\UNNNNNNNN. Plain names come out unchanged."""
    return "".join("\\\\" if c == "\\" else c if c.isprintable() else _code(c) for c in str(text))


# --- Python ---------------------------------------------------------------------------------


def python_string(text: str) -> str:
    """A Python string literal that evaluates to ``text`` exactly (repr escapes every
    non-printable character, so the literal is one line of printable text)."""
    return repr(str(text))


def python_comment(text: str) -> str:
    """Text for after ``#``: one line (see one_line)."""
    return one_line(text)


def python_docstring(text: str) -> str:
    """Text inside the scripts' raw (r\"\"\") docstring: one_line, and every double quote as
    \\x22. So no quote can close the docstring, and no backslash can precede a quote (one_line
    doubles every backslash it keeps), nor end the docstring by escaping the closing quotes."""
    return one_line(text).replace('"', "\\x22")


# --- MATLAB / GNU Octave --------------------------------------------------------------------


def matlab_comment(text: str) -> str:
    """Text for after ``%``: one line (see one_line)."""
    return one_line(text)


def matlab_string(text: str) -> str:
    """A MATLAB expression for the char row vector ``text``, exactly, in MATLAB and Octave:
    printable runs as 'quoted' text (quotes doubled); ASCII controls as char(N); any other
    non-printable character as native2unicode(uint8([...]), 'UTF-8'), its UTF-8 bytes (MATLAB
    keeps UTF-16 text, Octave UTF-8: both read that back as the same character). Several parts
    are joined in [...]."""
    parts: list[str] = []
    run = ""
    for c in str(text):
        if c.isprintable():
            run += "''" if c == "'" else c
            continue
        if run:
            parts.append(f"'{run}'")
            run = ""
        n = ord(c)
        if n < 0x80 or 0xD800 <= n < 0xE000:
            parts.append(f"char({n})")
        else:
            data = " ".join(str(b) for b in c.encode("utf-8"))
            parts.append(f"native2unicode(uint8([{data}]), 'UTF-8')")
    if run or not parts:
        parts.append(f"'{run}'")
    return parts[0] if len(parts) == 1 else "[" + ", ".join(parts) + "]"


def matlab_format_text(text: str) -> str:
    """Text inside a single-quoted format string of error() or fprintf(): the one-line form,
    quotes doubled, % and backslash doubled, so the message shows one_line(text)."""
    return one_line(text).replace("'", "''").replace("%", "%%").replace("\\", "\\\\")


# --- XML ------------------------------------------------------------------------------------

_XML_ATTRIBUTE = {
    "&": "&amp;",
    "<": "&lt;",
    ">": "&gt;",
    '"': "&quot;",
    "'": "&apos;",
    # An XML parser turns a literal tab or line break in an attribute into a space (attribute
    # value normalisation); as character references they come back as themselves.
    "\t": "&#9;",
    "\n": "&#10;",
    "\r": "&#13;",
}


def xml_unrepresentable(text: str) -> str | None:
    """The first character of ``text`` that XML 1.0 cannot hold at all (NUL and the other C0
    controls but tab, LF and CR; surrogates; U+FFFE, U+FFFF), or None."""
    for c in str(text):
        n = ord(c)
        if (n < 0x20 and c not in "\t\n\r") or 0xD800 <= n < 0xE000 or n in (0xFFFE, 0xFFFF):
            return c
    return None


def xml_attribute(text: str) -> str:
    """The inside of a double-quoted XML attribute value that an XML parser reads back as
    ``text`` exactly: & < > " ' escaped, tab and line breaks as character references (every
    other character as it is, UTF-8 in the file). ValueError for a character XML cannot hold
    (``xml_unrepresentable``): no escape brings it back."""
    bad = xml_unrepresentable(text)
    if bad is not None:
        raise ValueError(f"character U+{ord(bad):04X} cannot be written in XML")
    return "".join(_XML_ATTRIBUTE.get(c, c) for c in str(text))


def xml_comment(text: str) -> str:
    """Text inside an XML comment: one line (see one_line), with no ``--`` (which XML forbids
    in a comment) and no ``-`` at its end: the second of two hyphens, and a last one, as \\x2d
    (one_line doubles every backslash of the text itself, so this stays reversible)."""
    out = one_line(text)
    while "--" in out:
        out = out.replace("--", "-\\x2d", 1)
    return out[:-1] + "\\x2d" if out.endswith("-") else out


# --- LaTeX ------------------------------------------------------------------------------------

LATEX = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
    '"': r"\textquotedbl{}",
    "'": r"\textquotesingle{}",
    "`": r"\textasciigrave{}",
    " ": "\\ ",
}
# Pairs TeX's fonts turn into one glyph (--, ,,): a {} between them keeps both characters.
_LIGATURE = ("-", ",")


def latex_text(text: str) -> str:
    """Text-mode LaTeX that prints ``text`` literally: every special character as the macro in
    LATEX (a space as a control space, so runs of spaces stay), a {} between two - or two , (no
    ligature), and a character that is not printable as \\textbackslash{}u{XXXX}, its code in
    hex (visible; an unescaped brace never comes from the text itself)."""
    out = []
    chars = str(text)
    for i, c in enumerate(chars):
        if c in LATEX:
            out.append(LATEX[c])
        elif not c.isprintable():
            out.append(f"\\textbackslash{{}}u{{{ord(c):04X}}}")
        else:
            out.append(c)
            if c in _LIGATURE and i + 1 < len(chars) and chars[i + 1] == c:
                out.append("{}")
    return "".join(out)


def latex_comment(text: str) -> str:
    """Text for after ``%``: one line (see one_line); TeX ignores the rest of that line."""
    return one_line(text)


# --- Markdown, CSV ----------------------------------------------------------------------------

# ASCII punctuation that Markdown (CommonMark/GFM) may read as markup; each is written with a
# backslash, which CommonMark defines as "this character, literally".
_MARKDOWN = set("\\`*_[]<>#|~$&")


def markdown_text(text: str) -> str:
    """Markdown inline text (a table cell, a heading) that renders ``text`` literally and can
    neither split a table row nor break its line: markup characters backslash-escaped (| as
    \\|, which GFM tables read as a literal pipe), except an _ between two letters or digits
    (never emphasis in CommonMark); a character that is not printable as the numeric character
    reference &#xHH; (CommonMark reads it back as that character; NUL becomes U+FFFD)."""
    chars = str(text)
    out = []
    for i, c in enumerate(chars):
        if c == "_" and 0 < i < len(chars) - 1 and chars[i - 1].isalnum() and chars[i + 1].isalnum():
            out.append(c)
        elif c in _MARKDOWN:
            out.append("\\" + c)
        elif not c.isprintable():
            out.append(f"&#x{ord(c):X};")
        else:
            out.append(c)
    return "".join(out)


# A cell a spreadsheet would read as a formula starts with one of these (OWASP, CSV injection).
CSV_FORMULA = ("=", "+", "-", "@", "\t", "\r")


def csv_name(text: str) -> str:
    """A name cell for the CSV: a name that a spreadsheet would read as a formula (starting with
    = + - @ tab or CR), or that starts with ' or # (a comment line to baxter-dh's reader) or
    with whitespace or ends with whitespace, gets one ' in front; tables.csv_name undoes it
    (after a leading ' the cell is taken verbatim).
    The csv module quotes what the cell needs (commas, quotes, line breaks)."""
    text = str(text)
    if text and (text.startswith(CSV_FORMULA + ("'", "#")) or text[0].isspace() or text[-1].isspace()):
        return "'" + text
    return text


# --- XML (the JUnit report) -------------------------------------------------------------------


def _xml_char(c: str) -> bool:
    """A character XML 1.0 can hold at all (as itself or as a character reference)."""
    n = ord(c)
    return n in (0x9, 0xA, 0xD) or 0x20 <= n <= 0xD7FF or 0xE000 <= n <= 0xFFFD or 0x10000 <= n <= 0x10FFFF


def _xml(text: str, table: dict[str, str]) -> str:
    return "".join(table.get(c, c) if _xml_char(c) else _code(c) for c in text)


_JUNIT_TEXT = {"&": "&amp;", "<": "&lt;", ">": "&gt;"}
_JUNIT_ATTRIBUTE = {**_JUNIT_TEXT, '"': "&quot;", "'": "&apos;"}


def junit_attribute(text: str) -> str:
    """A quoted attribute value (a test case's name, its failure message): one_line, then
    ``&``, ``<``, ``>`` and both quotes as entities. A JUnit report is shown (in a CI system's
    pages), not read back, so what is not printable (line breaks, NUL, bidi controls, and so
    every character XML 1.0 cannot hold) is shown as one_line writes it; an XML parser reads
    back one_line(text), and plain text as it is."""
    return _xml(one_line(text), _JUNIT_ATTRIBUTE)


def junit_text(text: str) -> str:
    """Element content of several lines (a failure's diff): each line as junit_attribute writes
    it (one_line, entities), the lines joined by line breaks."""
    return "\n".join(_xml(one_line(line), _JUNIT_TEXT) for line in str(text).split("\n"))
