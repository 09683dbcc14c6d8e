"""The documentation says what the code does: README commands, generated tables, help texts."""

from __future__ import annotations

import importlib.util
import re

from paths import REPO


def _load(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_starts_with_the_two_commands_ci_runs():
    readme = (REPO / "README.md").read_text()
    blocks = re.findall(r"```sh\n(.*?)\n```", readme, re.S)
    assert blocks[0].strip() == "pip install . && baxter-dh convert"
    test_command = blocks[1].strip()
    assert test_command.startswith("pip install '.[test]'") and "pytest" in test_command
    assert test_command in (REPO / ".ci" / "run").read_text()


def test_dynamics_table_is_current():
    table = _load(REPO / "docs" / "dynamics_table.py").markdown()
    assert table in (REPO / "docs" / "dynamics.md").read_text()


def test_docs_link_to_existing_pages():
    for page in list((REPO / "docs").glob("*.md")) + [REPO / "README.md"]:
        for target in re.findall(r"\]\(([^)#:]+\.md)\)", page.read_text()):
            assert (page.parent / target).is_file(), f"{page.name} links to missing {target}"


def _matches_example(example, real, where="") -> list[str]:
    """Where the docs' shortened example says something the real document does not: "…" in a
    string is an elided rest, a "…" key stands for more entries, a shorter list is the list's
    beginning; numbers agree to the digits the example writes."""
    import math

    if isinstance(example, dict):
        if not isinstance(real, dict):
            return [f"{where}: not an object"]
        out = []
        for key, value in example.items():
            if key == "…":
                continue
            if key not in real:
                out.append(f"{where}.{key}: not in the document")
            else:
                out += _matches_example(value, real[key], f"{where}.{key}")
        return out
    if isinstance(example, list):
        if not isinstance(real, list) or len(example) > len(real):
            return [f"{where}: not a list this long"]
        return [m for i, v in enumerate(example) for m in _matches_example(v, real[i], f"{where}[{i}]")]
    if isinstance(example, str) and "…" in example:
        return (
            [] if isinstance(real, str) and real.startswith(example.split("…")[0]) else [f"{where}: {real!r}"]
        )
    if isinstance(example, float) and isinstance(real, (int, float)) and not isinstance(real, bool):
        digits = len(re.sub(r"[^0-9]", "", f"{example:g}".split("e")[0]).lstrip("0")) or 1
        return [] if math.isclose(example, real, rel_tol=0.5 * 10 ** (1 - digits)) else [f"{where}: {real!r}"]
    return [] if example == real else [f"{where}: {real!r}, not {example!r}"]


def test_json_format_example_is_the_tools_output():
    import json

    from baxter_dh_cli import api, export

    page = (REPO / "docs" / "json-format.md").read_text()
    example = json.loads(re.search(r"```json\n(.*?)```", page, re.S).group(1))
    real = json.loads(export.render(api.convert(chain="left"), "json"))
    assert _matches_example(example, real) == []


def test_quotes_may_differ_in_float_noise_and_nothing_else():
    """make_docs' one rule for a current quote, both ways: a residual's digits, or digits past
    the twelfth, may move; any other number, any word, any space may not."""
    rule = _load(REPO / "docs" / "make_docs.py").same_but_noise
    octave = "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27035"
    noise = [
        "ans = 1.59801e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27035",  # Octave's residual
        "ans = 1.59872e-11\nmax 5.2e-13 mm, 0 mrad; d = 0.27035",  # the verification's
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27035000000000004",  # 17th digit
    ]
    meaning = [
        "ans = 1.59872e-09\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27035",  # a residual of 1e-9: not noise
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27036",  # a length
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.2703",
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; a = 0.27035",  # a word
        "ans = 1.59872e-11\nmax 4.61e-13 mm,  3.88e-13 mrad; d = 0.27035",  # a space
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = 0.27035 1",  # one number more
        "ans = 1.59872e-11\nmax 4.61e-13 mm, 3.88e-13 mrad; d = -0.27035",
    ]
    assert rule(octave, octave)
    for other in noise:
        assert rule(octave, other) and rule(other, octave), other
    for other in meaning:
        assert not rule(octave, other) and not rule(other, octave), other
