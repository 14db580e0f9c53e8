"""Reading a robot file into plain Python data, within fixed limits.

A robot file is a few kilobytes of plain YAML.  What is read is bounded before
any Python object is built, so that no file, however made, hangs a command or
exhausts memory:

- only a regular file is read (never a FIFO, a device or a directory), and at
  most :data:`MAX_FILE_BYTES` of it; it must be UTF-8 text;
- the document is composed into YAML nodes by one iterative composer (for
  both PyYAML's parser and libyaml's), refusing more than :data:`MAX_NODES`
  nodes and nesting deeper than :data:`MAX_DEPTH`;
- aliases may not expand the document by more than :data:`MAX_ALIAS_NODES`
  nodes, nor be recursive;
- every tag other than plain data, duplicate keys and integers longer than
  :data:`MAX_INT_DIGITS` digits are refused;

and only then is the document constructed, with PyYAML's safe constructor.
Every refusal is a :class:`~wrenchset.exceptions.ConfigError` naming the file
(and the line or key path).
"""

from __future__ import annotations

import os
import re
import stat
from typing import Any

import yaml
from yaml.events import (
    AliasEvent,
    DocumentEndEvent,
    MappingEndEvent,
    MappingStartEvent,
    ScalarEvent,
    SequenceEndEvent,
    SequenceStartEvent,
    StreamEndEvent,
)
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from .._validate import key_path
from ..exceptions import ConfigError, one_line, short_repr, shorten

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_NODES",
    "MAX_DEPTH",
    "MAX_ALIAS_NODES",
    "MAX_INT_DIGITS",
    "LOADERS",
    "read_robot_file",
    "load_robot_data",
    "parse_robot_yaml",
    "key_path",
]

#: [bytes] largest robot file read (the shipped ones are below 4 kB).
MAX_FILE_BYTES = 16 * 1024 * 1024
#: Most YAML nodes (scalars, lists, mappings, aliases) a document may hold, as written.
MAX_NODES = 500_000
#: Deepest nesting of lists and mappings (aliases expanded); a robot file needs 5.
MAX_DEPTH = 64
#: Most nodes that aliases may add to the document when expanded.
MAX_ALIAS_NODES = 10_000
#: Most characters of an integer (a finite float has at most 309 digits).
MAX_INT_DIGITS = 1000

_YAML_CORE = "tag:yaml.org,2002:"
#: The tags of plain data; any other (``!!python/...``, ``!!binary``, a local
#: ``!tag``) is refused before anything is constructed.
_PLAIN_TAGS = frozenset(_YAML_CORE + t for t in ("str", "int", "float", "bool", "null", "map", "seq",
                                                  "merge", "timestamp"))
_INT = _YAML_CORE + "int"
_MERGE = _YAML_CORE + "merge"

#: YAML 1.1 reads a float without a dot or a signed exponent (``7.85e6``, ``1e3``) as a string;
#: engineers write numbers that way, so the YAML 1.2 float forms are numbers here too.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")


def _as_written(loader: yaml.SafeLoader, node: ScalarNode) -> str:
    """A timestamp is kept as written: no key takes a date, and an invalid one must not raise."""
    return node.value


def _plain(base: type) -> type:
    """``base`` (a safe loader class) with the float forms above and timestamps kept as text."""
    doc = f"{base.__name__} reading ``7.85e6`` as a number."
    cls: Any = type(f"_Plain{base.__name__}", (base,), {"__doc__": doc})  # made at run time
    cls.add_implicit_resolver(_YAML_CORE + "float", _FLOAT_12, list("-+0123456789"))
    cls.add_constructor(_YAML_CORE + "timestamp", _as_written)
    return cls


#: The loaders, fastest first: libyaml's parser when PyYAML was built with it, and PyYAML's own.
#: Both go through the same composer and checks below, and give the same data.
LOADERS: dict[str, type] = {}
if getattr(yaml, "__with_libyaml__", False):
    LOADERS["libyaml"] = _plain(yaml.CSafeLoader)
LOADERS["python"] = _plain(yaml.SafeLoader)


# --------------------------------------------------------------------------- file
def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _source_of(path: Any) -> str:
    if isinstance(path, (str, os.PathLike)) and not isinstance(path, bytes):
        try:
            return os.fspath(path)
        except TypeError:
            pass
    raise ConfigError("<robot file>", [("", f"expected the path of a robot file (a str or a pathlib.Path), "
                                            f"got {type(path).__name__}")])


def read_robot_file(path: str | os.PathLike[str]) -> tuple[str, str]:
    """The text of a robot file and the name errors give it.

    Parameters
    ----------
    path
        The file: a ``str`` or an ``os.PathLike``.

    Returns
    -------
    text, source
        The file's text and ``str(path)``.

    Raises
    ------
    ConfigError
        ``path`` is not a path; the file cannot be opened, is not a regular
        file (a FIFO, a device, a directory), is larger than
        :data:`MAX_FILE_BYTES`, or is not UTF-8 text.
    """
    source = _source_of(path)

    def refuse(msg: str) -> ConfigError:
        return ConfigError(source, [("", msg)])

    try:
        # O_NONBLOCK: opening a FIFO for reading must not wait for a writer (it is refused below).
        fd = os.open(source, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise refuse(f"cannot read the file: {exc.strerror or exc}") from None
    except ValueError:  # a NUL character in the path
        raise ConfigError(source.replace("\x00", "\\x00"),
                          [("", "cannot read the file: the path holds a NUL character")]) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise refuse(f"cannot read the file: it is {_kind(info.st_mode)}, not a regular file: "
                         "give the path of a YAML robot file")
        too_big = (f"the file is larger than {MAX_FILE_BYTES // 2**20} MB: a robot file is a few kB "
                   "of YAML (see docs/robot-files.md)")
        if info.st_size > MAX_FILE_BYTES:
            raise refuse(too_big)
        chunks, size = [], 0
        while size <= MAX_FILE_BYTES:  # bounded even if the file grows meanwhile
            chunk = os.read(fd, min(1 << 20, MAX_FILE_BYTES + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        data = b"".join(chunks)
    except OSError as exc:
        raise refuse(f"cannot read the file: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if len(data) > MAX_FILE_BYTES:
        raise refuse(too_big)
    try:
        return data.decode("utf-8"), source
    except UnicodeDecodeError as exc:
        raise refuse(f"not a UTF-8 text file (byte {exc.start}): a robot file is plain YAML text") from None


# --------------------------------------------------------------------------- YAML
def _where(node_or_mark: Any) -> str:
    mark = getattr(node_or_mark, "start_mark", node_or_mark)
    return f"line {mark.line + 1}, column {mark.column + 1}"


def parse_robot_yaml(text: str, source: str, loader: str | None = None) -> Any:
    """Parse YAML text into plain Python data, within the limits of this module.

    Parameters
    ----------
    text
        The document.
    source
        The name errors give it (the file).
    loader
        A key of :data:`LOADERS`; the fastest available by default.

    Returns
    -------
    The document's data (mappings, lists, strings, numbers, booleans, None).

    Raises
    ------
    ConfigError
        An empty document, bad syntax, more than one document, a limit exceeded, a recursive
        alias, a non-plain tag, a duplicate key, an over-long integer.
    """
    cls = LOADERS[loader or next(iter(LOADERS))]
    parser = None
    try:
        try:
            parser = cls(text)  # PyYAML's reader checks every character here
            root, aliases, explicit = _compose(parser, source)
            if root is None:
                raise ConfigError(source, [("", "the file is empty: a robot file is a mapping of keys "
                                                "(see docs/robot-files.md)")])
            # without aliases the node graph is the tree written, which the composer has bounded
            problems = (aliases and _graph_problems(root)) or _plain_yaml_problems(root, parser, explicit)
            if problems:
                raise ConfigError(source, problems)
            try:
                return parser.construct_document(root)
            except (ValueError, TypeError, KeyError, OverflowError) as exc:  # the checks above should leave none
                raise ConfigError(source, [("", f"a value cannot be read as plain data: "
                                                f"{one_line(exc, 80)}")]) from None
        except (yaml.reader.ReaderError, UnicodeEncodeError) as exc:  # libyaml encodes the text to UTF-8 first
            if isinstance(exc, UnicodeEncodeError):
                char, position = exc.object[exc.start], exc.start
            else:
                char = chr(exc.character) if isinstance(exc.character, int) else exc.character
                position = exc.position
            raise ConfigError(source, [("", f"character {position + 1}: the character {char!r} (U+{ord(char):04X}) "
                                            "is not allowed in YAML: remove it")]) from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"{_where(mark)}: " if mark is not None else ""
            problem = getattr(exc, "problem", None) or str(exc)
            raise ConfigError(source, [("", f"{where}not valid YAML: {one_line(problem, 120)}")]) from None
        except RecursionError:  # a limit above should make this unreachable: still one line, not a traceback
            raise ConfigError(source, [("", f"nested too deeply (more than {MAX_DEPTH} levels)")]) from None
    finally:
        if parser is not None:
            parser.dispose()


def _compose(parser: Any, source: str) -> tuple[Node | None, int, set[int]]:
    """The single document's root node (None for no document), the number of aliases in it and the
    ids of the scalar nodes that have an explicit tag (``!!float x``).

    Composed without recursion (PyYAML's composer recurses once per level), counting nodes and
    depth as it goes, so that the limits stop a file before it is all composed.
    """

    def refuse(where: Any, msg: str) -> ConfigError:
        return ConfigError(source, [("", f"{_where(where)}: {msg}")])

    get, check = parser.get_event, parser.check_event
    get()  # StreamStartEvent
    if check(StreamEndEvent):
        return None, 0, set()
    get()  # DocumentStartEvent
    anchors: dict[str, Node] = {}
    stack: list[Node] = []  # open collections
    keys: list[Any] = []  # for a mapping on the stack: its pending key node, or None
    root: Node | None = None
    count = aliases = 0
    explicit: set[int] = set()
    while True:
        event = get()
        kind = type(event)
        if kind is SequenceEndEvent or kind is MappingEndEvent:
            node = stack.pop()
            keys.pop()
            node.end_mark = event.end_mark
            if not stack:
                break
            continue
        count += 1  # an alias too: each is a reference to hold, and a node once expanded
        if count > MAX_NODES:
            raise refuse(event, f"more than {MAX_NODES} values: a robot file holds a few hundred "
                                "(see docs/robot-files.md)")
        if kind is AliasEvent:
            aliases += 1
            if event.anchor not in anchors:
                raise refuse(event, f"the alias *{shorten(event.anchor, 40)} is used before its "
                                    "anchor is defined")
            node = anchors[event.anchor]
        else:
            tag = event.tag
            if kind is ScalarEvent:
                if tag is None or tag == "!":
                    tag = parser.resolve(ScalarNode, event.value, event.implicit)
                node = ScalarNode(tag, event.value, event.start_mark, event.end_mark, style=event.style)
                if event.tag is not None and event.tag != "!":
                    explicit.add(id(node))
            elif kind is SequenceStartEvent or kind is MappingStartEvent:
                if len(stack) >= MAX_DEPTH:
                    raise refuse(event, f"nested deeper than {MAX_DEPTH} levels: a robot file needs a "
                                        "few (see docs/robot-files.md)")
                node_kind = SequenceNode if kind is SequenceStartEvent else MappingNode
                if tag is None or tag == "!":
                    tag = parser.resolve(node_kind, None, event.implicit)
                node = node_kind(tag, [], event.start_mark, None, flow_style=event.flow_style)
            else:  # pragma: no cover - the parser gives no other event inside a document
                raise refuse(event, f"unexpected {type(event).__name__}")
            if event.anchor is not None:
                if event.anchor in anchors:
                    raise refuse(event, f"the anchor &{shorten(event.anchor, 40)} is defined twice "
                                        f"(first on line {anchors[event.anchor].start_mark.line + 1}): "
                                        "give each anchor its own name")
                anchors[event.anchor] = node
        if stack:
            parent = stack[-1]
            if type(parent) is SequenceNode:
                parent.value.append(node)
            elif keys[-1] is None:
                keys[-1] = node
            else:
                parent.value.append((keys[-1], node))
                keys[-1] = None
        else:
            root = node
        if kind is SequenceStartEvent or kind is MappingStartEvent:
            stack.append(node)
            keys.append(None)
        elif not stack:
            break  # a scalar (or alias) document
    if not isinstance(get(), DocumentEndEvent) or not check(StreamEndEvent):
        event = parser.peek_event()
        raise refuse(event, "a second YAML document: a robot file holds one (remove the '---' or '...')")
    return root, aliases, explicit


def _children(node: Node) -> list[tuple[Any, Node]]:
    """``(key, child)`` of a collection node: list indices, or the key of both a key and its value."""
    if isinstance(node, SequenceNode):
        return list(enumerate(node.value))
    if isinstance(node, MappingNode):
        out = []
        for k, v in node.value:
            name = k.value if isinstance(k, ScalarNode) else "?"
            out += [(name, k), (name, v)]
        return out
    return []


def _graph_problems(root: Node) -> list[tuple[str, str]]:
    """A recursive alias, or aliases expanding the document beyond :data:`MAX_ALIAS_NODES` nodes or
    :data:`MAX_DEPTH` levels.

    The expanded size and depth of every node are computed once (memoised on the node graph), so the
    check costs the document as written, never its expansion.  The problem names the smallest part
    of the document that expands too far.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    on_path: set[int] = set()
    # (node, None, loc) to visit a node; (node, distinct nodes seen before it, loc) once its children are done
    stack: list[tuple[Node, int | None, tuple[Any, ...]]] = [(root, None, ())]
    distinct = 0
    while stack:
        node, before, loc = stack.pop()
        key = id(node)
        if before is not None:
            kids = [k for _, k in _children(node)]
            size[key] = 1 + sum(size[id(k)] for k in kids)
            depth[key] = 0 if isinstance(node, ScalarNode) else 1 + max((depth[id(k)] for k in kids), default=0)
            on_path.discard(key)
            # what aliases add under this node: its expanded size less the nodes first written under it
            # (never more than they add to the whole document, which the root's check bounds)
            if size[key] - (distinct - before) > MAX_ALIAS_NODES:
                return [(key_path(loc), f"{_where(node)}: aliases expand this value to more than "
                                        f"{MAX_ALIAS_NODES} values beyond those written: a robot file needs "
                                        "a few; write the values out instead")]
            if depth[key] > MAX_DEPTH:
                return [(key_path(loc), f"{_where(node)}: aliases nest this value deeper than {MAX_DEPTH} "
                                        "levels: a robot file needs a few")]
            continue
        if key in size:
            continue
        if key in on_path:
            return [(key_path(loc), f"{_where(node)}: an alias is used inside its own anchor: a robot file "
                                    "cannot hold a recursive structure")]
        on_path.add(key)
        stack.append((node, distinct, loc))
        distinct += 1
        stack.extend((k, None, loc + (part,)) for part, k in reversed(_children(node)) if id(k) not in size)
    return []


def _plain_yaml_problems(root: Node, parser: Any, explicit: set[int]) -> list[tuple[str, str]]:
    """``(key_path, message)`` for every non-plain tag, duplicate key, over-long integer and scalar
    that its explicit tag cannot read (``!!float heavy``) under ``root``.
    """
    problems: list[tuple[int, str, str]] = []
    seen: set[int] = set()  # aliases share nodes: each is checked once
    stack: list[tuple[Node, tuple[Any, ...]]] = [(root, ())]
    while stack:
        node, loc = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        line = node.start_mark.line + 1
        if node.tag not in _PLAIN_TAGS:
            tag = shorten(node.tag.replace(_YAML_CORE, "!!"), 60)
            problems.append((line, key_path(loc), f"line {line}: the tag {tag} is refused: a robot file is plain "
                                                  "YAML (mappings, lists, numbers, strings), nothing is executed"))
            continue
        if isinstance(node, ScalarNode):
            if node.tag == _INT and len(node.value) > MAX_INT_DIGITS:
                problems.append((line, key_path(loc), f"line {line}: an integer of {len(node.value)} characters: "
                                                      f"no number in a robot file needs more than {MAX_INT_DIGITS}"))
            elif id(node) in explicit and (problem := _tag_problem(parser, node)):
                problems.append((line, key_path(loc), f"line {line}: {problem}"))
        elif isinstance(node, MappingNode):
            first: dict[str, int] = {}
            for key_node, value_node in node.value:
                key = key_node.value if isinstance(key_node, ScalarNode) else str(key_node.start_mark)
                key_line = key_node.start_mark.line + 1
                if key in first and key_node.tag != _MERGE:
                    problems.append((key_line, key_path(loc + (key,)),
                                     f"line {key_line}: duplicate key (first given on line {first[key]}): "
                                     "give each key once"))
                first.setdefault(key, key_line)
                stack.append((key_node, loc + (key,)))
                stack.append((value_node, loc + (key,)))
        elif isinstance(node, SequenceNode):
            stack.extend((item, loc + (i,)) for i, item in enumerate(node.value))
    return [(path, msg) for _, path, msg in sorted(problems)]


def _tag_problem(parser: Any, node: ScalarNode) -> str | None:
    """Why the explicit tag of a scalar cannot read it (``!!int 1.5``, ``!!bool maybe``), or None."""
    try:
        parser.yaml_constructors[node.tag](parser, node)
    except (ValueError, TypeError, KeyError, OverflowError, yaml.YAMLError):
        tag = node.tag.replace(_YAML_CORE, "!!")
        return f"the tag {tag} cannot read {short_repr(node.value, 40)}: remove the tag or fix the value"
    return None


def load_robot_data(path: str | os.PathLike[str], loader: str | None = None) -> tuple[Any, str]:
    """The data of a robot file and its source name: :func:`read_robot_file` then :func:`parse_robot_yaml`."""
    text, source = read_robot_file(path)
    return parse_robot_yaml(text, source, loader), source

