"""Replace the block between `<!-- begin NAME -->` and `<!-- end NAME -->` in a markdown file."""

from __future__ import annotations

from pathlib import Path


def replace_block(path: Path, name: str, body: str) -> bool:
    """Returns True if the file changed."""
    text = path.read_text()
    begin, end = f"<!-- begin {name} -->", f"<!-- end {name} -->"
    if begin not in text or end not in text:
        raise ValueError(f"{path}: markers for {name!r} missing")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    new = f"{head}{begin}\n{body.rstrip()}\n{end}{tail}"
    if new != text:
        path.write_text(new)
    return new != text


def read_block(path: Path, name: str) -> str:
    text = path.read_text()
    return text.split(f"<!-- begin {name} -->", 1)[1].split(f"<!-- end {name} -->", 1)[0].strip()
