"""The graded assignment (course/): build it, grade three kinds of submission.

``course/build.py`` turns ``course/assignment1/assignment1.md`` into a
student notebook and an otter-grader autograder (and checks that the
reference solutions earn every point); ``course/grade.py`` grades a folder of
notebooks into a CSV score table.  The submissions below are the student
notebook with its four answer cells filled in: a correct one, a partly wrong
one (three typical mistakes, each caught by a hidden test that calls a
``thzuur_lib.presentation.exercises`` checker), a broken one (every function raises, one
cell does not even parse) and a file that is not a notebook.
"""
from __future__ import annotations

import csv
import importlib
import json
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration  # builds and grades notebooks with otter-grader

pytest.importorskip("otter", reason="otter-grader is not installed (pip install -r requirements.txt)")
pytest.importorskip("jupytext")

COURSE = Path(__file__).resolve().parents[1] / "course"
sys.path.insert(0, str(COURSE))
build = importlib.import_module("build")
grade = importlib.import_module("grade")

CORRECT = {
    "flight_power": '''\
def flight_power(v, params):
    V = np.linalg.norm(v, axis=1)
    x = V**2 / (2 * params.nu0**2)
    return (params.P0 * (1 + 3 * V**2 / params.U_tip**2)
            + 0.5 * params.d0 * params.rho * params.s * params.A * V**3
            + params.Pi * np.sqrt(np.sqrt(1 + x**2) - x))
''',
    "secrecy_rate": '''\
def secrecy_rate(zeta, pk, pu, pb, g_ku, g_bu):
    s = pk * g_ku
    pu, pb, g = pu[:, None], pb[:, None], g_bu[:, None]
    rb = zeta * np.log2(1 + s * pu * g / ((pu + pb) * g + s + 1))
    ru = zeta * np.log2(1 + s / (pb * g + 1))
    return 0.5 * np.maximum(rb - ru, 0)
''',
    "f3": '''\
def f3(x, x0, H, I):
    a = x0 + I
    slope = -H / (a * (a + H))
    if isinstance(x, cp.Expression):
        return np.log(1 + H / a) + cp.multiply(slope, x - x0)
    return np.log(1 + H / a) + slope * (x - x0)
''',
    "see": '''\
def see(design, params, ue):
    return params.B_hz * tl.asr(design, params, ue) / tl.average_flight_power(design.v, params) / 1e6
''',
}

PARTLY_WRONG = dict(CORRECT)
PARTLY_WRONG.update({
    # the coefficient 2 printed in (P4.2): right in hover (public test), wrong in flight
    "flight_power": CORRECT["flight_power"].replace("1 + 3 * V**2", "1 + 2 * V**2"),
    # no (.)^+: right shape and zeros where zeta = 0, negative where the relay wins
    "secrecy_rate": CORRECT["secrecy_rate"].replace("np.maximum(rb - ru, 0)", "(rb - ru)"),
    # numpy * cvxpy is a matrix product: right for arrays, wrong for a cvxpy Variable
    "f3": CORRECT["f3"].replace("cp.multiply(slope, x - x0)", "slope * (x - x0)"),
})
assert all(PARTLY_WRONG[k] != CORRECT[k] for k in ("flight_power", "secrecy_rate", "f3"))

BROKEN = {
    "flight_power": "def flight_power(v, params):\n    raise NotImplementedError('not done yet')\n",
    "secrecy_rate": "def secrecy_rate(zeta, pk, pu, pb, g_ku, g_bu):\n    return zeta @ pk\n",
    "f3": "def f3(x, x0, H, I):\n    return undefined_name\n",
    "see": "def see(design, params, ue):\n    return 1\n",
}
BROKEN["see"] += "\nthis line is not python (\n"  # the whole cell fails: see is undefined


@pytest.fixture(scope="module")
def autograder(tmp_path_factory) -> Path:
    # check=False: the correct submission below is graded with full marks anyway
    return build.build(out=tmp_path_factory.mktemp("assignment1") / "dist", check=False)


def _submission(student_nb: Path, answers: dict, path: Path) -> Path:
    nb = json.loads(student_nb.read_text())
    filled = set()
    for cell in nb["cells"]:
        src = "".join(cell["source"])
        for name, code in answers.items():
            if cell["cell_type"] == "code" and src.startswith(f"def {name}(") and "..." in src:
                cell["source"] = code
                filled.add(name)
    assert filled == set(answers), f"answer cells not found: {set(answers) - filled}"
    path.write_text(json.dumps(nb))
    return path


@pytest.fixture(scope="module")
def graded(autograder, tmp_path_factory):
    student = autograder.parent / "student" / "assignment1.ipynb"
    subs = tmp_path_factory.mktemp("submissions")
    _submission(student, CORRECT, subs / "alice.ipynb")
    _submission(student, PARTLY_WRONG, subs / "bob.ipynb")
    _submission(student, BROKEN, subs / "carol.ipynb")
    (subs / "dave.ipynb").write_text("this is not a notebook")
    out = subs.parent / "scores.csv"
    assert grade.main([str(subs), "--out", str(out), "--autograder", str(autograder), "--jobs", "2"]) == 0
    with open(out, newline="") as f:
        return {r["submission"]: r for r in csv.DictReader(f)}


def test_build_hides_solutions_and_hidden_tests(autograder):
    nb = json.loads((autograder.parent / "student" / "assignment1.ipynb").read_text())
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    answers = [c for c in code if c.startswith("def ")]
    assert len(answers) == 4 and all(c.rstrip().endswith("...") for c in answers), answers
    assert not any("BEGIN SOLUTION" in c or "const = np.log1p" in c for c in code)
    tests = nb["metadata"]["otter"]["tests"]      # the public tests travel with the notebook
    assert sorted(tests) == ["q1", "q2", "q3", "q4"] and "test_q1_hover" in tests["q1"]
    assert not any("exercises" in t or "hidden=True" in t for t in tests.values())
    assert grade.questions(autograder) == {"q1": 3.0, "q2": 4.0, "q3": 4.0, "q4": 3.0}


def test_correct_submission_earns_every_point(graded):
    r = graded["alice.ipynb"]
    assert (r["q1"], r["q2"], r["q3"], r["q4"], r["total"], r["possible"]) == ("3", "4", "4", "3", "14", "14")
    assert r["status"] == "graded" and r["feedback"] == ""


def test_partly_wrong_submission_gets_partial_credit_and_the_checkers_messages(graded):
    r = graded["bob.ipynb"]
    # public tests pass (1 point each); hidden checkers catch q1, q2 and the cvxpy part of q3
    assert (r["q1"], r["q2"], r["q3"], r["q4"], r["total"]) == ("1", "1", "3", "3", "8")
    assert r["status"] == "graded"
    fb = r["feedback"]
    assert "q1: the flight power is wrong: the blade-profile term uses 2 ||v||^2" in fb
    assert "q2: the secrecy rate is wrong: the (.)^+ is missing" in fb
    assert "q3: with a cvxpy Variable x" in fb and "q4:" not in fb


def test_broken_submission_scores_zero_and_says_why(graded):
    r = graded["carol.ipynb"]
    assert r["total"] == "0" and r["possible"] == "14" and r["status"] == "graded"
    assert "q1: your function raised NotImplementedError: not done yet" in r["feedback"]
    assert "q3: your function raised NameError" in r["feedback"]
    assert "q4: your function raised TypeError: 'NoneType' object is not callable" in r["feedback"]


def test_a_file_that_is_not_a_notebook_is_a_row_not_a_crash(graded):
    r = graded["dave.ipynb"]
    assert r["status"] == "error" and r["total"] == "0" and r["possible"] == "14"
    assert r["feedback"]


def test_timeout_ends_the_notebook_and_its_kernel(autograder, tmp_path):
    student = autograder.parent / "student" / "assignment1.ipynb"
    slow = dict(CORRECT, see=CORRECT["see"] + "\nimport time\ntime.sleep(120)\n")
    _submission(student, slow, tmp_path / "slow.ipynb")
    t0 = time.monotonic()
    (row,) = grade.grade_folder(tmp_path, autograder, timeout=5)
    assert row.status == "timeout" and row.total == 0 and row.feedback == ["not finished after 5 s"]
    assert time.monotonic() - t0 < 30
