"""The numbers a reader sees: the paper's lemmas keep the paper's numbers, exercises are
cited by the number their page shows.

sphinx-proof numbers each kind of result (lemma, proposition, ...) in one series
over the whole book, in the order of ``_toc.yml``; sphinx-exercise does the same
for exercises.  So a ``prf:lemma`` in a chapter before the bounds chapter would
shift the paper's Lemma 1 to Lemma 2, and an exercise cited with a title of its
own (``{ref}`course-4 <ex-course-4>```) shows that title instead of its number.
"""
from __future__ import annotations

import re

import yaml

from setups import ROOT

#: the paper's Lemmas 1, 2, 3, in the bounds chapter, in this order
PAPER_LEMMAS = ["lem-z1", "lem-f2", "lem-f4"]

#: pages whose exercise references must show the exercise's number
NUMBERED_CITERS = ["course", "glossary", "exercises", "explore", "errata", "bounds"]


def toc_pages() -> list:
    def walk(node):
        if isinstance(node, dict):
            for key in ("root", "file"):
                if key in node:
                    yield node[key]
            for key in ("parts", "chapters", "sections"):
                for child in node.get(key, []):
                    yield from walk(child)
    return list(walk(yaml.safe_load((ROOT / "_toc.yml").read_text())))


def directives(stem: str, kind: str) -> list:
    """Labels of the ``{kind}`` directives of ``<stem>.md``, in order."""
    text = (ROOT / f"{stem}.md").read_text(encoding="utf-8")
    found = re.findall(r"^(`{3,}|:{3,})\{" + re.escape(kind) + r"\}[^\n]*\n((?::[^\n]*\n)*)",
                       text, flags=re.M)
    labels = []
    for _fence, opts in found:
        m = re.search(r"^:label:\s*(\S+)", opts, re.M)
        labels.append(m.group(1) if m else None)
    return labels


def test_the_paper_lemmas_are_lemmas_1_to_3():
    series = [(stem, lab) for stem in toc_pages() for lab in directives(stem, "prf:lemma")]
    assert [lab for _, lab in series[:3]] == PAPER_LEMMAS, series
    assert {stem for stem, _ in series[:3]} == {"book/bounds"}
    # the bounds chapter's own results are another series, so they cannot shift the lemmas
    assert directives("book/bounds", "prf:lemma") == PAPER_LEMMAS
    assert len(directives("book/bounds", "prf:proposition")) == 4


def test_bounds_headings_name_the_lemma_below_them():
    text = (ROOT / "book" / "bounds.md").read_text(encoding="utf-8")
    for number, label in enumerate(PAPER_LEMMAS, start=1):
        heading = re.search(rf"^## Lemma {number}:[^\n]*\n\n```{{prf:lemma}}[^\n]*\n:label: (\S+)",
                            text, re.M)
        assert heading and heading.group(1) == label, (number, label)
    assert not re.search(r"^## Lemma [4-9]", text, re.M)


def test_exercises_are_cited_by_their_number():
    for stem in NUMBERED_CITERS:
        text = (ROOT / "book" / f"{stem}.md").read_text(encoding="utf-8")
        titled = re.findall(r"\{ref\}`[^`<]+<(ex-[\w-]+)>`", text)
        assert not titled, f"book/{stem}.md cites {titled} with a title: the number would not show"
    course = (ROOT / "book" / "course.md").read_text(encoding="utf-8")
    # and no exercise named by its label's text ("course-4") in the prose
    assert not re.search(r"(?<![\w-])course-\d+\b", re.sub(r"\{ref\}`[^`]*`", "", course))


def test_every_cited_exercise_exists():
    labels = {lab for stem in toc_pages() for lab in directives(stem, "exercise")}
    for stem in NUMBERED_CITERS:
        text = (ROOT / "book" / f"{stem}.md").read_text(encoding="utf-8")
        for lab in re.findall(r"\{ref\}`(ex-[\w-]+)`", text):
            assert lab in labels, f"book/{stem}.md cites {lab}, which is no exercise"
