"""The C files every exported controller shares: CasADi code generation, the public header's
common part, the prefixed names.

The harness, the example caller, the recorded test data and the Makefile are in
:mod:`quadsyn.export.harness`; the vendored DAQP copy in :mod:`quadsyn.export.daqp_copy`.
"""

from __future__ import annotations

import re
from pathlib import Path

import casadi as ca


def c_prefix(name: str) -> str:
    """A C identifier prefix from a controller name (names hold letters, digits, _ . -)."""
    return "qs_" + re.sub(r"[^A-Za-z0-9_]", "_", name).lower()


_DEF = re.compile(r"^(?:static |CASADI_SYMBOL_EXPORT )?[\w \*]+?\b\w+\(([^()]*)\) ?\{$")


def _void_unused(code: str) -> str:
    """CasADi's generated functions with ``(void)p;`` for each parameter p the body never
    reads (CasADi keeps a uniform signature, e.g. ``iw``, ``w``, ``mem``): the file then builds
    under ``-Wall -Wextra -Werror`` as C and as C++, with no warning switched off."""
    lines, out, i = code.split("\n"), [], 0
    while i < len(lines):
        out.append(lines[i])
        m = _DEF.match(lines[i])
        if m and m.group(1).strip() not in ("", "void"):
            end = i + 1
            while end < len(lines) and lines[end] != "}":
                end += 1
            body = "\n".join(lines[i + 1:end])
            names = [re.findall(r"\w+", a)[-1] for a in m.group(1).split(",")]
            unused = [n for n in names if not re.search(rf"\b{n}\b", body)]
            if unused:
                out.append("  " + " ".join(f"(void){n};" for n in unused))
        i += 1
    return "\n".join(out)


def generate(fn: ca.Function, name: str, folder: Path) -> dict:
    """Write ``name.c`` and ``name.h`` (CasADi code generation) of ``fn`` renamed ``name``;
    return its work sizes."""
    ins = [fn.sx_in(i) for i in range(fn.n_in())] if fn.is_a("SXFunction") else \
        [fn.mx_in(i) for i in range(fn.n_in())]
    named = ca.Function(name, ins, fn.call(ins), fn.name_in(), fn.name_out())
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": True})
    cg.add(named)
    cg.generate(str(folder) + "/")
    src = Path(folder) / f"{name}.c"
    src.write_text(_void_unused(src.read_text()))
    return {"arg": int(named.sz_arg()), "res": int(named.sz_res()),
            "iw": int(named.sz_iw()), "w": int(named.sz_w())}


def work_decl(fname: str, sizes: dict) -> str:
    """Local work arrays for one call of a generated function."""
    return (f"    const casadi_real *arg_{fname}[{sizes['arg']}];\n"
            f"    casadi_real *res_{fname}[{sizes['res']}];\n"
            f"    casadi_int iw_{fname}[{sizes['iw'] + 1}];\n"
            f"    casadi_real w_{fname}[{sizes['w'] + 1}];\n")


_NON_FINITE = re.compile(r"(?<![A-Za-z0-9_.])(?:nan|inf)(?![A-Za-z0-9_])|"
                         r"=\s*casadi_nan\b|[-+*/(,]\s*casadi_nan\b")


def non_finite_constants(folder: Path) -> list[str]:
    """The C files quadsyn wrote in ``folder`` (the vendored ``daqp/`` copy aside) that hold a
    non-finite constant: Python's ``nan``/``inf`` spelt into a literal, or CasADi's
    ``casadi_nan`` used as a value. An export holding one is refused, never written."""
    out = []
    for f in sorted(Path(folder).rglob("*.[ch]")):
        if "daqp" in f.relative_to(folder).parts:
            continue
        if _NON_FINITE.search(f.read_text(errors="replace")):
            out.append(f.name)
    return out
