"""The printed equation numbers: the enumerator, the saved table, and the book's citations."""
from __future__ import annotations

import csv
import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "book" / "paper_equations.csv"
PAPER = Path("/work/shared/paper/thz-uur-msee.tex")
LABEL_KEYS = r"\((45c|36c|19b|rk_ub|prop_cvx)\)|Eq\. \((Z2_approx|convergence)\)"


def _tool():
    spec = importlib.util.spec_from_file_location("paper_equations", ROOT / "tools" / "paper_equations.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def _table() -> list[dict]:
    with open(CSV, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


SAMPLE = r"""
\begin{document}
\begin{align}\label{one} a = b \end{align}
\begin{equation*} x \end{equation*}
\[ y \]
\begin{align}\label{two}
 c &= d \nonumber\\
 &= e, \\
 f &= g \notag \\
 h &= \begin{bmatrix} 1 \\ 2 \end{bmatrix}\label{four}
\end{align}
\begin{subequations}\label{grp}
\begin{align}
 (\mathrm{P}) & \max \nonumber\\
 \text{s.t.}~ \begin{split} u &\le v \\ &\le w \end{split} \label{sa}\\
 & z \le 1 \label{sb}
\end{align}
\end{subequations}
\begin{equation} k \label{five} \end{equation}
\begin{align*} m \\ n \end{align*}
\appendices
\numberwithin{equation}{section}
\section{First}
\begin{align} p \\ q \label{aq} \end{align}
\section{Second}
\begin{align} r \end{align}
\end{document}
"""


def test_enumerator_follows_latex_rules():
    eqs = _tool().enumerate_equations(SAMPLE)
    got = [(e.number, e.label) for e in eqs]
    assert got == [
        ("1", "one"),
        ("2", "two"),       # the label of an unnumbered row goes to the next numbered row
        ("3", "four"),      # \\ inside bmatrix does not end the row
        ("4", "grp"),       # the subequations group itself
        ("4a", "sa"),       # \\ inside split does not end the row
        ("4b", "sb"),
        ("5", "five"),
        ("A.1", ""),
        ("A.2", "aq"),
        ("B.1", ""),
    ]


def test_saved_table_has_the_printed_anchors():
    by_label = {r["label"]: r["number"] for r in _table() if r["label"]}
    # the anchors (R_u, ASR, SEE) and the label keys the book used to cite
    assert by_label["huk"] == "1"
    assert by_label["flightpow"] == "11"
    assert by_label["ave_rsec"] == "18"
    assert by_label["asr_k"] == "19"
    assert by_label["see_k"] == "20"
    assert by_label["19b"] == "22b"
    assert by_label["Z2_approx"] == "23"
    assert by_label["prop_cvx"] == "42"
    assert by_label["36c"] == "43c"
    assert by_label["rk_ub"] == "43e"
    assert by_label["45c"] == "48c"
    assert by_label["convergence"] == "52"
    numbers = [r["number"] for r in _table() if r["environment"] != "subequations"]
    assert len(numbers) == len(set(numbers))


@pytest.mark.skipif(not PAPER.exists(), reason="the paper's LaTeX source is not on this machine")
def test_saved_table_matches_the_source():
    eqs = _tool().enumerate_equations(PAPER.read_text(encoding="utf-8"))
    saved = [(r["number"], r["label"], r["line"]) for r in _table()]
    assert saved == [(e.number, e.label, str(e.line)) for e in eqs]


def _book_and_lib_text():
    files = sorted((ROOT / "book").glob("*.md")) + sorted((ROOT / "thzuur_lib").rglob("*.py"))
    return {f: f.read_text(encoding="utf-8") for f in files}


def test_book_cites_no_label_keys():
    keys = {r["label"] for r in _table() if r["label"]}
    any_key = re.compile(r"\((%s)\)" % "|".join(sorted(map(re.escape, keys), key=len, reverse=True)))
    for f, text in _book_and_lib_text().items():
        if f.parent == ROOT / "book":
            assert not re.search(LABEL_KEYS, text), f"{f.name} cites a LaTeX label key"
        m = any_key.search(text)
        assert m is None, f"{f.name} cites the LaTeX label key {m.group(0)}; cite the printed number"


def test_every_cited_equation_number_exists():
    printed = {r["number"] for r in _table()}
    cite = re.compile(r"Eqs?\. \((\d{1,2}[a-f]?|[AB]\.\d)\)")
    for f, text in _book_and_lib_text().items():
        for m in cite.finditer(text):
            assert m.group(1) in printed, f"{f.name}: Eq. ({m.group(1)}) is not a printed number"
