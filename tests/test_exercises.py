"""The exercise checkers accept the references and name the mistakes in wrong answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

import thzuur_lib as tl
from thzuur_lib import bounds
from thzuur_lib.presentation import exercises as ex
from thzuur_lib.rates import snr_bs, snr_relay


# --------------------------------------------------------------- references
def test_references_pass(capsys):
    assert ex.check_flight_power(tl.flight_power).passed
    assert ex.check_secrecy_rate(tl.secrecy_rate).passed
    assert ex.check_sca_step(bounds.f3).passed
    assert ex.check_see(tl.see).passed
    out = capsys.readouterr().out
    assert out.count("PASSED") == 4  # verbose by default


def test_result_object():
    r = ex.check_flight_power(tl.flight_power, verbose=False)
    assert bool(r) and r.case == {} and "PASSED" in r._repr_html_()
    r = ex.check_flight_power(lambda v, p: tl.flight_power(v, p) / 1e3, verbose=False)
    assert not r and "NOT YET" in str(r) and "v (m/s)" in r.case and "failing case" in r.message


# ------------------------------------------------------------- flight power
def _fp_coef2(v, p):
    V = np.linalg.norm(v, axis=1)
    return p.P0 * (1 + 2 * V ** 2 / p.U_tip ** 2) + tl.parasite_power(V, p) + tl.induced_power(V, p)


def _fp_no_root(v, p):
    V = np.linalg.norm(v, axis=1)
    x = V ** 2 / (2 * p.nu0 ** 2)
    return tl.blade_profile_power(V, p) + tl.parasite_power(V, p) + p.Pi * (np.sqrt(1 + x ** 2) - x)


def _fp_no_half(v, p):
    V = np.linalg.norm(v, axis=1)
    return tl.blade_profile_power(V, p) + 2 * tl.parasite_power(V, p) + tl.induced_power(V, p)


@pytest.mark.parametrize("fn, words", [
    (_fp_coef2, "2 ||v||^2"),
    (_fp_no_root, "outer square root"),
    (_fp_no_half, "lacks the 1/2"),
    (lambda v, p: tl.flight_power(v, p) / 1e3, "1e-3"),
    (lambda v, p: tl.flight_power(v, p)[:, None], "shape (N"),  # wrong shape
    (lambda v, p: tl.flight_power(v[:, 0], p), "velocity component"),
    (lambda v, p: float(np.mean(tl.flight_power(v, p))), "a scalar"),
    (lambda v, p: v.speed, "raised AttributeError"),
])
def test_flight_power_mistakes(fn, words):
    r = ex.check_flight_power(fn, verbose=False)
    assert not r.passed
    assert words.replace("shape (N", "shape (") in r.message, r.message


# ------------------------------------------------------------ secrecy rate
def _sr(z, pk, pu, pb, gk, gb, log=np.log2, plus=True, half=0.5):
    d = z * (log(1 + snr_bs(pk, pu, pb, gk, gb)) - log(1 + snr_relay(pk, pb, gk, gb)))
    return half * (np.maximum(d, 0) if plus else d)


@pytest.mark.parametrize("fn, words", [
    (lambda *a: _sr(*a, log=np.log), "natural log"),
    (lambda *a: _sr(*a, half=1.0), "1/2"),
    (lambda *a: _sr(*a, plus=False), "(.)^+ is missing"),
    (lambda *a: tl.secrecy_rate(*a).T, "transposed"),
    (lambda *a: tl.secrecy_rate(*a).mean(axis=0), "an axis is missing"),
    (lambda *a: tl.secrecy_rate(*a) * 1e10, "bandwidth"),
    (lambda z, pk, pu, pb, gk, gb: tl.secrecy_rate(np.ones_like(z), pk, pu, pb, gk, gb), "schedule zeta"),
    (lambda z, pk, pu, pb, gk, gb: 0.5 * np.maximum(
        tl.rate_relay(z, pk, pb, gk, gb) - tl.rate_bs(z, pk, pu, pb, gk, gb), 0), "swapped"),
])
def test_secrecy_rate_mistakes(fn, words):
    r = ex.check_secrecy_rate(fn, verbose=False)
    assert not r.passed
    assert words in r.message, r.message
    assert "failing case" in r.message and "g_ku" in r.message  # the inputs are shown


def test_secrecy_cases_exercise_the_plus():
    # the checker's random cases must contain slots where the relay wins
    rng = np.random.default_rng(1)
    seen = False
    for _ in range(3):
        a = ex._rate_case(rng, 10, 3)
        z = a[0]
        seen |= bool(np.any((tl.rate_bs(*a) < tl.rate_relay(z, a[1], a[3], a[4], a[5])) & (z > 0)))
    assert seen


# ----------------------------------------------------------------- f3 (P3.1)
def _f3_np_product(x, x0, H, I):
    # numpy array * cvxpy expression is a matrix product in cvxpy
    return np.log1p(H / (x0 + I)) - H / ((x0 + I) * (x0 + H + I)) * (x - x0)


@pytest.mark.parametrize("fn, words", [
    (lambda x, x0, H, I: bounds.jam(x0, H, I) + H / ((x0 + I) * (x0 + H + I)) * (x - x0), "sign"),
    (lambda x, x0, H, I: bounds.jam(x0, H, I) - H / (x0 + I) * (x - x0), "(x0 + H + I)"),
    (lambda x, x0, H, I: bounds.jam(x, H, I), "not its tangent"),
    (lambda x, x0, H, I: bounds.f3(x, x0, H, I) / math.log(2), "log2"),
    (lambda x, x0, H, I: bounds.f3(x, x0, H, I)[:-1], "shape"),
    (_f3_np_product, "cp.multiply"),
])
def test_sca_step_mistakes(fn, words):
    r = ex.check_sca_step(fn, verbose=False)
    assert not r.passed
    assert words in r.message, r.message


def test_sca_step_nonaffine_for_cvxpy():
    import cvxpy as cp

    def f3_log(x, x0, H, I):  # right numbers, but not affine for a cvxpy Variable
        if isinstance(x, cp.Expression):
            return cp.log(1 + x) * 0 + bounds.f3(x, x0, H, I) + cp.square(x - x0) * 0 + cp.square(x)
        return bounds.f3(x, x0, H, I)

    r = ex.check_sca_step(f3_log, verbose=False)
    assert not r.passed and "not affine" in r.message


# --------------------------------------------------------------------- SEE
@pytest.mark.parametrize("fn, words", [
    (lambda d, p, ue: tl.asr(d, p, ue) / tl.afpc(d, p) / 1e6, "multiply by the bandwidth"),
    (lambda d, p, ue: p.B_hz * tl.asr(d, p, ue) / tl.afpc(d, p), "1e6"),
    (lambda d, p, ue: p.B_hz * tl.asr(d, p, ue) / np.sum(tl.flight_power(d.v, p)) / 1e6, "1/N"),
    (lambda d, p, ue: tl.msee(d, p, ue), "MSEE is its minimum"),
])
def test_see_mistakes(fn, words):
    r = ex.check_see(fn, n_cases=2, verbose=False)
    assert not r.passed
    assert words in r.message, r.message


# --------------------------------------------------------- best user power
def _best_power(pu, pb, g_ku, g_bu, pk_max, clip=True, zero=True, as_s=False):
    """The closed form of the exercise, with switches for the usual mistakes."""
    u, j = pu * g_bu, pb * g_bu
    c = 1 + u + j
    q0 = u * j - j - 1
    s = c / (1 + u) * (np.sqrt(np.maximum(1 + (1 + u) * (np.maximum(q0, 0) if zero else q0) / c,
                                          0)) - 1)
    p = s if as_s else s / g_ku
    return np.minimum(p, pk_max) if clip else np.where(q0 > 0, p, 0.0)


def test_best_user_power_reference_is_the_secrecy_rate_maximiser():
    rng = np.random.default_rng(5)
    pu, pb = rng.uniform(0.05, 1.6, 50), rng.uniform(0.0, 2.0, 50)
    g_ku, g_bu = 10 ** rng.uniform(3, 6, 50), 10 ** rng.uniform(2, 4, 50)
    best = ex.best_user_power_reference(pu, pb, g_ku, g_bu, 0.4)
    grid = np.linspace(0, 0.4, 4001)
    for n in range(50):
        rate = tl.secrecy_rate(np.ones((grid.size, 1)), grid[:, None], np.full(grid.size, pu[n]),
                               np.full(grid.size, pb[n]), np.full((grid.size, 1), g_ku[n]),
                               np.full(grid.size, g_bu[n]))[:, 0]
        at_best = tl.secrecy_rate(np.ones((1, 1)), np.array([[best[n]]]), pu[n:n + 1],
                                  pb[n:n + 1], np.array([[g_ku[n]]]), g_bu[n:n + 1])[0, 0]
        assert at_best >= rate.max() - 1e-12          # no grid point does better
        if rate.max() == 0:
            assert best[n] == 0.0                     # no positive secrecy: send nothing
    assert np.allclose(best, _best_power(pu, pb, g_ku, g_bu, 0.4), rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("kw, words", [
    ({"clip": False}, "not clipped to the peak"),
    ({"as_s": True}, "s = p_k g_ku returned"),
    ({"zero": False}, "the answer there is 0"),
])
def test_best_user_power_mistakes(kw, words):
    assert ex.check_best_user_power(_best_power, verbose=False).passed
    r = ex.check_best_user_power(lambda *a: _best_power(*a, **kw), verbose=False)
    assert not r.passed
    assert words in r.message, r.message
    r = ex.check_best_user_power(lambda pu, pb, g_ku, g_bu, pk_max: np.full(pu.size, pk_max),
                                 verbose=False)
    assert not r.passed and "always the peak" in r.message


def test_diagnose_generic():
    assert ex.diagnose([1.0, 2.0], [1.0, 2.0]) is None
    assert "nan" in ex.diagnose([np.nan, 1.0], [1.0, 1.0])
    assert "constant factor 3.5" in ex.diagnose([3.5, 7.0], [1.0, 2.0])
    assert "largest difference at index (1,)" in ex.diagnose([1.0, 5.0], [1.0, 2.0])


# ------------------------------------------------------- student edition
def test_student_config_is_the_book_config_without_solutions(tool):
    """_config_student.yml is generated from _config.yml: hide_solutions, shared cache, title."""
    import yaml
    from setups import ROOT as root

    text = (root / "_config.yml").read_text()
    student_text = (root / "_config_student.yml").read_text()
    assert student_text == tool("student_config").student_config(text), (
        "_config_student.yml is out of date: run `python tools/student_config.py`")
    book, student = yaml.safe_load(text), yaml.safe_load(student_text)
    assert student["sphinx"]["config"].pop("hide_solutions") is True
    assert student["execute"].pop("cache") == "_build/.jupyter_cache"
    assert student.pop("title") == book.pop("title") + " (student edition)"
    assert student == book


def test_course_solutions_show_the_executed_code():
    """In book/exercises.md, each hidden solution cell runs exactly the code its solution shows."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "book" / "exercises.md").read_text()
    cells = re.findall(r"# solution of (ex-course-[\w-]+): executed here.*?\n(.*?)```\n", text, re.S)
    assert len(cells) >= 9
    for label, code in cells:
        sol = text[text.index("````{solution} " + label):]
        sol = sol[:sol.index("\n````\n") + 1]
        shown = "\n".join(re.findall(r"```python\n(.*?)```\n", sol, re.S))
        ran = "\n".join(ln for ln in code.splitlines() if not ln.startswith("glue("))
        shown = "\n".join(ln for ln in shown.splitlines() if ln != "plt.show()")
        norm = lambda t: [ln for ln in t.splitlines() if ln.strip()]  # noqa: E731
        assert norm(ran) == norm(shown), f"{label}: the solution shows other code than it runs"
