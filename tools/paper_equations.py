"""Enumerate the printed equation numbers of the paper's LaTeX source.

The book cites the paper by the numbers a reader sees in the compiled PDF,
not by the LaTeX label keys (which are stale draft numbers such as ``19b`` or
``36c``).  This script reproduces LaTeX's numbering from the source:

* every ``equation`` (not ``equation*``) takes one number;
* every row of ``align``/``alignat``/``eqnarray``/``gather``/``flalign``
  (rows separated by a top-level ``\\\\``) takes one number unless the row
  holds ``\\nonumber`` or ``\\notag``; ``\\\\`` inside nested environments
  (``split``, ``array``, ``bmatrix``, ...) or braces does not end a row;
  ``multline`` takes one number;
* inside ``subequations`` the rows are numbered ``(Na)``, ``(Nb)``, ... with
  one main number ``N`` for the whole group;
* after ``\\appendices`` with ``\\numberwithin{equation}{section}`` the
  numbers are ``(A.1)``, ``(A.2)``, ... and restart in each appendix.

Usage::

    python tools/paper_equations.py PAPER.tex [OUT.csv]

writes ``number,label,line,environment,snippet`` rows (the book keeps the
result in ``book/paper_equations.csv``).
"""
from __future__ import annotations

import csv
import re
import string
import sys
from dataclasses import dataclass
from pathlib import Path

ROW_ENVS = {"align", "alignat", "eqnarray", "gather", "flalign", "xalignat"}
ONE_ENVS = {"equation", "multline"}
DISPLAY = ROW_ENVS | ONE_ENVS


@dataclass
class Equation:
    number: str
    label: str
    line: int
    environment: str
    snippet: str


def strip_comments(text: str) -> str:
    """Remove ``%`` comments (keeping ``\\%``) but keep line count."""
    return "\n".join(re.sub(r"(?<!\\)%.*", "", ln) for ln in text.split("\n"))


def split_rows(body: str) -> list[tuple[int, str]]:
    """Split an align-like body at top-level ``\\\\``; return (offset, row)."""
    rows, start, depth_b, depth_e, i = [], 0, 0, 0, 0
    while i < len(body):
        if body.startswith("\\begin{", i):
            depth_e += 1
            i += 6  # leave the brace of {name} to the brace count
            continue
        if body.startswith("\\end{", i):
            depth_e -= 1
            i += 4
            continue
        if body.startswith("\\\\", i):
            if depth_b == 0 and depth_e == 0:
                rows.append((start, body[start:i]))
                start = i + 2
            i += 2
            continue
        c = body[i]
        if c == "\\":  # an escaped character such as \{ or \}
            i += 2
            continue
        if c == "{":
            depth_b += 1
        elif c == "}":
            depth_b -= 1
        i += 1
    rows.append((start, body[start:]))
    return rows


def _label(text: str) -> str:
    m = re.search(r"\\label\{([^}]*)\}", text)
    return m.group(1) if m else ""


def _snippet(text: str, n: int = 70) -> str:
    text = re.sub(r"\\label\{[^}]*\}|\\nonumber|\\notag|\\hspace\{[^}]*\}", "", text)
    text = re.sub(r"\s+", " ", text).strip()
    return text[:n]


def enumerate_equations(tex: str) -> list[Equation]:
    """All numbered displays of ``tex`` in order, with printed numbers."""
    tex = strip_comments(tex)
    body_start = tex.find("\\begin{document}")
    token = re.compile(
        r"\\begin\{(subequations|[a-z]+\*?)\}|\\end\{subequations\}"
        r"|\\appendices|\\section\*?\{"
    )
    out: list[Equation] = []
    main = 0  # the equation counter
    appendix = False
    section = 0
    sub: dict | None = None  # {"number": int, "count": int, "label": str}
    pos = body_start
    while True:
        m = token.search(tex, pos)
        if m is None:
            break
        line = tex.count("\n", 0, m.start()) + 1
        word = m.group(0)
        if word == "\\appendices":
            appendix, section = True, 0
            pos = m.end()
            continue
        if word.startswith("\\section"):
            if appendix:
                section += 1
                main = 0
            pos = m.end()
            continue
        if word == "\\end{subequations}":
            sub = None
            pos = m.end()
            continue
        env = m.group(1)
        if env == "subequations":
            main += 1
            after = tex[m.end(): m.end() + 80]
            lab = re.match(r"\s*\\label\{([^}]*)\}", after)
            sub = {"number": main, "count": 0}
            if lab:
                out.append(Equation(_fmt(main, None, appendix, section), lab.group(1),
                                    line, "subequations", "(whole group)"))
            pos = m.end()
            continue
        base = env.rstrip("*")
        if base not in DISPLAY:
            pos = m.end()
            continue
        end = tex.find("\\end{%s}" % env, m.end())
        body = tex[m.end(): end]
        if env.endswith("*"):
            pos = end
            continue
        if base == "alignat":  # skip the column-count argument
            body = re.sub(r"^\s*\{[^}]*\}", "", body)
        rows = [(0, body)] if base in ONE_ENVS else split_rows(body)
        pending = ""  # amsmath keeps a \label of an unnumbered row for the next numbered one
        for off, row in rows:
            if base in ROW_ENVS and ("\\nonumber" in row or "\\notag" in row):
                pending = pending or _label(row)
                continue
            if base in ROW_ENVS and not row.strip():
                # an empty row (a trailing \\ before \end{align}); the paper
                # has none, so say so rather than guess how LaTeX numbers it
                print(f"warning: empty row in {env} at line {line}", file=sys.stderr)
                continue
            rline = line + tex.count("\n", m.end(), m.end() + off)
            if sub is not None:
                letter = string.ascii_lowercase[sub["count"]]
                sub["count"] += 1
                num = _fmt(sub["number"], letter, appendix, section)
            else:
                main += 1
                num = _fmt(main, None, appendix, section)
            out.append(Equation(num, _label(row) or pending, rline, base, _snippet(row)))
            pending = ""
        pos = end
    return out


def _fmt(n: int, letter: str | None, appendix: bool, section: int) -> str:
    head = f"{string.ascii_uppercase[section - 1]}.{n}" if appendix else str(n)
    return head + (letter or "")


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__)
        return 2
    eqs = enumerate_equations(Path(argv[1]).read_text(encoding="utf-8"))
    out = open(argv[2], "w", newline="") if len(argv) > 2 else sys.stdout
    w = csv.writer(out)
    w.writerow(["number", "label", "line", "environment", "snippet"])
    for e in eqs:
        w.writerow([e.number, e.label, e.line, e.environment, e.snippet])
    if out is not sys.stdout:
        out.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
