"""Checkers for the book's coding exercises.

Each checker calls a student's function on random inputs, compares it with
the library's reference and returns a :class:`CheckResult` whose message says
*what* is wrong when something is: a wrong shape, a constant factor that
points at a unit slip (1e6, B, ln 2, 1/2, N ...), a known mistake (log
instead of log2, a missing ``(.)^+``, a coefficient 2 instead of 3 in the
blade-profile term, swapped terms), and the first failing case with its
inputs.

=======================  ==========================================  ===========================
checker                  the student writes                          reference
=======================  ==========================================  ===========================
check_flight_power       ``fn(v, params) -> (N,)`` W, Eq. (11)       :func:`power.flight_power`
check_secrecy_rate       ``fn(zeta, pk, pu, pb, g_ku, g_bu)``        :func:`rates.secrecy_rate`
                         ``-> (N, K)`` bps/Hz
check_sca_step           ``fn(x, x0, H, I)``: the tangent f3 of      :func:`bounds.f3`
                         (P3.1), affine in ``x``
check_see                ``fn(design, params, ue) -> (K,)`` Mbit/J   :func:`metrics.see`
check_best_user_power    ``fn(pu, pb, g_ku, g_bu, pk_max) -> (N,)``  the maximiser of
                         W: the user power that maximises a slot's   :func:`rates.secrecy_rate`
                         secrecy rate                                over ``[0, pk_max]``
=======================  ==========================================  ===========================

Examples
--------
>>> from thzuur_lib import flight_power
>>> check_flight_power(flight_power, verbose=False).passed
True
"""
from __future__ import annotations

import math
import traceback
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import bounds as _bounds
from ..channel import normalised_gain_bs, normalised_gain_users
from ..geometry import random_drop
from ..initial import initial_design
from ..metrics import see as _see
from ..params import Params
from ..power import blade_profile_power, flight_power, induced_power, parasite_power
from ..rates import rate_bs, rate_relay, secrecy_rate

__all__ = ["CheckResult", "check_flight_power", "check_secrecy_rate", "check_sca_step",
           "check_see", "check_best_user_power", "best_user_power_reference", "diagnose"]

_RTOL = 1e-6


@dataclass
class CheckResult:
    """Outcome of a checker.

    Attributes
    ----------
    passed : bool
    message : str
        What was checked, or what is wrong and how to find it.
    case : dict
        The inputs of the first failing case (empty when passed).
    """

    passed: bool
    message: str
    case: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.passed

    def __str__(self) -> str:
        return ("PASSED: " if self.passed else "NOT YET: ") + self.message

    __repr__ = __str__  # what a notebook (and myst-nb's glue) shows

    def _repr_html_(self) -> str:
        import html
        color = "#060" if self.passed else "#a00"
        return (f'<div style="border-left:4px solid {color};padding-left:8px;white-space:pre-wrap">'
                f"<b>{'PASSED' if self.passed else 'NOT YET'}</b>: {html.escape(self.message)}</div>")


# ---------------------------------------------------------------- diagnosis
#: constant factors worth naming: factor (student / reference) -> explanation
_FACTORS = [
    (1e6, "a factor 1e6: a unit slip (Mbit vs bit, or MW vs W)"),
    (1e-6, "a factor 1e-6: a unit slip (bit vs Mbit, or W vs MW)"),
    (1e3, "a factor 1e3: a unit slip (W vs mW, or kbit vs bit)"),
    (1e-3, "a factor 1e-3: a unit slip (kW vs W)"),
    (1e9, "a factor 1e9: a unit slip (GHz vs Hz?)"),
    (1e-9, "a factor 1e-9: a unit slip (Hz vs GHz?)"),
    (math.log(2), "a factor ln 2 = 0.693: natural log (np.log) used where log2 is needed"),
    (1 / math.log(2), "a factor 1/ln 2 = 1.443: log2 used where the natural log is needed"),
    (2.0, "a factor 2: the 1/2 (two phases per slot, or the square root) is missing"),
    (0.5, "a factor 1/2 too many"),
    (-1.0, "the sign is flipped (terms swapped?)"),
    (math.log(10) / math.log(2), "a factor log2(10): log10 used where log2 is needed"),
    (math.log(2) / math.log(10), "a factor log10(2): log10 used where log2 is needed"),
]


def _shape_msg(name: str, got, want: tuple) -> str | None:
    shape = np.shape(got)
    if shape == want:
        return None
    hint = ""
    if shape == want[::-1] and len(want) == 2:
        hint = " (transposed? the convention is (N, K): slots first, users second)"
    elif shape == ():
        hint = " (a scalar: did you sum or average over an axis?)"
    elif len(shape) == len(want) - 1:
        hint = " (an axis is missing: did you reduce with sum/mean/min over one axis?)"
    elif len(shape) == len(want) + 1:
        hint = " (one axis too many: broadcasting (N,) against (N, K) needs [:, None]?)"
    return f"{name} has shape {shape}, expected {want}{hint}"


def diagnose(got, ref, variants: dict | None = None, extra: dict | None = None,
             rtol: float = _RTOL, atol: float = 0.0) -> str | None:
    """Why ``got`` differs from ``ref``; ``None`` if they agree.

    Parameters
    ----------
    got, ref : array_like
        Student's and reference values (same shape already checked).
    variants : dict, optional
        ``{explanation: array}``: known wrong answers; the first that
        matches ``got`` is named.
    extra : dict, optional
        Extra constant factors ``{factor: explanation}`` (e.g. ``B``, ``N``).
    """
    got = np.asarray(got, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if not np.all(np.isfinite(got)):
        bad = np.argwhere(~np.isfinite(got))[0]
        return f"non-finite value (nan/inf) at index {tuple(int(i) for i in bad)}"
    if np.allclose(got, ref, rtol=rtol, atol=atol):
        return None
    for text, arr in (variants or {}).items():
        arr = np.asarray(arr, dtype=float)
        if arr.shape == got.shape and np.allclose(got, arr, rtol=1e-6, atol=atol):
            return text
    mask = np.abs(ref) > 1e-12 * max(1.0, float(np.max(np.abs(ref))))
    if np.any(mask):
        ratio = got[mask] / ref[mask]
        r0 = float(np.median(ratio))
        if np.allclose(ratio, r0, rtol=1e-5) and np.allclose(got[~mask], 0.0, atol=1e-12):
            table = list(_FACTORS) + [(f, t) for f, t in (extra or {}).items()]
            for fac, text in table:
                if math.isclose(r0, fac, rel_tol=1e-5):
                    return text
            return f"off by a constant factor {r0:.6g} (student / reference): a unit or a constant"
    idx = np.unravel_index(int(np.argmax(np.abs(got - ref))), got.shape) if got.ndim else ()
    return (f"values differ; largest difference at index {tuple(int(i) for i in idx)}: "
            f"got {float(got[idx]):.6g}, expected {float(ref[idx]):.6g}")


def _call(fn: Callable, *args):
    try:
        return fn(*args), None
    except Exception as exc:  # report the student's error, not a traceback
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (line {tb[-1].lineno}: {tb[-1].line})" if tb else ""
        return None, f"your function raised {type(exc).__name__}: {exc}{where}"


def _fmt_case(case: dict) -> str:
    parts = []
    for k, v in case.items():
        arr = np.asarray(v)
        if arr.size > 6:
            parts.append(f"{k}: array of shape {arr.shape}, first values "
                         f"{np.array2string(arr.ravel()[:4], precision=4)}")
        elif isinstance(v, Params):
            parts.append(f"{k}: Params(...)")
        else:
            parts.append(f"{k} = {np.array2string(arr, precision=4) if arr.ndim else v!r}")
    return "; ".join(parts)


def _fail(what: str, case: dict, verbose: bool) -> CheckResult:
    msg = f"{what}\n  failing case: {_fmt_case(case)}"
    res = CheckResult(False, msg, case)
    if verbose:
        print(res)
    return res


def _pass(msg: str, verbose: bool) -> CheckResult:
    res = CheckResult(True, msg)
    if verbose:
        print(res)
    return res


def _rng(seed):
    return np.random.default_rng(seed)


# ------------------------------------------------------------ flight power
def _random_params(rng) -> Params:
    return Params().replace(W=float(rng.uniform(10, 40)), Omega=float(rng.uniform(200, 400)),
                            r_rotor=float(rng.uniform(0.2, 0.6)), d0=float(rng.uniform(0.3, 1.0)))


def check_flight_power(student_fn: Callable, n_cases: int = 6, seed: int = 0,
                       verbose: bool = True) -> CheckResult:
    """Check ``student_fn(v, params) -> P_f`` (W, shape ``(N,)``) against Eq. (11).

    ``v`` is an ``(N, 2)`` array of velocities (m/s); the reference is
    :func:`thzuur_lib.flight_power`.  Cases: hovering (``v = 0``), random
    velocities up to ``v_max`` and random airframes (W, Omega, r, d0).
    """
    rng = _rng(seed)
    for case_no in range(n_cases):
        params = Params() if case_no < 2 else _random_params(rng)
        N = int(rng.integers(3, 9))
        if case_no == 0:
            v = np.zeros((N, 2))
        else:
            ang = rng.uniform(0, 2 * np.pi, N)
            speed = rng.uniform(0.5, params.v_max, N)
            v = np.column_stack([speed * np.cos(ang), speed * np.sin(ang)])
        case = {"v (m/s)": v, "params": params}
        got, err = _call(student_fn, v.copy(), params)
        if err:
            return _fail(err, case, verbose)
        ref = flight_power(v, params)
        sm = _shape_msg("the flight power", got, ref.shape)
        if sm:
            return _fail(sm + "; return one power per slot: use the speed ||v[n]|| "
                         "(np.linalg.norm(v, axis=1))", case, verbose)
        V = np.linalg.norm(v, axis=1)
        bp = blade_profile_power(V, params)
        par = parasite_power(V, params)
        ind = induced_power(V, params)
        x = V ** 2 / (2 * params.nu0 ** 2)
        variants = {
            "the blade-profile term uses 2 ||v||^2 / U_tip^2; Eq. (11) has 3 ||v||^2 / (Omega r)^2":
                params.P0 + (bp - params.P0) * 2 / 3 + par + ind,
            "the blade-profile term is missing its speed part 3 ||v||^2 / (Omega r)^2": params.P0 + par + ind,
            "the parasite term lacks the 1/2 of (1/2) d0 rho s A ||v||^3": bp + 2 * par + ind,
            "the parasite term is missing ((1/2) d0 rho s A ||v||^3)": bp + ind,
            "the induced term is missing (Pi (sqrt(1 + V^4/(4 nu0^4)) - V^2/(2 nu0^2))^(1/2))": bp + par,
            "the induced term lacks its outer square root (.)^(1/2)":
                bp + par + params.Pi * (np.sqrt(1 + x ** 2) - x),
            "the induced term has + V^2/(2 nu0^2) instead of - inside the root":
                bp + par + params.Pi * np.sqrt(np.sqrt(1 + x ** 2) + x),
            "the parasite term uses ||v||^2 instead of ||v||^3": bp + par / np.where(V > 0, V, 1) + ind,
            "the blade-profile term uses ||v|| instead of ||v||^2":
                params.P0 * (1 + 3 * V / params.U_tip ** 2) + par + ind,
            "the speed used is a velocity component, not the norm ||v[n]||":
                flight_power(np.abs(v[:, 0]), params),
            "the speed is the squared norm ||v||^2 used as a speed":
                flight_power(V ** 2, params),
        }
        why = diagnose(got, ref, variants)
        if why:
            hint = " (hover case v = 0: P_f must equal P0 + Pi)" if case_no == 0 else ""
            return _fail(f"the flight power is wrong: {why}{hint}", case, verbose)
    return _pass(f"flight power matches Eq. (11) on {n_cases} random cases (hover included, "
                 "3 ||v||^2/U_tip^2 in the blade term, induced term with its square root)", verbose)


# ------------------------------------------------------------ secrecy rate
def _rate_case(rng, N: int, K: int):
    """Random but realistic gains (from random positions), schedule and powers."""
    p = Params().replace(K=K, H=float(rng.uniform(5, 30)))
    ue = random_drop(p, int(rng.integers(0, 10_000)))
    r = rng.uniform(0, p.R2, N)
    a = rng.uniform(0, 2 * np.pi, N)
    q = np.column_stack([r * np.cos(a), r * np.sin(a)])
    g_ku = normalised_gain_users(q, ue, p) * rng.uniform(0.05, 20.0, (N, 1))
    g_bu = normalised_gain_bs(q, p) * rng.uniform(0.05, 20.0, N)
    zeta = np.zeros((N, K))
    zeta[np.arange(N), rng.integers(0, K, N)] = 1.0
    zeta[rng.random(N) < 0.2] = 0.0  # some idle slots
    pk = zeta * rng.uniform(0.01, p.pk_max, (N, K)) + (1 - zeta) * rng.uniform(0, 0.05, (N, K))
    pu = rng.uniform(0.05, p.pu_max, N)
    pb = rng.uniform(0.0, p.pb_max, N)
    pb[rng.random(N) < 0.3] = 0.0  # no jamming: the wiretap rate can win
    return zeta, pk, pu, pb, g_ku, g_bu


def check_secrecy_rate(student_fn: Callable, n_cases: int = 8, seed: int = 1,
                       verbose: bool = True) -> CheckResult:
    """Check ``student_fn(zeta, pk, pu, pb, g_ku, g_bu)`` = 1/2 (R_b - R_u)^+ per slot, bps/Hz.

    Shapes: ``zeta, pk, g_ku`` are ``(N, K)``, ``pu, pb, g_bu`` are ``(N,)``;
    the answer is ``(N, K)`` in bps/Hz (no bandwidth factor).  The reference
    is :func:`thzuur_lib.secrecy_rate`.  The cases include slots where the
    relay's wiretap rate exceeds the BS's rate, so a missing ``(.)^+`` shows.
    """
    rng = _rng(seed)
    B = Params().B_hz
    for case_no in range(n_cases):
        N, K = int(rng.integers(6, 14)), int(rng.integers(2, 5))
        args = _rate_case(rng, N, K)
        zeta, pk, pu, pb, g_ku, g_bu = args
        case = dict(zip(("zeta", "pk (W)", "pu (W)", "pb (W)", "g_ku (1/W)", "g_bu (1/W)"), args))
        got, err = _call(student_fn, *[a.copy() for a in args])
        if err:
            return _fail(err, case, verbose)
        ref = secrecy_rate(*args)
        sm = _shape_msg("the secrecy rate", got, ref.shape)
        if sm:
            return _fail(sm, case, verbose)
        Rb = rate_bs(*args)
        Ru = rate_relay(zeta, pk, pb, g_ku, g_bu)
        ln2 = math.log(2)
        variants = {
            "the (.)^+ is missing: where the relay's rate R_u exceeds R_b the secrecy rate must be 0, "
            "not negative (use np.maximum(., 0))": 0.5 * (Rb - Ru),
            "natural log (np.log) used instead of log2, and the (.)^+ is missing":
                0.5 * (Rb - Ru) * ln2,
            "the terms are swapped: it must be (R_b - R_u)^+, the BS's rate minus the relay's":
                0.5 * np.maximum(Ru - Rb, 0.0),
            "the schedule zeta is missing: an unscheduled user (zeta = 0) has rate 0":
                secrecy_rate(np.ones_like(zeta), pk, pu, pb, g_ku, g_bu),
            "the jamming power p_b is missing from the relay's SNR p_k g_ku / (p_b g_bu + 1)":
                0.5 * np.maximum(Rb - rate_relay(zeta, pk, 0 * pb, g_ku, g_bu), 0.0),
            "the (.)^+ is applied to each rate, not to the difference":
                0.5 * (np.maximum(Rb, 0) - np.maximum(Ru, 0)),
            "natural log (np.log) used where log2 is needed": ref * ln2,
            "the bandwidth B is included: the library's rates are per Hz (bps/Hz)": ref * B,
        }
        why = diagnose(got, ref, variants, extra={B: "a factor B = 1e10: the rate is per Hz here "
                                                     "(bps/Hz), do not multiply by the bandwidth",
                                                  1 / B: "a factor 1/B"})
        if why:
            if case_no == 0 and np.any(Rb < Ru) and "values differ" in why:
                neg = np.argwhere((Rb < Ru) & (zeta > 0))
                if neg.size and not np.allclose(np.asarray(got)[tuple(neg.T)], 0.0):
                    why += " (note: in some scheduled slots R_u > R_b; check the (.)^+)"
            return _fail(f"the secrecy rate is wrong: {why}", case, verbose)
    return _pass(f"secrecy rate matches 1/2 (R_b - R_u)^+ (log2, bps/Hz, (N, K)) on {n_cases} "
                 "random cases, including slots where the relay's rate wins", verbose)


# ------------------------------------------------------------- SCA step (P3.1)
def check_sca_step(student_fn: Callable, n_cases: int = 8, seed: int = 2,
                   verbose: bool = True, check_cvxpy: bool = True) -> CheckResult:
    """Check the SCA surrogate of (P3.1): ``student_fn(x, x0, H, I)`` = f3.

    f3 is the tangent of ``jam(x) = ln(1 + H/(x + I))`` at ``x0``
    (:func:`thzuur_lib.bounds.f3`): equal to ``jam`` at ``x0``, below it
    everywhere (``jam`` is convex), and affine in ``x``, so that with a
    cvxpy variable ``x`` the constraint of (P3.1) stays DCP.  Checked:
    values on random ``(x, x0, H, I)``; tightness at ``x0``; the global
    lower bound; and (``check_cvxpy``) that a ``cvxpy.Variable`` gives an
    affine expression.
    """
    rng = _rng(seed)
    for case_no in range(n_cases):
        n = int(rng.integers(4, 10))
        H = 10 ** rng.uniform(-2, 3, n)
        I = 10 ** rng.uniform(-2, 1, n)
        x0 = rng.uniform(0.0, 2.0, n)
        x = rng.uniform(0.0, 2.0, n)
        case = {"x": x, "x0": x0, "H": H, "I": I}
        got, err = _call(student_fn, x.copy(), x0.copy(), H.copy(), I.copy())
        if err:
            return _fail(err, case, verbose)
        ref = _bounds.f3(x, x0, H, I)
        sm = _shape_msg("f3", got, ref.shape)
        if sm:
            return _fail(sm, case, verbose)
        j0 = _bounds.jam(x0, H, I)
        slope = -H / ((x0 + I) * (x0 + H + I))
        at0, err = _call(student_fn, x0.copy(), x0.copy(), H.copy(), I.copy())
        if err:
            return _fail(err, case, verbose)
        variants = {
            "the slope's sign is flipped: jam is decreasing in x, so the tangent slope "
            "-H/((x0+I)(x0+H+I)) is negative": j0 - slope * (x - x0),
            "the slope lacks the factor (x0 + H + I) in its denominator":
                j0 - H / (x0 + I) * (x - x0),
            "the slope is -H/(x0+I)^2 (derivative of H/(x+I), not of ln(1 + H/(x+I)))":
                j0 - H / (x0 + I) ** 2 * (x - x0),
            "the constant term is jam(x) instead of jam(x0): f3 must be affine in x, "
            "the log is evaluated at the expansion point x0": _bounds.jam(x, H, I) + slope * (x - x0),
            "it returns jam(x) itself, not its tangent at x0 (jam is convex: a cvxpy "
            "constraint needs the affine tangent)": _bounds.jam(x, H, I),
            "log2 used where the natural log is needed (the paper's (P3.1) is in ln)":
                j0 / math.log(2) + slope / math.log(2) * (x - x0),
            "the expansion is in (x0 - x) instead of (x - x0)": j0 + slope * (x0 - x),
            "the constant term is ln(H/(x0+I)) without the 1 +": np.log(H / (x0 + I)) + slope * (x - x0),
        }
        why = diagnose(got, ref, variants, rtol=1e-6, atol=1e-12)
        if why:
            if not np.allclose(at0, j0, rtol=1e-6):
                why += "; also f3(x0) != ln(1 + H/(x0 + I)): the tangent must touch jam at x0"
            return _fail(f"f3 is wrong: {why}", case, verbose)
    # global lower bound on a dense grid (holds for the reference; guards against
    # an implementation that matches only on the sampled points)
    xs = np.linspace(0, 5, 201)
    got, err = _call(student_fn, xs, np.full_like(xs, 0.7), np.full_like(xs, 3.0), np.full_like(xs, 0.4))
    if err:
        return _fail(err, {"x": xs, "x0": 0.7, "H": 3.0, "I": 0.4}, verbose)
    if np.any(np.asarray(got) > _bounds.jam(xs, 3.0, 0.4) + 1e-9):
        return _fail("f3 rises above jam(x) somewhere: it must be a global lower bound",
                     {"x": xs, "x0": 0.7, "H": 3.0, "I": 0.4}, verbose)
    if check_cvxpy:
        try:
            import cvxpy as cp
        except ImportError:  # pragma: no cover
            cp = None
        if cp is not None:
            n = 4
            xv = cp.Variable(n, nonneg=True)
            x0 = np.full(n, 0.5)
            H = np.array([0.5, 1.0, 2.0, 4.0])
            I = np.full(n, 0.3)
            import warnings
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                expr, err = _call(student_fn, xv, x0, H, I)
            matmul = any("matrix multiplication" in str(w.message) for w in caught)
            case = {"x": "cvxpy.Variable(4)", "x0": x0, "H": H, "I": I}
            if err:
                return _fail(err + ". With a cvxpy Variable x, use cvxpy-friendly operations "
                             "(x - x0, cp.multiply(slope, x - x0)); numpy functions such as "
                             "np.log must only see the numbers x0, H, I", case, verbose)
            if not isinstance(expr, cp.Expression):
                return _fail(f"with a cvxpy Variable x your f3 returned {type(expr).__name__}, "
                             "not a cvxpy expression", case, verbose)
            if not expr.is_affine():
                return _fail(f"with a cvxpy Variable x your f3 is {expr.curvature}, not affine: "
                             "x may only appear in the linear term slope * (x - x0)", case, verbose)
            if expr.shape != (n,):
                return _fail(f"with a cvxpy Variable of shape ({n},) f3 has shape {expr.shape}, "
                             f"expected ({n},): use elementwise cp.multiply, not @", case, verbose)
            xv.value = np.array([0.1, 0.9, 1.7, 0.4])
            ref = _bounds.f3(xv.value, x0, H, I)
            if not np.allclose(expr.value, ref, rtol=1e-6):
                msg = ("with a cvxpy Variable x your f3 gives wrong values "
                       f"{np.array2string(np.asarray(expr.value), precision=4)} instead of "
                       f"{np.array2string(ref, precision=4)} at x = {xv.value.tolist()}")
                if matmul:
                    msg += (": numpy_array * cvxpy_expression is a matrix product in cvxpy; "
                            "write cp.multiply(slope, x - x0) for the elementwise product")
                return _fail(msg, case, verbose)
    return _pass(f"f3 matches the tangent of ln(1 + H/(x + I)) at x0 on {n_cases} random cases; "
                 "it touches at x0, stays below everywhere"
                 + (" and is affine for a cvxpy Variable (DCP)" if check_cvxpy else ""), verbose)


# --------------------------------------------------------------------- SEE
def _see_case(rng):
    K = int(rng.integers(2, 4))
    params = Params().replace(K=K, T=10.0, dt=0.4, H=float(rng.uniform(8, 20)))
    ue = random_drop(params, int(rng.integers(0, 10_000)))
    d = initial_design(params)
    N = params.N
    scale = rng.uniform(0.3, 1.0, (N, 1))
    d = d.with_(pk=d.pk * scale, pu=d.pu * rng.uniform(0.5, 1.5, N),
                pb=d.pb * rng.uniform(0.0, 1.5, N))
    return d, params, ue


def check_see(student_fn: Callable, n_cases: int = 4, seed: int = 3,
              verbose: bool = True) -> CheckResult:
    """Check ``student_fn(design, params, ue) -> SEE_k`` (Mbit/J, shape ``(K,)``), Eq. (20).

    ``SEE_k = B ASR_k / mean_n P_f[n] / 1e6`` with the ASR in bps/Hz; the
    reference is :func:`thzuur_lib.see`.
    """
    rng = _rng(seed)
    for _ in range(n_cases):
        d, params, ue = _see_case(rng)
        case = {"design": f"initial design with random powers (N={params.N}, K={params.K})",
                "params": params, "ue (m)": ue}
        got, err = _call(student_fn, d, params, ue)
        if err:
            return _fail(err, case, verbose)
        ref = _see(d, params, ue)
        sm = _shape_msg("SEE", got, ref.shape)
        if sm:
            if np.shape(got) == ():
                sm += "; return SEE per user: the MSEE is its minimum, computed afterwards"
            return _fail(sm, case, verbose)
        N = params.N
        extra = {1 / params.B_hz: "a factor 1/B: the ASR is per Hz; multiply by the bandwidth B",
                 1 / (params.B_hz * 1e-6): "a factor 1e-6/B: the ASR must be multiplied by B and "
                                           "divided by 1e6 (bit -> Mbit)",
                 1.0 / N: "a factor 1/N: the flight power is averaged (mean over slots), not summed",
                 float(N): "a factor N: divide by the average flight power, not the total energy per slot",
                 1 / params.dt: "a factor 1/dt: the denominator is an average power (W), not an energy",
                 params.dt: "a factor dt: use the average power (W), not energy (J) per slot"}
        why = diagnose(got, ref, extra=extra)
        if why:
            return _fail(f"SEE is wrong: {why}", case, verbose)
    return _pass(f"SEE matches Eq. (20) (B ASR_k / mean P_f / 1e6, Mbit/J) on {n_cases} random "
                 "designs", verbose)


# ------------------------------------------------------- best user power
def best_user_power_reference(pu, pb, g_ku, g_bu, pk_max: float, iters: int = 200) -> np.ndarray:
    """The user power in ``[0, pk_max]`` that maximises each slot's secrecy rate, W.

    A golden-section search on ``R_b - R_u`` of :func:`thzuur_lib.rate_bs`
    and :func:`thzuur_lib.rate_relay` for a scheduled user (``zeta = 1``),
    one slot per entry of the ``(N,)`` arrays; the difference is unimodal in
    ``p_k``, and where it is never positive the answer is 0.  It uses no
    closed form, so it checks one.
    """
    pu, pb, g_ku, g_bu = (np.asarray(a, dtype=float) for a in (pu, pb, g_ku, g_bu))

    def gap(p):
        one = np.ones((p.size, 1))
        return (rate_bs(one, p[:, None], pu, pb, g_ku[:, None], g_bu)
                - rate_relay(one, p[:, None], pb, g_ku[:, None], g_bu))[:, 0]

    lo, hi = np.zeros_like(pu), np.full_like(pu, float(pk_max))
    r = (math.sqrt(5) - 1) / 2
    for _ in range(iters):
        a, b = hi - r * (hi - lo), lo + r * (hi - lo)
        left = gap(a) >= gap(b)
        hi, lo = np.where(left, b, hi), np.where(left, lo, a)
    best = 0.5 * (lo + hi)
    ends = np.stack([np.zeros_like(best), best, np.full_like(best, float(pk_max))])
    vals = np.stack([gap(e) for e in ends])
    best = ends[np.argmax(vals, axis=0), np.arange(best.size)]
    return np.where(np.max(vals, axis=0) > 0, best, 0.0)


def check_best_user_power(student_fn: Callable, n_cases: int = 6, seed: int = 4,
                          verbose: bool = True) -> CheckResult:
    """Check ``student_fn(pu, pb, g_ku, g_bu, pk_max) -> p_k`` (W, shape ``(N,)``).

    The answer is, for each slot, the power of a scheduled user in
    ``[0, pk_max]`` that maximises the slot's secrecy rate; 0 where no power
    gives a positive one.  The reference is :func:`best_user_power_reference`
    (a search, no formula).  The cases mix slots whose best power is inside
    the interval, at the peak, and 0 (weak jamming).
    """
    rng = _rng(seed)
    pk_max = Params().pk_max
    for _ in range(n_cases):
        N = int(rng.integers(6, 14))
        _zeta, _pk, pu, pb, g_ku, g_bu = _rate_case(rng, N, 1)
        g_ku = g_ku[:, 0] * 10.0 ** rng.uniform(-1.0, 1.5, N)
        pb = pb * (rng.random(N) > 0.25)   # some slots without jamming: best power 0
        case = {"pu (W)": pu, "pb (W)": pb, "g_ku (1/W)": g_ku, "g_bu (1/W)": g_bu, "pk_max": pk_max}
        got, err = _call(student_fn, pu.copy(), pb.copy(), g_ku.copy(), g_bu.copy(), pk_max)
        if err:
            return _fail(err, case, verbose)
        ref = best_user_power_reference(pu, pb, g_ku, g_bu, pk_max)
        sm = _shape_msg("the best user power", got, ref.shape)
        if sm:
            return _fail(sm, case, verbose)
        u, j = pu * g_bu, pb * g_bu
        c = 1 + u + j
        disc = np.maximum(c ** 2 + (1 + u) * c * (u * j - j - 1), 0.0)
        s_star = (np.sqrt(disc) - c) / (1 + u)
        variants = {
            "not clipped to the peak: the answer must lie in [0, pk_max]":
                np.where(ref > 0, s_star / g_ku, 0.0),
            "s = p_k g_ku returned instead of the power p_k = s / g_ku":
                np.where(ref > 0, np.minimum(s_star, pk_max), 0.0),
            "where u j <= 1 + j no power gives a positive secrecy rate: the answer there is 0, "
            "not the (negative or missing) root":
                np.minimum(s_star / g_ku, pk_max),
            "the power is always the peak pk_max: the secrecy rate falls again beyond its maximum":
                np.full(N, pk_max),
        }
        why = diagnose(got, ref, variants, rtol=1e-5, atol=1e-9 * pk_max)
        if why:
            return _fail(f"the best user power is wrong: {why}", case, verbose)
    return _pass(f"the best user power matches the maximiser of the secrecy rate on {n_cases} "
                 "random cases (inside the interval, at the peak, and 0 without positive "
                 "secrecy)", verbose)
