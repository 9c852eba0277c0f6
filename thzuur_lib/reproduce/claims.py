"""The claims Section IV of the paper makes about Figs. 2 to 10, checked on our runs.

Each claim is one sentence of the paper's discussion turned into a rule
that reads the runs of one figure and returns a verdict: ``"holds"``,
``"partly"`` or ``"does not hold"``, with the numbers that decide it.
Everything here is a pure function of the run dicts that
:func:`thzuur_lib.reproduce.reproduce` collects (``results``: figure name ->
list of ``(labels, run)``), so the verdicts change whenever the data do and
can be tested on hand-made runs.  The tolerances that make the paper's
words precise (:data:`NOISE`, :data:`SLIGHT`, :data:`ABOUT`) and the rule
that a claim about several schemes takes the weakest scheme's verdict are in
:mod:`~thzuur_lib.reproduce.verdicts`; the checks in
:mod:`~thzuur_lib.reproduce.checks_setup` (Figs. 2 and 4),
:mod:`~thzuur_lib.reproduce.checks_designs` (Figs. 3, 5 and 6) and
:mod:`~thzuur_lib.reproduce.checks_sweeps` (Figs. 7 to 10), each registered
with its claim's words (:mod:`~thzuur_lib.reproduce.claim_registry`).

A claim whose figure has no runs in ``results`` (for instance the T sweep
under the second reading of C3, which the build does not run) is left out.
"""
from __future__ import annotations

# The check modules register their claims on import (``@claim`` above each check).
from . import checks_designs, checks_setup, checks_sweeps  # noqa: F401
from .claim_registry import Claim, registered
from .verdicts import ABOUT, NOISE, SLIGHT, VERDICTS

__all__ = ["NOISE", "SLIGHT", "ABOUT", "VERDICTS", "Claim", "CLAIMS", "evaluate_claims",
           "claims_table"]

#: Every claim, by figure: a :class:`Claim` (id, figure, text, rule, check) each.
CLAIMS = registered()


def evaluate_claims(results: dict, c3_mode: str = "per-user") -> list:
    """Verdicts of :data:`CLAIMS` on ``results`` (figure -> ``[(labels, run), ...]``).

    Returns a list of dicts with ``id``, ``figure``, ``claim``, ``rule``,
    ``verdict`` (one of :data:`VERDICTS`), ``numbers`` (what decided it),
    ``evidence`` (the same in one sentence) and ``c3_mode``; claims whose
    runs are absent from ``results`` are left out.
    """
    out = []
    for c in CLAIMS:
        got = c.check(results)
        if got is None:
            continue
        verdict, numbers, note = got
        if verdict not in VERDICTS:
            raise ValueError(f"claim {c.id} returned verdict {verdict!r}")
        out.append({"id": c.id, "figure": c.figure, "claim": c.text, "rule": c.rule,
                    "verdict": verdict, "numbers": numbers, "evidence": note,
                    "c3_mode": c3_mode})
    return out


def claims_table(claims: list, figure: str | None = None) -> str:
    """A Markdown table of claims (one figure, or all), both readings side by side."""
    rows: dict = {}
    modes = list(dict.fromkeys(c["c3_mode"] for c in claims))
    for c in claims:
        if figure is None or c["figure"] == figure:
            rows.setdefault(c["id"], {"claim": c["claim"]})[c["c3_mode"]] = c
    head = "| claim | " + " | ".join(f"C3 {m}" for m in modes) + " |"
    lines = [head, "|---|" + "---|" * len(modes)]
    for cid, row in rows.items():
        cells = []
        for m in modes:
            c = row.get(m)
            cells.append("not run" if c is None else f"**{c['verdict']}**: {c['evidence']}")
        lines.append(f"| {row['claim']} | " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return "\n".join(lines)
