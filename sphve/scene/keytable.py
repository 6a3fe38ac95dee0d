"""The key table of docs/scenes.md, written from the schema: each scene key's row (meaning, range, the
source of its default) lives with its field in `schema` (``doc`` metadata), and this module writes the
table from them; tests/unit/test_scene.py fails when the page's table is stale.

    python -m sphve.scene.keytable          # print the table
    python -m sphve.scene.keytable --write  # rewrite it in docs/scenes.md
"""

import argparse
import dataclasses
from pathlib import Path

from . import schema

#: The tables in the page's order: (key prefix, dataclass); "" the scene's own top-level keys.
TABLES = (("", schema.Scene), ("domain.", schema.Domain), ("fluid.", schema.Fluid), ("walls.", schema.Walls),
          ("spheres[i].", schema.Sphere), ("lubrication.", schema.Lubrication),
          ("repulsion.", schema.Repulsion), ("time.", schema.Time), ("output.", schema.Output),
          ("guards.", schema.Guards), ("balance.", schema.Balance), ("shear.", schema.Shear),
          ("suspension.", schema.Suspension), ("writers[i].", schema.Writer))
HEADER = "| key | default | meaning, range, source of the default |\n|---|---|---|"
PAGE = Path(__file__).resolve().parents[2] / "docs" / "scenes.md"


def rows():
    """The table's rows, one per documented field (siblings named in its ``also`` share it)."""
    out = []
    for prefix, cls in TABLES:
        for f in dataclasses.fields(cls):
            md = f.metadata.get("doc")
            if md is None:
                continue
            also = f.metadata.get("also", ())
            sibling = "" if prefix.endswith("[i].") else prefix  # an array entry's siblings go bare
            keys = ", ".join([f"`{prefix}{f.name}`"] + [f"`{sibling}{a}`" for a in also])
            meaning = f" {md} " if md else " "
            out.append(f"| {keys} | {f.metadata['default_doc']} |{meaning}|")
    return out


def table():
    """The whole table, header included."""
    return HEADER + "\n" + "\n".join(rows())


def page_table(text):
    """(start, end) offsets of the key table in the page's text."""
    start = text.index(HEADER.split("\n")[0])
    end = start
    for line in text[start:].split("\n"):
        if not line.startswith("|"):
            break
        end += len(line) + 1
    return start, end - 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", action="store_true", help=f"rewrite the table in {PAGE}")
    args = ap.parse_args()
    if not args.write:
        print(table())
        return
    text = PAGE.read_text()
    a, b = page_table(text)
    PAGE.write_text(text[:a] + table() + text[b:])


if __name__ == "__main__":
    main()
