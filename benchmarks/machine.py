"""What the benchmarks print beside their figures: this shared machine's load while they ran."""

from __future__ import annotations

import os


class Load:
    """The 1-minute load average, sampled whenever asked (sample()), shown as its range."""

    def __init__(self):
        self.samples = [os.getloadavg()[0]]

    def sample(self) -> None:
        self.samples.append(os.getloadavg()[0])

    def __str__(self) -> str:
        lo, hi = min(self.samples), max(self.samples)
        span = f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f}-{hi:.1f}"
        return f"load {span} on {os.cpu_count()} cores"


def write_readme_block(name: str, text: str) -> None:
    """Replace README.md's <!-- begin NAME --> block with `text` (a code block), and say whether it changed."""
    from pathlib import Path

    from fwjsb.outputs.markdown import replace_block

    readme = Path(__file__).resolve().parents[1] / "README.md"
    print(("updated " if replace_block(readme, name, "```\n" + text + "\n```") else "unchanged ") + str(readme))
