"""docs/scenarios.md's key reference, generated from the schema (fwjsb/scenario.py) so it cannot drift.

    python -m fwjsb.tools.scenario_doc
"""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

from fwjsb import scenario as S
from fwjsb.schema import _type_name
from fwjsb.tools.markdown import replace_block

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"


def _default(f) -> str:
    if f.default is not dataclasses.MISSING:
        return repr(f.default).replace("|", "\\|")
    if f.default_factory is not dataclasses.MISSING:
        return "(section)"
    return "**required**"


def _rows(cls, prefix: str) -> list[str]:
    rows = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        key = f"{prefix}{f.name}"
        tp = hints[f.name]
        if f.name == "type" or key == "path":
            continue
        if dataclasses.is_dataclass(tp):
            rows += _rows(tp, key + ".")
            continue
        meta = f.metadata
        bounds = ", ".join(f"{op} {meta[k]:g}" for k, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))
                           if meta.get(k) is not None)
        rows.append(f"| `{key}` | {_type_name(tp).replace('|', '/')} | {_default(f)} | {bounds} | "
                    f"{meta.get('doc', '')} |")
    return rows


def reference() -> str:
    rows = ["| key | type | default | bounds | meaning |", "|---|---|---|---|---|"]
    rows += _rows(S.Scenario, "")
    for name, cls in S.PATH_TYPES.items():
        rows.append(f"| `path.type: {name}` | | | | **required**: one of the path types |")
        rows += _rows(cls, "path.")
    return "\n".join(rows)


def main() -> None:
    print(("updated " if replace_block(DOC, "keys", reference()) else "unchanged ") + str(DOC))


if __name__ == "__main__":
    main()
