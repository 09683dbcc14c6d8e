"""Hostile names in every export, read back by the reader of each format (issue 12, items 1, 12).

A name from a description is hostile input wherever it lands. Each format is written with
names that try to close a string or a comment, start a statement, a table cell or a formula,
then parsed the way its consumer parses it: Python's ``ast`` and an import in a subprocess, GNU
Octave for the ``.m`` files, the csv and json readers (and the tool's own CSV reader), a
Markdown row's cell count, and an inverse of the documented LaTeX mapping written here.
Derandomized so CI is reproducible; run with ``--hypothesis-seed=random`` to explore. The
name must come back unchanged, and nothing else may run (a sentinel file stays absent).

The decoders below are written from the rules in docs/usage.md and export/escape.py's
docstrings, not by calling the encoders.
"""

from __future__ import annotations

import ast
import csv
import dataclasses
import io
import json
import re
import subprocess
import sys
from xml.sax.saxutils import escape as xml_escape

import octave
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baxter_dh_cli import api, export
from baxter_dh_cli.export import escape, to_csv
from baxter_dh_cli.tables import read as tables

SENTINEL = "pwned"
FIVE_QUOTES = 'J"""""+(__import__("os").system("touch pwned") or "")+"""""'
# Names that each try one way out of a string, comment, cell or command.
HOSTILE = [
    FIVE_QUOTES,
    '"""',
    "'''",
    '\\"""',
    "ends with a backslash\\",
    "it's",
    "'); system('touch pwned'); x = ('",
    "\n%}\nsystem('touch pwned')\n%{",
    "a\nimport os; os.system('touch pwned')\n#",
    "x\rsystem('touch pwned')",
    "line\u2028sep",
    "next\x85line",
    "v\x0bf\x0c",
    "nul\x00byte",
    "bidi\u202eevil",
    "%",
    "%%d%s",
    "]]",
    "| a | b |",
    '=HYPERLINK("x")',
    "+1",
    "-1",
    "@SUM(A1)",
    "\tTAB",
    " lead and trail ",
    "\\input{/etc/passwd}",
    "\\",
    "{unbalanced",
    "}",
    "$x^2$ & #1 ~_",
    "`code` *em* _u_ [l](u) <b> &amp;",
    "--- ,, << >> ``",
    "é中😀",
    "#",
    "%{",
    "[1,   2]",
    "[\n1, 2\n]",
]

# Characters the tests lean on, mixed into arbitrary Unicode text.
FRAGMENTS = [
    '"',
    "'",
    '"""',
    "\\",
    "\n",
    "\r",
    "\x00",
    "%",
    "]]",
    "|",
    "=",
    "\\input",
    "\u2028",
    "\x85",
    "#",
    "{",
    "}",
]
names = (
    st.lists(st.one_of(st.sampled_from(FRAGMENTS), st.text(max_size=4)), min_size=1, max_size=5)
    .map("".join)
    .filter(bool)
)


def _attr(text: str) -> str:
    """A name as an XML attribute value (line breaks and tabs as character references: a parser
    turns the literal characters into spaces)."""
    return xml_escape(text, {'"': "&quot;", "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"})


def chain_xml(robot: str, joints: tuple[str, str, str]) -> str:
    """Three joints (revolute, prismatic, revolute) with masses, under the given names."""
    inertial = (
        '<inertial><mass value="1.5"/><origin xyz="0.01 0.02 0.03"/>'
        '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>'
    )
    links = "".join(f'<link name="l{k}">{inertial if k else ""}</link>' for k in range(4))
    body = [
        (joints[0], "revolute", "0 0 0.1", "0 0 0"),
        (joints[1], "prismatic", "0.2 0 0.1", "1.0 0 0"),
        (joints[2], "revolute", "0 0.1 0.3", "0 0.5 0"),
    ]
    parts = [f'<?xml version="1.0"?>\n<robot name="{_attr(robot)}">', links]
    for k, (name, kind, xyz, rpy) in enumerate(body):
        parts.append(
            f'<joint name="{_attr(name)}" type="{kind}"><parent link="l{k}"/><child link="l{k + 1}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    parts.append("</robot>\n")
    return "\n".join(parts)


@pytest.fixture(scope="module")
def plain():
    return api.convert("-", stdin_text=chain_xml("bot", ("j1", "j2", "j3")), samples=5)


def renamed(conv, robot: str, joints, base: str = "base", tip: str = "tip", label: str = "in.urdf"):
    """The conversion with every name set here (any Unicode, NUL too: no XML on the way)."""
    rows = tuple(dataclasses.replace(r, joint=j) for r, j in zip(conv.model.rows, joints, strict=True))
    model = dataclasses.replace(
        conv.model, robot=robot, base_link=base, tip_link=tip, rows=rows, variables=tuple(joints)
    )
    return dataclasses.replace(conv, model=model, source=dataclasses.replace(conv.source, label=label))


# --- decoders, from the documented rules ----------------------------------------------------------


def undo_one_line(text: str) -> str:
    """Inverse of the one-line form: \\\\, \\t, \\n, \\r, \\xNN, \\uNNNN, \\UNNNNNNNN."""
    out, i = [], 0
    while i < len(text):
        c = text[i]
        if c != "\\":
            assert c.isprintable(), f"unescaped {c!r} in {text!r}"
            out.append(c)
            i += 1
            continue
        k = text[i + 1]
        if k in "\\tnr":
            out.append({"\\": "\\", "t": "\t", "n": "\n", "r": "\r"}[k])
            i += 2
            continue
        width = {"x": 2, "u": 4, "U": 8}[k]
        out.append(chr(int(text[i + 2 : i + 2 + width], 16)))
        i += 2 + width
    return "".join(out)


_LATEX_MACROS = {
    r"\textbackslash{}": "\\",
    r"\textasciitilde{}": "~",
    r"\textasciicircum{}": "^",
    r"\textless{}": "<",
    r"\textgreater{}": ">",
    r"\textbar{}": "|",
    r"\textquotedbl{}": '"',
    r"\textquotesingle{}": "'",
    r"\textasciigrave{}": "`",
    r"\&": "&",
    r"\%": "%",
    r"\$": "$",
    r"\#": "#",
    r"\_": "_",
    r"\{": "{",
    r"\}": "}",
    "\\ ": " ",
}
_LATEX_TOKEN = re.compile(
    r"\\textbackslash\{\}u\{([0-9A-F]{4,6})\}|"
    + "|".join(re.escape(m) for m in sorted(_LATEX_MACROS, key=len, reverse=True))
    + r"|\{\}|(.)",
    re.S,
)


def undo_latex(text: str) -> str:
    """Inverse of the LaTeX text mapping; fails on anything TeX would read as markup."""
    out = []
    for m in _LATEX_TOKEN.finditer(text):
        if m.group(1):
            out.append(chr(int(m.group(1), 16)))
        elif m.group(2) is not None:
            c = m.group(2)
            assert c not in "\\{}%&$#^_~ " and c.isprintable(), f"raw {c!r} in {text!r}"
            out.append(c)
        elif m.group(0) != "{}":
            out.append(_LATEX_MACROS[m.group(0)])
    decoded = "".join(out)
    assert "--" not in text and ",," not in text, text  # no ligature can form
    return decoded


def markdown_cells(line: str) -> list[str]:
    """A GFM table row split at its unescaped pipes (the outer two give empty ends)."""
    cells, cell, i = [], "", 0
    while i < len(line):
        if line[i] == "\\" and i + 1 < len(line):
            cell += line[i : i + 2]
            i += 2
            continue
        if line[i] == "|":
            cells.append(cell)
            cell = ""
        else:
            cell += line[i]
        i += 1
    cells.append(cell)
    return cells


def undo_markdown(text: str) -> str:
    """CommonMark's reading of backslash escapes and &#xHH; references; fails on raw markup."""
    out, i = [], 0
    while i < len(text):
        c = text[i]
        if c == "\\":
            assert text[i + 1] in "\\`*_[]<>#|~$&", text
            out.append(text[i + 1])
            i += 2
        elif c == "&":
            m = re.match(r"&#x([0-9A-F]+);", text[i:])
            assert m, f"raw & in {text!r}"
            out.append(chr(int(m.group(1), 16)))
            i += len(m.group(0))
        else:
            assert c not in "|`*[]<#~$" and c.isprintable(), f"raw {c!r} in {text!r}"
            out.append(c)
            i += 1
    return "".join(out)


def one_line_file(text: str) -> None:
    """Only \\n breaks lines: no CR, U+0085, U+2028/9, \\v, \\f or NUL anywhere in the file."""
    assert text.splitlines() == text.split("\n")[:-1], "a line break other than \\n"
    assert "\x00" not in text


def header_value(text: str, prefix: str, key: str) -> str:
    """The provenance value of ``key`` on the line ``prefix + key + ': '``."""
    found = [line for line in text.split("\n") if line.startswith(f"{prefix}{key}: ")]
    assert len(found) == 1, (key, found)
    return found[0][len(prefix) + len(key) + 2 :]


# --- one conversion, every format ---------------------------------------------------------------


def statements(tree) -> list[str]:
    return [type(node).__name__ for node in tree.body]


def check_every_format(conv, plain_conv, command: str) -> None:
    """Write every format with ``conv``'s names and read each back."""
    model = conv.model
    joints = [r.joint for r in model.rows]
    texts = {fmt: export.render(conv, fmt, command=command) for fmt in export.FORMATS}

    # JSON: the names, exactly.
    doc = json.loads(texts["json"])
    assert [j["name"] for j in doc["joints"]] == joints
    assert (doc["robot"], doc["base_link"], doc["tip_link"]) == (model.robot, model.base_link, model.tip_link)
    assert doc["source"]["path"] == conv.source.label and doc["variables"] == joints

    # CSV: the csv module reads every name (a formula-like one behind one '), and so does the tool.
    rows = list(csv.reader(io.StringIO(texts["csv"], newline="")))
    for name, row in zip(joints, rows[1:], strict=True):
        cell = row[0]
        assert not cell.startswith(escape.CSV_FORMULA), cell
        risky = (
            name.startswith(("=", "+", "-", "@", "\t", "\r", "'", "#"))
            or name[0].isspace()
            or name[-1].isspace()
        )
        assert cell == ("'" + name if risky else name)
    assert [r.joint for r in tables.from_csv(texts["csv"]).rows] == joints

    # Markdown: seven cells per row, the names back; the heading is one line.
    md = texts["markdown"].split("\n")
    table = [line for line in md if line.startswith("| ") and not line.startswith("| i |")]
    assert len(table) == len(joints)
    for name, line in zip(joints, table, strict=True):
        cells = markdown_cells(line)
        assert len(cells) == 9 and cells[0] == "" and cells[-1] == "", line
        assert undo_markdown(cells[2][1:-1]) == name
    heading = f"{model.robot}: {model.base_link} -> {model.tip_link} (standard DH)"
    assert md[0].startswith("# ") and undo_markdown(md[0][2:]) == heading
    assert len(md) == len(export.render(plain_conv, "markdown").split("\n"))

    # LaTeX: the joint cells print the names literally; the provenance comments are one line each.
    tex = texts["latex"]
    body = [line for line in tex.split("\n") if re.match(r"\d+ & ", line)]
    for name, line in zip(joints, body, strict=True):
        assert line.endswith(r" \\")
        cells = re.split(r"(?<!\\) & ", line[: -len(r" \\")])
        assert len(cells) == 7, line
        assert undo_latex(cells[1]) == name

    # Python: parses to the same statements as with plain names; the literals hold the names.
    py = texts["rtb-python"]
    tree = ast.parse(py)
    assert statements(tree) == statements(ast.parse(export.render(plain_conv, "rtb-python")))
    values = {
        node.targets[0].id: node.value
        for node in tree.body
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name)
    }
    assert ast.literal_eval(values["joint_names"]) == joints
    docstring = ast.get_docstring(tree, clean=False)
    assert undo_one_line(header_value(docstring, "", "robot")) == model.robot
    assert undo_one_line(header_value(docstring, "", "source")) == conv.source.label
    assert undo_one_line(header_value(docstring, "", "command")) == command

    # Every code and text format: only \n breaks lines; comments carry the names back.
    for fmt in ("rtb-python", "rtb-matlab", "rst-matlab", "matlab", "latex", "markdown", "table"):
        one_line_file(texts[fmt])
        if fmt != "rtb-python":  # (its variable names, and so its line wrapping, follow the names)
            lines = texts[fmt].split("\n")
            assert len(lines) == len(export.render(plain_conv, fmt, command=command).split("\n")), fmt
    for fmt, prefix in (("rtb-matlab", "% "), ("rst-matlab", "% "), ("matlab", "%   "), ("latex", "% ")):
        assert undo_one_line(header_value(texts[fmt], prefix, "robot")) == model.robot
        assert undo_one_line(header_value(texts[fmt], prefix, "command")) == command
        assert undo_one_line(header_value(texts[fmt], prefix, "source")) == conv.source.label


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_name_in_every_format(plain, name):
    conv = renamed(plain, name, (name, name + "2", "3" + name), base=name + "b", tip=name + "t", label=name)
    check_every_format(conv, plain, command=f"baxter-dh convert {name}")


@settings(
    derandomize=True,
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(robot=names, joints=st.lists(names, min_size=3, max_size=3, unique=True), base=names, label=names)
def test_any_unicode_name_comes_back_from_every_format(plain, robot, joints, base, label):
    conv = renamed(plain, robot, tuple(joints), base=base, tip=joints[0], label=label)
    check_every_format(conv, plain, command="baxter-dh convert " + label)


@pytest.mark.parametrize("name", [n for n in HOSTILE if not re.search(r"[\x00-\x1f\x7f-\x9f]", n)])
def test_hostile_names_through_the_urdf(name):
    """The same names from a real description, through the XML parser and the loader."""
    conv = api.convert("-", stdin_text=chain_xml(name, (name, name + "2", "3" + name)), samples=5)
    assert [r.joint for r in conv.model.rows] == [name, name + "2", "3" + name]
    plain_conv = api.convert("-", stdin_text=chain_xml("bot", ("j1", "j2", "j3")), samples=5)
    check_every_format(conv, plain_conv, command="baxter-dh convert -")


# --- the escaping functions alone, over all of Unicode ------------------------------------------

any_text = st.text(st.characters(codec=None, exclude_categories=()), max_size=20)


@settings(derandomize=True, max_examples=300)
@given(any_text)
def test_one_line_is_printable_and_reversible(text):
    line = escape.one_line(text)
    assert line.isprintable()
    assert undo_one_line(line) == text


@settings(derandomize=True, max_examples=300)
@given(any_text)
def test_python_string_and_docstring(text):
    assert ast.literal_eval(escape.python_string(text)) == text
    source = 'r"""x ' + escape.python_docstring(text) + '"""\n'
    tree = ast.parse(source)
    assert len(tree.body) == 1
    assert undo_one_line(tree.body[0].value.value[2:]) == text


@settings(derandomize=True, max_examples=300)
@given(any_text)
def test_latex_text_inverse(text):
    assert undo_latex(escape.latex_text(text)) == text


@settings(derandomize=True, max_examples=300)
@given(any_text)
def test_markdown_text_is_one_cell(text):
    cell = escape.markdown_text(text)
    assert len(markdown_cells(f"| {cell} |")) == 3
    assert undo_markdown(cell) == text


@settings(derandomize=True, max_examples=300)
@given(any_text.filter(bool))
def test_csv_name_round_trip(text):
    record = to_csv._record([escape.csv_name(text), "x"])
    ((cell, _),) = csv.reader(io.StringIO(record, newline=""))
    assert not cell.startswith(escape.CSV_FORMULA)
    assert tables.csv_name(cell) == text


# --- the five quotes: imported in a subprocess, nothing runs -----------------------------------


def import_scripts(folder, modules: dict[str, str]) -> list:
    """Write each script as a module in ``folder`` and import them all in one Python process;
    (name, joint_names) of each, as the imported modules hold them."""
    for module, text in modules.items():
        (folder / f"{module}.py").write_text(text, encoding="utf-8")
    runner = (
        "import importlib, json, sys\n"
        "sys.path.insert(0, '.')\n"
        f"out = [[m.name, m.joint_names] for m in map(importlib.import_module, {list(modules)!r})]\n"
        "print(json.dumps(out))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", runner], cwd=folder, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr
    assert not (folder / SENTINEL).exists(), "a name ran a command"
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_five_quote_joint_name_runs_nothing_on_import(tmp_path):
    """Issue 12 item 1, exactly: the docstring used to end at the fifth quote."""
    conv = api.convert("-", stdin_text=chain_xml("bot", (FIVE_QUOTES, "j2", "j3")), samples=5)
    text = export.render(conv, "rtb-python")
    assert (tmp_path / SENTINEL).exists() is False
    ((_, joint_names),) = import_scripts(tmp_path, {"five": text})
    assert joint_names == [FIVE_QUOTES, "j2", "j3"]


@settings(
    derandomize=True,
    max_examples=3,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(batch=st.lists(names, min_size=4, max_size=4, unique=True))
def test_imported_scripts_hold_the_names(plain, tmp_path_factory, batch):
    folder = tmp_path_factory.mktemp("import")
    batch = batch + HOSTILE[:8]
    convs = [renamed(plain, n, (n, n + "2", "3" + n), label=n) for n in batch]
    modules = {
        f"m{k}": export.render(c, "rtb-python", command=n)
        for k, (n, c) in enumerate(zip(batch, convs, strict=True))
    }
    for (name, joint_names), conv in zip(import_scripts(folder, modules), convs, strict=True):
        assert joint_names == [r.joint for r in conv.model.rows]
        assert name.isidentifier()


# --- MATLAB in GNU Octave -----------------------------------------------------------------------

needs_octave = octave.needs  # a skip without Octave, a failure where CI requires it


def hex_line(expression: str) -> str:
    """Octave code printing the bytes of a char expression as one hex line (Octave's char is UTF-8)."""
    return f"fprintf('HEX:%s\\n', sprintf('%02x', double({expression})));"


def octave_check(folder, batch) -> None:
    """Every name of ``batch`` through the three .m formats and matlab_string, in one Octave run.

    The function file runs whole (self-check, and an error message that names the joints). The
    toolbox scripts need toolboxes that are not here: Octave parses a whole script file before
    it runs any of it, so a name that broke a line anywhere is a parse error, and the script then
    stops at its first toolbox call, with nothing before it run; their later comment lines are
    checked by one_line_file, their one string with a name (the SerialLink comment) here."""
    import octave

    conv0 = api.convert("-", stdin_text=chain_xml("bot", ("j1", "j2", "j3")), samples=5)
    code, expected = ["more off;"], []
    for k, name in enumerate(batch):
        joints = (name, name + "2", "3" + name)
        conv = renamed(conv0, name, joints, base=name + "b", tip=name + "t", label=name)
        (folder / f"f{k}.m").write_text(
            export.render(conv, "matlab", command=name, name=f"f{k}"), encoding="utf-8"
        )
        rtb = export.render(conv, "rtb-matlab", command=name)
        (folder / f"r{k}.m").write_text(rtb, encoding="utf-8")
        (folder / f"s{k}.m").write_text(export.render(conv, "rst-matlab", command=name), encoding="utf-8")
        # the function runs its self-check, and its error message names the joints (one-line form)
        code += [
            f"f{k}();",
            f"try, f{k}(1); catch err, {hex_line('err.message')} end",
        ]
        expected.append(("message", k, joints))
        # the toolbox scripts parse, and stop at the first toolbox call: nothing before it ran
        code += [f"try, r{k}; catch err, {hex_line('err.message')} end"]
        expected.append(("undefined", "Link"))
        code += [f"try, s{k}; catch err, {hex_line('err.message')} end"]
        expected.append(("undefined", "rigidBodyTree"))
        # the SerialLink comment, and matlab_string itself
        (comment,) = re.findall(r"^    'comment', (.*), \.\.\.$", rtb, re.M)
        code.append(hex_line(comment))
        expected.append(("exact", f"{name}: {name}b -> {name}t, standard DH, written by baxter-dh"))
        code.append(hex_line(escape.matlab_string(name)))
        expected.append(("exact", name))
    code.append("disp('done');")
    run = octave.run_script("\n".join(code), folder, timeout=600)
    assert run.returncode == 0, run.stderr
    out = run.stdout.split("\n")
    assert "done" in out, run.stdout
    got = iter(bytes.fromhex(line[4:]).decode("utf-8") for line in out if line.startswith("HEX:"))
    for item in expected:
        value = next(got)
        if item[0] == "exact":
            assert value == item[1]
        elif item[0] == "undefined":
            assert f"'{item[1]}' undefined" in value, value
        else:
            _, k, joints = item
            head, tail = f"f{k}: q must be a real vector of 3 joint values (", "), got 1 values"
            assert value.startswith(head) and value.endswith(tail), value
            assert undo_one_line(value[len(head) : -len(tail)]) == ", ".join(joints)
    assert not (folder / SENTINEL).exists(), "a name ran a command"


@needs_octave
def test_octave_reads_hostile_names_back(tmp_path):
    octave_check(tmp_path, HOSTILE)


@needs_octave
@settings(derandomize=True, max_examples=2, deadline=None)
@given(batch=st.lists(names, min_size=8, max_size=8, unique=True))
def test_octave_reads_any_unicode_name_back(tmp_path_factory, batch):
    octave_check(tmp_path_factory.mktemp("octave"), batch)


@pytest.mark.parametrize("name", HOSTILE)
def test_hostile_mimic_master_name(plain, name):
    """A mimic row names its master in CSV, JSON, Markdown, LaTeX and the MATLAB function."""
    from baxter_dh_cli.model.chain import Mimic

    conv = renamed(plain, "bot", (name, "j2", "3" + name))
    rows = list(conv.model.rows)
    rows[2] = dataclasses.replace(rows[2], mimic=Mimic(name, 2.0, 0.1))
    conv = dataclasses.replace(
        conv, model=dataclasses.replace(conv.model, rows=tuple(rows), variables=(name, "j2"))
    )
    texts = {fmt: export.render(conv, fmt) for fmt in ("csv", "json", "markdown", "latex", "matlab")}
    model = tables.from_csv(texts["csv"])
    assert [r.joint for r in model.rows] == [name, "j2", "3" + name]
    assert model.rows[2].mimic == Mimic(name, 2.0, 0.1)
    assert json.loads(texts["json"])["joints"][2]["mimic"]["joint"] == name
    line = [x for x in texts["markdown"].split("\n") if x.startswith("| 3 |")][0]
    cells = markdown_cells(line)
    assert len(cells) == 9
    assert undo_markdown(cells[2][1:-1]) == f"3{name} (mimic {name})"
    row = [x for x in texts["latex"].split("\n") if x.startswith("3 & ")][0]
    cell = re.split(r"(?<!\\) & ", row[: -len(r" \\")])[1]
    head, master = cell.split(" (mimic ")
    assert undo_latex(head) == "3" + name and undo_latex(master[:-1]) == name
    one_line_file(texts["matlab"])
    line = [x for x in texts["matlab"].split("\n") if x.startswith("qj(3) = ")][0]  # rows(), not rates
    assert line.startswith("qj(3) = 2.0 * qj(1) + 0.1;  % ")
    assert undo_one_line(line[len("qj(3) = 2.0 * qj(1) + 0.1;  % ") :]) == f"3{name}: mimics '{name}'"
