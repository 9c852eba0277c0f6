"""Write ``_config_student.yml``, the student edition's book configuration, from ``_config.yml``.

A project tool, not part of the library: run it from the repository root,

    python tools/student_config.py          # writes _config_student.yml

and build the student edition with
``jupyter-book build . --config _config_student.yml --path-output _build_student``.
``tests/test_exercises.py`` checks that the committed file is up to date.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

_STUDENT_HEADER = """\
# Student edition: _config.yml without the exercises' solutions.  GENERATED from
# _config.yml by `python tools/student_config.py`; do not edit.
# Build:  jupyter-book build . --config _config_student.yml --path-output _build_student
"""


def student_config(book_config: str) -> str:
    """The text of ``_config_student.yml`` from the text of ``_config.yml``.

    Three changes, each marked ``# student``: the title gets "(student
    edition)", the execution cache is the main build's
    (``_build/.jupyter_cache``, so nothing is executed twice), and
    sphinx-exercise's ``hide_solutions: true`` drops every solution.
    """
    s = book_config
    s, n1 = re.subn(r'^title:\s*"?(.*?)"?\s*$', lambda m: f'title: "{m.group(1)} (student edition)"  # student',
                    s, count=1, flags=re.M)
    s, n2 = re.subn(r"^(  execute_notebooks: .*)$",
                    r"\1\n  cache: _build/.jupyter_cache  # student: reuse the main build's executions",
                    s, count=1, flags=re.M)
    s, n3 = re.subn(r"^(  config:)$", r"\1\n    hide_solutions: true  # student: no solutions",
                    s, count=1, flags=re.M)
    if (n1, n2, n3) != (1, 1, 1):
        raise ValueError("_config.yml lacks a title, execute.execute_notebooks or sphinx.config")
    return _STUDENT_HEADER + s


def main(argv=None) -> int:
    """Write ``_config_student.yml`` beside ``_config.yml`` (the repository root by default)."""
    root = Path(argv[0]) if argv else Path(__file__).resolve().parent.parent
    (root / "_config_student.yml").write_text(student_config((root / "_config.yml").read_text()))
    print(f"wrote {root / '_config_student.yml'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
