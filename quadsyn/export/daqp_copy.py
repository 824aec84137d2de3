"""The vendored DAQP C sources copied into an export with every name prefixed.

An autopilot may link two exported controllers, or DAQP itself: every name DAQP defines at
file scope (functions, global objects, typedefs, struct tags, macros, include guards included)
becomes ``<prefix>_<name>`` (macros ``<PREFIX>_<NAME>``) and every file ``<prefix>_daqp_<file>``,
so no symbol, type, macro or header name can meet another copy. The code is otherwise DAQP's
own, byte for byte: renaming is a whole-word substitution of the names found by
:func:`daqp_names`, a scan of the sources at brace depth 0 (what the linker or the preprocessor
can see from outside a function). The export tests check the result with ``nm``.
"""

from __future__ import annotations

import functools
import re
import shutil
from pathlib import Path

from .._vendor import DAQP_C as DAQP_DIR

DAQP_VERSION = "0.11.0"
# the flags the daqp 0.11.0 wheel compiles DAQP with (its setup.py, less -DPROFILING, which only
# times the solve): the exported solve takes the floating-point path of the Python one
DAQP_CFLAGS = "-O3 -std=c99 -fassociative-math -fno-signed-zeros -fno-trapping-math"

_KEYWORDS = set("""auto break case char const continue default do double else enum extern float
for goto if inline int long register restrict return short signed sizeof static struct switch
typedef union unsigned void volatile while""".split())
_TOKEN = re.compile(r"[A-Za-z_]\w*|\S")
_INCLUDE = re.compile(r'#\s*include\s+"(\w+)\.h"')


def _strip(text: str) -> str:
    """The text without comments and string or character literals."""
    return re.sub(r'//[^\n]*|/\*.*?\*/|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', " ", text,
                  flags=re.S)


def _scan(text: str) -> set[str]:
    """The names a C file defines at file scope (see the module docstring)."""
    names, code, skip = set(), [], 0
    for line in _strip(text).replace("\\\n", " ").splitlines():
        d = re.match(r"\s*#\s*(\w+)\s*(\w*)", line)
        if d:                                   # preprocessor: macros; drop C++-only blocks
            kind, arg = d.groups()
            if skip:
                skip += kind.startswith("if") - (kind == "endif")
            elif kind == "ifdef" and arg == "__cplusplus":
                skip = 1
            elif kind == "define":
                names.add(arg)
            continue
        if not skip:
            code.append(line)
    toks = _TOKEN.findall(" ".join(code))
    depth = paren = 0
    for i, t in enumerate(toks):
        nxt = toks[i + 1] if i + 1 < len(toks) else ""
        if t in "{}":
            depth += 1 if t == "{" else -1
        elif t in "()":
            paren += 1 if t == "(" else -1
        elif (t[0].isalpha() or t[0] == "_") and t not in _KEYWORDS:
            if i and toks[i - 1] in ("struct", "union", "enum") and nxt == "{":
                names.add(t)                                        # a tag defined here
            elif depth == 0 and paren == 0 and nxt in ("(", ";", "=", "[", ","):
                names.add(t)                                        # function, object, typedef
    return {n for n in names if not n.startswith("_") and n not in _KEYWORDS}


@functools.lru_cache(maxsize=1)
def daqp_names() -> frozenset[str]:
    """Every name the vendored DAQP defines at file scope (macros included)."""
    out: set[str] = set()
    for f in sorted(DAQP_DIR.glob("*/*.[ch]")):
        out |= _scan(f.read_text())
    return frozenset(out)


def _headers() -> set[str]:
    return {f.stem for f in (DAQP_DIR / "include").glob("*.h")}


def prefix_daqp(text: str, prefix: str, include_dir: str = "") -> str:
    """``text`` (DAQP's or quadsyn's C using DAQP) with DAQP's names and headers prefixed;
    a DAQP header is included as ``include_dir + <prefix>_daqp_<name>.h``."""
    heads = _headers()
    text = _INCLUDE.sub(lambda m: f'#include "{include_dir}{prefix}_daqp_{m.group(1)}.h"'
                        if m.group(1) in heads else m.group(0), text)
    names = daqp_names()

    def rename(m):
        n = m.group(0)
        if n not in names:
            return n
        return f"{prefix.upper()}_{n}" if n.isupper() or n.startswith("DAQP_") else \
            f"{prefix}_{n}"
    return re.sub(r"\b[A-Za-z_]\w*\b", rename, text)


def copy_daqp(folder: Path, prefix: str) -> dict:
    """Copy the vendored DAQP C sources (with their licence), prefixed, into ``folder/daqp``;
    return what the export's ``export.json`` says of them."""
    dst = Path(folder) / "daqp"
    dst.mkdir()
    sources = []
    for f in sorted(DAQP_DIR.glob("*/*.[ch]")):
        name = f"{prefix}_daqp_{f.name}"
        (dst / name).write_text(prefix_daqp(f.read_text(), prefix))
        if f.suffix == ".c":
            sources.append(f"daqp/{name}")
    for f in ("LICENSE", "README.md"):
        shutil.copyfile(DAQP_DIR / f, dst / f)
    return {"version": DAQP_VERSION, "licence": "MIT", "folder": "daqp", "sources": sources,
            "cflags": DAQP_CFLAGS,
            "renamed": f"every file-scope name N of DAQP as {prefix}_N (macros "
                       f"{prefix.upper()}_N), its files as daqp/{prefix}_daqp_<file>"}
