"""`fwjsb report`: PNG figures of the paper's plots for a flight."""

from __future__ import annotations

from pathlib import Path

from fwjsb.cli.stop import EXIT_OK
from fwjsb.core.errors import InputError


def cmd_report(args) -> int:
    from fwjsb.outputs.figures import write_report

    if args.out is not None and not args.out.strip():
        raise InputError("--out", "is empty")
    for f in write_report(Path(args.run), Path(args.compare) if args.compare else None,
                          Path(args.out) if args.out else None):
        print(f"wrote {f}")
    return EXIT_OK
