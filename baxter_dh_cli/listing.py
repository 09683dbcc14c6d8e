"""``baxter-dh chains``: the leaf chains, the arms and the named chains of a description.

- leaf chains (``candidates``): root -> leaf, one per distinct sequence of moving joints;
- arms: root -> a link where the tree branches into two or more sub-chains that hold moving
  joints (a hand into its fingers: ``panda_hand``), with moving joints above it;
- named chains: a known robot's presets (Baxter's left, right, head).

Each listed chain also names the links rigidly attached to its last moving link (``also``):
the same joints and DH table with another tool transform (``tool0``, a flange).
"""

from __future__ import annotations

from baxter_dh_cli.messages import (
    printable,  # names from a description are escaped on a terminal, never obeyed
)
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.source import load
from baxter_dh_cli.tables import presets

_moving_below = chain_mod.moving_below
arms = chain_mod.arms  # where an arm ends and its hand's fingers begin (model/chain.py)


def also(tree: chain_mod.Tree, base: str, tip: str) -> list[str]:
    """The links rigidly attached to the last moving link of base -> tip, other than tip:
    each ends a chain with the same joints (another tool transform)."""
    joints = tree.route(base, tip)[1]
    last = next((j for j in reversed(joints) if j.type in chain_mod.MOVING), None)
    if last is None:
        return []
    found, todo = [], [last.child]
    while todo:
        link = todo.pop(0)
        found.append(link)
        todo.extend(j.child for j in tree.children[link] if j.type == "fixed")
    return [link for link in found if link != tip]


def named(tree: chain_mod.Tree) -> list[tuple[str, str, str]]:
    """(name, base, tip) of a known robot's named chains, [] for another robot."""
    key = presets.known_robot(tree.name, tree.links)
    if key is None:
        return []
    return [(name, base, tip) for name, (base, tip) in presets.PRESETS[key].items()]


def chains(path=None, args=None, package_paths=(), *, stdin_text=None, sandbox=None, srdf=None) -> dict:
    """Leaf chains (root -> leaf, moving joints), arms and named chains (a known robot's, and an
    SRDF's chain groups), as plain data."""
    from baxter_dh_cli.source import srdf as srdf_mod

    source, urdf = load.load_and_parse(path, args, package_paths, stdin_text=stdin_text, sandbox=sandbox)
    tree = chain_mod.Tree(urdf)
    if srdf is None and path is None:  # the bundled Baxter has its own SRDF
        srdf = srdf_mod.BUNDLED_BAXTER
    described = srdf_mod.read(srdf) if srdf is not None else None
    known = named(tree)
    extra = [] if described is None else [(n, b, t) for n, (b, t) in described.chains.items()]
    extra = [c for c in extra if c not in known]  # the bundled SRDF's left and right are the presets

    def item(base, tip, joints=None):
        if joints is None:
            joints = [j.name for j in tree.route(base, tip)[1] if j.type in chain_mod.MOVING]
        return {"base": base, "tip": tip, "joints": list(joints), "also": also(tree, base, tip)}

    return {
        "robot": tree.name,
        "source": source.label,
        "root": tree.root,
        "candidates": [item(c.base_link, c.tip_link, c.moving) for c in tree.candidates()],
        "arms": [item(c.base_link, c.tip_link, c.moving) for c in arms(tree)],
        "named": [{"name": name, **item(base, tip)} for name, base, tip in known + extra],
    }


def print_table(found: dict) -> None:
    """The chains as tables on stdout; titles on their own lines, so no line is cut or wrapped
    outside a terminal (messages.console)."""
    import sys

    from rich.table import Table
    from rich.text import Text  # names from the description: never read as rich markup

    from baxter_dh_cli.messages import console as make_console

    console = make_console(sys.stdout)
    sections = (
        ("candidates", f"{found['robot']} ({found['source']}): leaf chains (root -> leaf)", ()),
        ("arms", "arms (root -> where the tree branches into fingers)", ()),
        ("named", "named chains (--chain NAME)", ("name",)),
    )
    if not found["candidates"]:  # no moving joint anywhere: an empty table would say nothing
        console.print(Text(sections[0][1]), soft_wrap=True)
        console.print(Text(f"none: robot '{found['robot']}' has no moving joints, so no chain to convert"))
        return
    for key, title, first in sections:
        if key != "candidates" and not found.get(key):
            continue
        console.print(Text(title), soft_wrap=True)  # its own line: never cut to the table's width
        table = Table()
        for col in (*first, "base", "tip", "n", "moving joints", "also ends at (same joints)"):
            table.add_column(col, overflow="fold")
        for c in found[key]:
            cells = [*(c[k] for k in first), c["base"], c["tip"], str(len(c["joints"]))]
            cells += [" ".join(c["joints"]), " ".join(c["also"])]
            table.add_row(*(Text(printable(cell)) for cell in cells))
        console.print(table)
