"""``--report FILE --report-format junit``: the batch as JUnit XML, which GitLab, GitHub and
Jenkins show natively.

One test case per file and chain: ``classname`` the input file, ``name`` the chain (its name, or
its tip link). A chain that converted (and, with ``--check``, is unchanged) passes; one that
differs, failed or failed its verification is a ``<failure>`` whose message is the error (under
``--check``: which output differs) and whose text adds the diff lines; a skipped one is
``<skipped>`` with the reason. Every name and message goes through export/escape.py's
junit_attribute or junit_text (shown on one line, what is not printable escaped visibly, as on a
terminal): names come from descriptions, and are hostile input.
"""

from __future__ import annotations

from baxter_dh_cli.export.escape import junit_attribute, junit_text

_PASSED = ("ok", "unchanged")


def _case_name(record) -> str:
    return record.chain or record.tip_link or "(no chain)"


def render(records, check: bool = False) -> str:
    """The JUnit XML document for a batch's records."""
    failures = sum(r.status not in _PASSED and r.status != "skipped" for r in records)
    skipped = sum(r.status == "skipped" for r in records)
    total = sum({r.file: r.timings.get("total", 0.0) for r in records}.values())  # per file, once
    suite = "baxter-dh convert" + (" --check" if check else "")
    counts = f'tests="{len(records)}" failures="{failures}" errors="0" skipped="{skipped}" time="{total:.3f}"'
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<testsuites name="baxter-dh" {counts}>',
        f'  <testsuite name="{junit_attribute(suite)}" {counts}>',
    ]
    for r in records:
        head = (
            f'    <testcase classname="{junit_attribute(r.file)}" name="{junit_attribute(_case_name(r))}" '
            f'time="{r.timings.get("total", 0.0):.3f}"'
        )
        if r.status in _PASSED:
            lines.append(head + "/>")
            continue
        message = r.error or r.status
        lines.append(head + ">")
        if r.status == "skipped":
            lines.append(f'      <skipped message="{junit_attribute(message)}"/>')
        else:
            body = "\n".join([message, *getattr(r, "details", [])])
            lines.append(
                f'      <failure type="{junit_attribute(r.status)}" message="{junit_attribute(message)}">'
                f"{junit_text(body)}</failure>"
            )
        lines.append("    </testcase>")
    lines += ["  </testsuite>", "</testsuites>"]
    return "\n".join(lines) + "\n"
