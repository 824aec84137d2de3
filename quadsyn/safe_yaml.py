"""Reading YAML that a user wrote or edited: bounded, strict, and never a traceback.

``load_yaml(path, error)`` reads a file as UTF-8 and parses it with PyYAML's safe loader, but
first composes the node graph and refuses what would make a loader hang or run out of memory:
a file over ``MAX_BYTES``, nesting deeper than ``MAX_DEPTH``, and alias expansion ("billion
laughs") beyond ``MAX_NODES`` nodes once every alias is expanded. Duplicate mapping keys are
refused (PyYAML keeps the last one silently). Every refusal is ``error`` with one line naming the
file and, where known, the line.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

MAX_BYTES = 4 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 200_000


class _StrictLoader(yaml.SafeLoader):
    """The safe loader, refusing duplicate keys and reading YAML 1.2 floats such as ``1e-9``
    (YAML 1.1 needs a dot, ``1.0e-9``, and would give the string '1e-9')."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                dup = key in seen
            except TypeError:                      # an unhashable key: the base loader says so
                break
            if dup:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {str(key)[:40]!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789"))


def _expanded_size(root) -> int:
    """Nodes of the document once aliases are expanded (each shared node counted per use)."""
    size: dict[int, int] = {}
    stack = [(root, False, 0)]
    while stack:
        node, done, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise _TooDeep(node)
        if id(node) in size:
            continue
        children = []
        if isinstance(node, yaml.SequenceNode):
            children = node.value
        elif isinstance(node, yaml.MappingNode):
            children = [n for pair in node.value for n in pair]
        if done or not children:
            size[id(node)] = 1 + sum(size[id(c)] for c in children)
            if size[id(node)] > MAX_NODES:
                raise _TooLarge(node)
            continue
        stack.append((node, True, depth))
        stack.extend((c, False, depth + 1) for c in children if id(c) not in size)
    return size[id(root)]


class _TooDeep(Exception):
    def __init__(self, node):
        self.node = node


class _TooLarge(_TooDeep):
    pass


def load_yaml(path, error: type[Exception]):
    """The YAML document in ``path`` (None for an empty file), or ``error`` with one line."""
    path = Path(path)
    try:
        if not path.is_file():
            what = "is a folder" if path.is_dir() else \
                "does not exist" if not path.exists() else "is not a regular file"
            raise error(f"{path}: {what} (expected a YAML file)")
        if path.stat().st_size > MAX_BYTES:
            raise error(f"{path}: is {path.stat().st_size} bytes, more than a YAML file of "
                        f"quadsyn may hold ({MAX_BYTES} bytes)")
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: is not UTF-8 text (byte {exc.start}: "
                    f"{raw[exc.start:exc.start + 1]!r})") from None
    if "\x00" in text:
        raise error(f"{path}: holds a NUL character (not a YAML text file)")
    try:
        node = yaml.compose(text, Loader=_StrictLoader)
        if node is None:
            return None
        _expanded_size(node)
        loader = _StrictLoader(text)
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except _TooLarge as exc:
        raise error(f"{path}: line {exc.node.start_mark.line + 1}: expands to more than "
                    f"{MAX_NODES} values (aliases nested too deeply)") from None
    except _TooDeep as exc:
        raise error(f"{path}: line {exc.node.start_mark.line + 1}: nested more than "
                    f"{MAX_DEPTH} levels deep") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"{path}: not valid YAML{where} ({str(problem)[:80]})") from None
    except RecursionError:
        raise error(f"{path}: nested too deeply to read") from None
