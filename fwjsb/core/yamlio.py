"""Hardened YAML: the one place where scenario text (files, `--set` values, sweep files) becomes Python data.

A scenario needs mappings, lists, strings, numbers, booleans and null; nothing else is constructed. Before a
single value is built, the event stream is checked for what a scenario never needs and what an attacker or a
typo uses: more than one document, explicit tags outside the core schema, aliases beyond a handful (alias bombs),
nesting deeper than MAX_DEPTH (PyYAML's composer recurses), too many nodes. Values are then constructed by an
iterative walk that refuses duplicate keys (naming both lines), non-string keys, merge keys, integers too large
for a float, and any scalar whose construction fails (`!!float abc`, `!!int 0x`). Every refusal is an
`InputError` whose `where` is `line N` (1-based), so the caller prefixes the file name.

YAML 1.1 quirks are narrowed toward YAML 1.2: `1e3` is a number (PyYAML wants `1.0e+3`), dates and times stay
strings (no timestamps: a scenario has none, and an impossible date must not raise), sexagesimal `1:30` is a
string. The dumper uses the same resolver, so a string that would load as something else is quoted and a
run's scenario.yaml always loads back to the same scenario.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.emitter import Emitter
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.representer import SafeRepresenter
from yaml.resolver import Resolver
from yaml.scanner import Scanner
from yaml.serializer import Serializer

from fwjsb.core.errors import InputError

MAX_FILE_BYTES = 1_000_000  # a scenario is a few hundred bytes; anything this big is a mistake
MAX_SET_BYTES = 10_000  # one --set value
MAX_ALIASES = 100  # YAML alias bombs expand a few bytes into gigabytes of structure
MAX_DEPTH = 20
MAX_NODES = 100_000  # values built, aliases counted each time they are used
MAX_INT = 2**63  # beyond this an integer is not a number any scenario key means

_CORE = "tag:yaml.org,2002:"
ALLOWED_TAGS = {_CORE + t for t in ("str", "int", "float", "bool", "null", "map", "seq")}


class _Resolver(Resolver):
    """PyYAML's resolver with `1e3` as a float and without timestamps and sexagesimal numbers."""


_Resolver.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in rules if tag not in (_CORE + "timestamp", _CORE + "int", _CORE + "float")]
    for first, rules in Resolver.yaml_implicit_resolvers.items()}
_Resolver.add_implicit_resolver(
    _CORE + "int",
    re.compile(r"""^(?:[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$""", re.X),
    list("-+0123456789"))
_Resolver.add_implicit_resolver(
    _CORE + "float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


class _Loader(Reader, Scanner, Parser, Composer, SafeConstructor, _Resolver):
    def __init__(self, stream):
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        _Resolver.__init__(self)


class _Dumper(Emitter, Serializer, SafeRepresenter, _Resolver):
    def __init__(self, stream, **kw):
        Emitter.__init__(self, stream, allow_unicode=kw.get("allow_unicode", True), width=kw.get("width", 120))
        Serializer.__init__(self, explicit_start=False, explicit_end=False)
        SafeRepresenter.__init__(self, default_style=None, default_flow_style=kw.get("default_flow_style", False),
                                 sort_keys=False)
        _Resolver.__init__(self)


def _represent_tuple(dumper, data):
    return dumper.represent_list(list(data))


_Dumper.add_representer(tuple, _represent_tuple)


@dataclass
class Document:
    """Parsed YAML data and the line (1-based) of every key and list item, keyed by its path from the root."""

    data: object
    lines: dict[tuple, int] = field(default_factory=dict)
    overridden: set[tuple] = field(default_factory=set)  # key paths set by --set: errors there name --set

    def line_of(self, loc: tuple) -> int | None:
        """The line of `loc`, or of its nearest ancestor that has one (a missing key: its mapping)."""
        for n in range(len(loc), -1, -1):
            if loc[:n] in self.lines:
                return self.lines[loc[:n]]
        return None


def _at(mark) -> str:
    return f"line {mark.line + 1}" if mark is not None else "document"


def _syntax_error(e: yaml.YAMLError) -> InputError:
    mark = getattr(e, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "document"
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    return InputError(where, f"YAML syntax error: {problem}")


def _check_events(text: str) -> None:
    """One pass over the parser's events, before anything is composed or built."""
    depth = aliases = documents = nodes = 0
    for ev in yaml.parse(text, Loader=_Loader):
        if isinstance(ev, yaml.DocumentStartEvent):
            documents += 1
            if documents > 1:
                raise InputError(_at(ev.start_mark), "a second YAML document ('---'); a scenario is one document")
        elif isinstance(ev, yaml.AliasEvent):
            aliases += 1
            if aliases > MAX_ALIASES:
                raise InputError(_at(ev.start_mark), f"more than {MAX_ALIASES} YAML aliases; at most "
                                 f"{MAX_ALIASES} are allowed")
        elif isinstance(ev, yaml.NodeEvent):
            nodes += 1
            if nodes > MAX_NODES:
                raise InputError(_at(ev.start_mark), f"more than {MAX_NODES} values")
            tag = getattr(ev, "tag", None)
            if tag is not None and tag != "!" and _expand(tag) not in ALLOWED_TAGS:
                shown = tag.replace(_CORE, "!!")
                raise InputError(_at(ev.start_mark), f"YAML tag {shown!r:.60} is not allowed (a scenario holds "
                                 "mappings, lists, strings, numbers, true/false and null)")
            if isinstance(ev, yaml.CollectionStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    raise InputError(_at(ev.start_mark), f"nested deeper than {MAX_DEPTH} levels")
        elif isinstance(ev, yaml.CollectionEndEvent):
            depth -= 1


def _expand(tag: str) -> str:
    return _CORE + tag[2:] if tag.startswith("!!") else tag


def _scalar(loader: _Loader, node: yaml.ScalarNode):
    try:
        value = loader.construct_object(node, deep=False)
    except Exception as e:  # noqa: BLE001 - any failure to build a scalar is the input's fault, located
        text = node.value if len(node.value) <= 40 else node.value[:37] + "..."
        if node.tag == _CORE + "int" and len(node.value) > 18:
            raise InputError(_at(node.start_mark), f"integer {node.value[:20]!r}... is too large for any scenario "
                             f"value (at most {MAX_INT:.3g})") from None
        raise InputError(_at(node.start_mark), f"{text!r} is not a valid {node.tag.rsplit(':', 1)[-1]} "
                         f"({type(e).__name__})") from None
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= MAX_INT:
        raise InputError(_at(node.start_mark), f"integer {node.value[:20]!r}... is too large for any scenario "
                         f"value (at most {MAX_INT:.3g})")
    return value


def _build(loader: _Loader, root: yaml.Node) -> Document:
    """Construct plain data from the node tree without recursion; record each key's line."""
    doc = Document(None)
    built = 0
    # work items: (node, path, store) where store(value) puts the value in its parent
    result: list = [None]
    stack = [(root, (), lambda v: result.__setitem__(0, v))]
    while stack:
        node, path, store = stack.pop()
        built += 1
        if len(path) > MAX_DEPTH:  # deeper through aliases than the text looks (an alias inside its own anchor)
            raise InputError(_at(node.start_mark), f"nested deeper than {MAX_DEPTH} levels (through aliases: is an "
                             "alias used inside its own anchor?)")
        if built > MAX_NODES:
            raise InputError(_at(node.start_mark), f"more than {MAX_NODES} values (aliases expand)")
        doc.lines.setdefault(path, node.start_mark.line + 1)
        if isinstance(node, yaml.ScalarNode):
            store(_scalar(loader, node))
        elif isinstance(node, yaml.SequenceNode):
            items: list = [None] * len(node.value)
            store(items)
            for i, child in enumerate(node.value):
                stack.append((child, path + (i,), lambda v, items=items, i=i: items.__setitem__(i, v)))
        elif isinstance(node, yaml.MappingNode):
            mapping: dict = {}
            store(mapping)
            first_line: dict[str, int] = {}
            for key_node, value_node in node.value:
                line = key_node.start_mark.line + 1
                if key_node.tag == _CORE + "merge" or (isinstance(key_node, yaml.ScalarNode)
                                                       and key_node.value == "<<" and key_node.style is None):
                    raise InputError(f"line {line}", "YAML merge keys ('<<') are not supported; write the keys out")
                key = _scalar(loader, key_node) if isinstance(key_node, yaml.ScalarNode) else key_node
                if not isinstance(key, str):
                    kind = {yaml.SequenceNode: "a list", yaml.MappingNode: "a mapping"}.get(
                        type(key), "null" if key is None else type(key).__name__)
                    raise InputError(f"line {line}", f"keys must be names (strings), got {kind}")
                if key in first_line:
                    shown = key if len(key) <= 40 else key[:37] + "..."
                    raise InputError(f"line {line}", f"{'.'.join(map(str, path + (shown,)))}: duplicate key "
                                     f"(first at line {first_line[key]}); a key may appear once")
                first_line[key] = line
                doc.lines[path + (key,)] = line
                mapping[key] = None
                stack.append((value_node, path + (key,), lambda v, m=mapping, k=key: m.__setitem__(k, v)))
        else:  # pragma: no cover - the composer makes only these three
            raise InputError(_at(node.start_mark), "unsupported YAML node")
    doc.data = result[0]
    return doc


def parse_document(raw: bytes, max_bytes: int = MAX_FILE_BYTES) -> Document:
    """Bytes -> Document, refusing what a scenario never needs. Raises InputError(where='line N' | 'document')."""
    if len(raw) > max_bytes:
        raise InputError("document", f"{len(raw)} bytes; at most {max_bytes} are allowed")
    if raw.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")):
        raise InputError("document", "not UTF-8 text (a UTF-32 byte-order mark); save the file as UTF-8")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError("document", "not UTF-8 text (a UTF-16 byte-order mark); save the file as UTF-8")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError("document", f"not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start})") from None
    text = text.removeprefix("\ufeff")
    try:
        _check_events(text)
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
            return _build(loader, root) if root is not None else Document(None)
        finally:
            loader.dispose()
    except yaml.YAMLError as e:
        raise _syntax_error(e) from None
    except RecursionError:  # not reached after _check_events' depth limit; kept as the last guard
        raise InputError("document", f"nested deeper than {MAX_DEPTH} levels") from None


def parse_value(text: str, where: str) -> object:
    """One `--set` value (any YAML: a scalar, [list], {mapping}), under the same limits as a file."""
    try:
        raw = text.encode("utf-8")
    except UnicodeEncodeError:
        raise InputError(where, "not UTF-8 text") from None
    try:
        return parse_document(raw, MAX_SET_BYTES).data
    except InputError as e:
        raise InputError(where, f"{e.where}: {e.what}" if e.where.startswith("line") else e.what) from None


def dump(data) -> str:
    """Plain data -> YAML text that parse_document reads back to equal data (ambiguous strings quoted)."""
    return yaml.dump(data, Dumper=_Dumper)


def read_input_file(p: str | os.PathLike, what: str = "scenario file", max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file, or one InputError saying why not (missing, a directory, a FIFO, no
    permission, an I/O error, too big). Never blocks on a FIFO or a device."""
    name = os.fsdecode(p)
    if not name:
        raise InputError("''", f"an empty name is not a {what}")
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise InputError(name, f"no such {what}") from None
    except IsADirectoryError:
        raise InputError(name, f"is a directory, not a {what}") from None
    except PermissionError:
        raise InputError(name, "permission denied") from None
    except OSError as e:
        raise InputError(name, f"cannot open: {e.strerror or e}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputError(name, f"is a directory, not a {what}")
        if not stat.S_ISREG(info.st_mode):
            raise InputError(name, f"is not a regular file (a FIFO, socket or device), not a {what}")
        if info.st_size > max_bytes:
            raise InputError(name, f"file is {info.st_size} bytes; at most {max_bytes} are allowed")
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            total += len(chunk)
            if total > max_bytes:
                raise InputError(name, f"file grew past {max_bytes} bytes while being read")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as e:
        raise InputError(name, f"cannot read: {e.strerror or e}") from None
    finally:
        os.close(fd)
