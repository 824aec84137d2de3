"""Reading YAML that a user wrote or edited: bounded, strict, and never a traceback.

``load_yaml(path, error)`` reads a file as UTF-8 and parses it with PyYAML's safe loader, but
first composes the node graph and refuses what would make a loader hang or run out of memory:
a file over ``MAX_BYTES``, nesting deeper than ``MAX_DEPTH``, and alias expansion ("billion
laughs") beyond ``MAX_NODES`` nodes once every alias is expanded. Duplicate mapping keys are
refused (PyYAML keeps the last one silently). Merge keys (``<<: *base``) are taken; the YAML 1.1
number forms that read as something else than they look are refused with what they were read as
(``1:30`` is the base-60 number 90, ``010`` the octal number 8); ``0x1f``, ``0b101``, ``1_000``
and ``1e-9`` are numbers, ``0o10`` and ``08`` strings, as in PyYAML. Every refusal is ``error``
with one line naming the file and, where known, the line.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

MAX_BYTES = 4 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 200_000


_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_MERGE = "tag:yaml.org,2002:merge"
_YAML11 = "tag:quadsyn:yaml11-number"       # a YAML 1.1 number form quadsyn refuses


class _YAML11Form(Exception):
    """A plain scalar that YAML 1.1 reads as a number nobody means (``1:30``, ``010``)."""

    def __init__(self, node, message):
        self.node, self.message = node, message


class _StrictLoader(yaml.SafeLoader):
    """The safe loader, refusing duplicate keys, reading YAML 1.2 floats such as ``1e-9``
    (YAML 1.1 needs a dot, ``1.0e-9``, and would give the string '1e-9'), taking merge keys
    (``<<: *base``, ``<<: [*a, *b]``; the mapping's own keys override merged ones, an earlier
    merged mapping overrides a later one) and refusing the YAML 1.1 number forms a reader does not
    mean: base 60 (``1:30`` is 90) and a leading zero (``010`` is octal 8)."""

    def __init__(self, stream):
        super().__init__(stream)
        self._checked: set[int] = set()

    def flatten_mapping(self, node):
        # the mapping's own keys, before merged keys join them (merging flattens recursively)
        if id(node) not in self._checked:
            self._checked.add(id(node))
            seen = set()
            for key_node, _ in node.value:
                if key_node.tag == _MERGE:
                    key = "<<"
                else:
                    key = self.construct_object(key_node, deep=True)
                try:
                    dup = key in seen
                except TypeError:                  # an unhashable key: the base loader says so
                    break
                if dup:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {str(key)[:40]!r}", key_node.start_mark)
                seen.add(key)
        super().flatten_mapping(node)

    def construct_yaml11_number(self, node):
        text = node.value
        if ":" in text:
            read = (yaml.SafeLoader.construct_yaml_float if "." in text
                    else yaml.SafeLoader.construct_yaml_int)(self, node)
            raise _YAML11Form(node, f"{text} is read by YAML 1.1 as the base-60 number {read}; "
                                    f"write {read} or quote it")
        read = yaml.SafeLoader.construct_yaml_int(self, node)
        decimal = text.replace("_", "").lstrip("+-").lstrip("0") or "0"
        sign = "-" if text.startswith("-") else ""
        other = "" if decimal == str(abs(read)) else \
            f", or {sign}{decimal} without the leading zero,"
        raise _YAML11Form(node, f"{text} is read by YAML 1.1 as the octal number {read}; "
                                f"write {read}{other} or quote it")


def _implicit(pattern: str) -> re.Pattern:
    return re.compile(pattern, re.X)


# YAML 1.1's int and float resolvers without the base-60 and leading-zero (octal) forms, which
# resolve to _YAML11 and are refused; the rest (0x1f, 0b101, 1_000, .inf, 1.5) as in YAML 1.1
_StrictLoader.yaml_implicit_resolvers = {
    ch: [(tag, rx) for tag, rx in resolvers if tag not in (_INT, _FLOAT)]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_StrictLoader.add_implicit_resolver(_YAML11, _implicit(r"""^(?:
    [-+]?0[0-7_]+
    |[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*)$"""), list("-+0123456789"))
_StrictLoader.add_implicit_resolver(_INT, _implicit(r"""^(?:
    [-+]?0b[0-1_]+
    |[-+]?(?:0|[1-9][0-9_]*)
    |[-+]?0x[0-9a-fA-F_]+)$"""), list("-+0123456789"))
_StrictLoader.add_implicit_resolver(_FLOAT, _implicit(r"""^(?:
    [-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?
    |\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$"""), list("-+0123456789."))
_StrictLoader.add_implicit_resolver(
    _FLOAT, re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))
_StrictLoader.add_constructor(_YAML11, _StrictLoader.construct_yaml11_number)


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
    except _YAML11Form as exc:
        raise error(f"{path}: line {exc.node.start_mark.line + 1}: {exc.message}") from None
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
