"""System parameters of the THz untrusted-UAV-relay model (the paper's Table 1).

One frozen dataclass, :class:`Params`, holds every row of Table 1 of
Mamaghani and Hong (2022) with its unit.  Derived constants (``P0``, ``Pi``,
``nu0``, ``N0``, ``N``, ``beta0``) are properties computed from the physical
inputs, never typed in.

Two choices deserve a word:

* ``beta0``.  The text defines the reference gain as ``(c / 4 pi f)^2``,
  which is about -90.5 dB at f = 0.8 THz, but Table 1 prints -71 dB, and the
  paper's figures (MSEE of tens of Mbit/J) only come out with the table's
  value.  The default is therefore ``beta0_mode="table"`` (-71 dB);
  ``beta0_mode="formula"`` derives it from ``f``.
* ``c3_mode``.  C3 as printed sums the users' power over k against a single
  ``p_k^ave``; the paper's results fit one budget per user, the default
  (``c3_mode="sum"`` gives the printed reading).
* ``A``.  Table 1 gives the rotor disk area as 0.503 m^2 (pi r^2 = 0.5027 m^2
  rounded).  The printed ``P0 = 79.856 W`` and ``Pi = 88.63 W`` follow from
  the rounded value, so ``A`` is an input that defaults to 0.503 m^2; set
  ``A=0.50265`` (or any value) to change it.

Every input is checked when a :class:`Params` is made, before anything is
computed: a real number (not a string, not a boolean), finite, inside the
wide physical range of :data:`RANGES`, and small enough for this machine's
memory (:func:`check_size`: N slots and K users need about
N (256 + 64 K) KiB).
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import os
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

__all__ = ["Params", "C13_MODES", "C3_MODES", "BETA0_MODES", "SPEED_OF_LIGHT", "RANGES",
           "machine_memory_bytes", "run_memory_bytes", "check_size"]

SPEED_OF_LIGHT = 299_792_458.0  # m/s
C13_MODES = ("per-slot", "physical")
C3_MODES = ("sum", "per-user")
BETA0_MODES = ("table", "formula")


def _db_to_lin(db: float) -> float:
    return 10.0 ** (db / 10.0)


#: The range ``(low, high)`` (both included) of every numeric input, in its unit.  Wide
#: on purpose: they refuse what no UAV, radio or atmosphere has (and what would overflow
#: the model's formulas), nothing a study could want.  Thermal noise at 290 K is
#: -174 dBm/Hz (Table 1: -196); a reference gain at 1 m is below 0 dB; THz absorption
#: stays below 1 1/m even in humid air; eps1 and eps2 are relative tolerances.  ``K``
#: (an integer >= 1) and the number of slots N = T / dt are bounded by the machine's
#: memory instead (:func:`check_size`).
RANGES = {
    "sigma2_dbm_hz": (-250.0, -100.0), "f_hz": (1e9, 1e14), "B_hz": (1.0, 1e13),
    "beta0_db": (-200.0, 0.0), "a_f": (0.0, 1.0),
    "pk_ave": (1e-6, 1e3), "pk_max": (1e-6, 1e3), "pu_ave": (1e-6, 1e3),
    "pu_max": (1e-6, 1e3), "pb_ave": (1e-6, 1e3), "pb_max": (1e-6, 1e3),
    "H": (1e-3, 1e4), "R1": (0.0, 1e6), "R2": (1e-3, 1e6), "P_lim": (1e-3, 1e6),
    "v_max": (1e-3, 1e3), "a_max": (1e-3, 1e4), "Omega": (1e-3, 1e5), "r_rotor": (1e-3, 100.0),
    "rho": (1e-3, 100.0), "s": (1e-4, 1.0), "A": (1e-4, 1e4), "d0": (1e-4, 100.0),
    "delta": (1e-4, 1.0), "k_i": (0.0, 100.0), "W": (1e-3, 1e7), "T": (1e-6, 1e9),
    "dt": (1e-9, 1e4), "eps1": (1e-12, 0.5), "eps2": (1e-12, 0.5),
}
#: Bound on each coordinate of q_I and q_b, m.
COORD_LIMIT = 1e6

#: Memory of one run (measured: peak RSS of an MSEE-Seq pass over the four blocks,
#: 2026-12-16, N from 100 to 400 and K from 5 to 20: 54 to 64 KiB per slot and user at
#: K = 5, 28 at K = 20), bounded by N (KIB_PER_SLOT + KIB_PER_SLOT_USER K) KiB.
KIB_PER_SLOT, KIB_PER_SLOT_USER = 256, 64
#: The share of the machine's memory one run may need.
MEMORY_SHARE = 0.5


def machine_memory_bytes() -> int:
    """This machine's physical memory, bytes (8 GiB when the system does not say)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return 8 * 2 ** 30


def run_memory_bytes(N: int, K: int) -> int:
    """About the most memory one run needs with N slots and K users, bytes."""
    return int(N) * (KIB_PER_SLOT + KIB_PER_SLOT_USER * int(K)) * 1024


def _big(n: int) -> str:
    """An integer of any size, written out up to 12 digits, in 3-digit scientific form above."""
    digits = str(int(n))
    if len(digits) <= 12:
        return digits
    return f"{digits[0]}.{digits[1:3]}e+{len(digits) - 1:02d}"


def _gib(n_bytes: int) -> str:
    """``n_bytes`` in GiB, 3 significant digits, for integers of any size."""
    try:
        return f"{n_bytes / 2 ** 30:.3g}"
    except OverflowError:
        digits = str(n_bytes // 2 ** 30)
        return f"{digits[0]}.{digits[1:3]}e+{len(digits) - 1:02d}"


def check_size(N: int, K: int, T=None, dt=None) -> None:
    """``ValueError`` when N slots and K users need more than half this machine's memory.

    The message gives the numbers: the memory needed (:func:`run_memory_bytes`),
    the machine's (:func:`machine_memory_bytes`), and the largest N (for this
    K) and K (for this N) that fit.
    """
    mem = machine_memory_bytes()
    cap = int(MEMORY_SHARE * mem)
    need = run_memory_bytes(N, K)
    if need <= cap:
        return
    per_slot = (KIB_PER_SLOT + KIB_PER_SLOT_USER * int(K)) * 1024
    n_max = cap // per_slot
    k_max = (cap // (int(N) * 1024) - KIB_PER_SLOT) // KIB_PER_SLOT_USER
    slots = f"N = {_big(N)} slots" + (f" (T = {T!r} s / dt = {dt!r} s)" if T is not None else "")
    fixes = []
    if n_max >= 2:
        fixes.append(f"at most N = {n_max} slots with K = {_big(K)} (lower T or raise dt)")
    if k_max >= 1:
        fixes.append(f"at most K = {k_max} users with N = {_big(N)}")
    raise ValueError(
        f"{slots} and K = {_big(K)} users need about {_gib(need)} GiB (N (256 + 64 K) KiB), more "
        f"than half of this machine's {mem / 2 ** 30:.1f} GiB of memory: "
        + (" or ".join(fixes) if fixes else "lower N and K"))


class _Unreadable(Exception):
    """A value of ``with_strings`` that reads as a number but cannot be this parameter."""


def _is_number(val) -> bool:
    """A real number, not a string and not a boolean."""
    return isinstance(val, numbers.Real) and not isinstance(val, (bool, np.bool_))


@dataclass(frozen=True)
class Params:
    """Every row of the paper's Table 1, with units.

    Parameters
    ----------
    sigma2_dbm_hz : float
        Noise power spectral density sigma^2 at UAV and BS, dBm/Hz (-196).
    f_hz : float
        Carrier frequency f, Hz (0.8e12).
    B_hz : float
        Bandwidth B, Hz (10e9).
    beta0_db : float
        Reference channel power gain at 1 m, dB, used when
        ``beta0_mode == "table"`` (-71).
    beta0_mode : {"table", "formula"}
        ``"table"`` uses ``beta0_db``; ``"formula"`` uses ``(c / 4 pi f)^2``.
    a_f : float
        Molecular absorption coefficient, 1/m (0.005).
    pk_ave, pk_max : float
        Users' average and peak transmit power, W (0.1, 0.4).
    pu_ave, pu_max : float
        Relay's average and peak relaying power, W (0.4, 1.6).
    pb_ave, pb_max : float
        BS's average and peak jamming power, W (0.5, 2.0).
    H : float
        Flight altitude, m (10).
    q_I : tuple of float
        Start and end point of the flight, m ((25, 0)).
    q_b : tuple of float
        BS position, m ((0, 0)).
    R1, R2 : float
        Inner and outer radius of the users' annulus, m (20, 30).  ``R2`` is
        also the radius of the permitted flying region (C14).
    K : int
        Number of users (5).
    P_lim : float
        Average flight power budget, W (200).
    v_max : float
        Maximum speed, m/s (20).
    a_max : float
        Maximum acceleration, m/s^2 (5).  See ``c13_mode``.
    Omega : float
        Blade angular velocity, rad/s (300).
    r_rotor : float
        Rotor radius, m (0.4).
    rho : float
        Air density, kg/m^3 (1.225).
    s : float
        Rotor solidity, dimensionless (0.05).
    A : float
        Rotor disk area, m^2 (0.503 as printed; pi r^2 = 0.5027).
    d0 : float
        Fuselage drag ratio, dimensionless (0.6).
    delta : float
        Profile drag coefficient, dimensionless (0.012).
    k_i : float
        Incremental correction factor of induced power, dimensionless (0.1).
    W : float
        UAV weight, N (20).
    T : float
        Mission time, s (10).
    dt : float
        Slot length delta_t, s (0.1).  ``T`` must be a multiple of ``dt``.
    eps1 : float
        Tolerance of the outer block-coordinate loop (1e-3).
    eps2 : float
        Tolerance of Dinkelbach's method (1e-4).
    c13_mode : {"per-slot", "physical"}
        ``"per-slot"`` (default) reads C13 as printed,
        ``||v[n+1] - v[n]|| <= a_max`` (m/s per slot); ``"physical"`` uses
        ``a_max * dt``.
    c3_mode : {"per-user", "sum"}
        ``"per-user"`` (default) gives each user its own average-power
        budget, ``(1/N) sum_n zeta_k[n] p_k[n] <= p_k^ave`` for every k;
        ``"sum"`` reads C3 as printed, with a sum over k, so one budget is
        shared by all users.  Table 1 ("p_k^ave, for all k") and the paper's
        Fig. 6 discussion (scheduled users, except UE 5, transmit at peak
        power, which a shared budget of a quarter of the peak forbids) point
        to the per-user reading; the book's errata page shows the evidence.

    Examples
    --------
    >>> p = Params()
    >>> round(p.P0, 3), round(p.Pi, 2), round(p.nu0, 2), p.N
    (79.856, 88.63, 4.03, 100)
    >>> Params().replace(T=7).N
    70
    """

    sigma2_dbm_hz: float = -196.0
    f_hz: float = 0.8e12
    B_hz: float = 10e9
    beta0_db: float = -71.0
    beta0_mode: str = "table"
    a_f: float = 0.005
    pk_ave: float = 0.1
    pk_max: float = 0.4
    pu_ave: float = 0.4
    pu_max: float = 1.6
    pb_ave: float = 0.5
    pb_max: float = 2.0
    H: float = 10.0
    q_I: tuple = (25.0, 0.0)
    q_b: tuple = (0.0, 0.0)
    R1: float = 20.0
    R2: float = 30.0
    K: int = 5
    P_lim: float = 200.0
    v_max: float = 20.0
    a_max: float = 5.0
    Omega: float = 300.0
    r_rotor: float = 0.4
    rho: float = 1.225
    s: float = 0.05
    A: float = 0.503
    d0: float = 0.6
    delta: float = 0.012
    k_i: float = 0.1
    W: float = 20.0
    T: float = 10.0
    dt: float = 0.1
    eps1: float = 1e-3
    eps2: float = 1e-4
    c13_mode: str = "per-slot"
    c3_mode: str = "per-user"

    # ------------------------------------------------------------------ checks
    def __post_init__(self) -> None:
        for name in ("q_I", "q_b"):
            val = self.__dict__[name]
            pts = list(val) if isinstance(val, (tuple, list, np.ndarray)) else None
            if pts is None or len(pts) != 2:
                raise ValueError("q_I and q_b must be 2-D points [x, y] in m")
            if not all(_is_number(x) and math.isfinite(x) and abs(x) <= COORD_LIMIT
                       for x in pts):
                raise ValueError(f"{name} must be two finite numbers [x, y] of at most "
                                 f"{COORD_LIMIT:g} m in size, got {val!r}")
            object.__setattr__(self, name, tuple(float(x) for x in pts))
        for name, (lo, hi) in RANGES.items():
            val = getattr(self, name)
            if not (_is_number(val) and math.isfinite(val) and lo <= val <= hi):
                unit = self.UNITS.get(name, "")
                raise ValueError(f"{name} must be a finite number in [{lo:g}, {hi:g}]"
                                 f"{' ' + unit if unit else ''}, got {val!r}")
        for ave, peak in (("pk_ave", "pk_max"), ("pu_ave", "pu_max"), ("pb_ave", "pb_max")):
            if getattr(self, peak) < getattr(self, ave):
                raise ValueError(
                    f"{peak} must be >= {ave} (peak below average): "
                    f"{peak}={getattr(self, peak)!r} W, {ave}={getattr(self, ave)!r} W"
                )
        if self.R1 >= self.R2:
            raise ValueError(f"R1 must be < R2 (annulus), got R1={self.R1!r} m, R2={self.R2!r} m")
        if not (isinstance(self.K, int) and not isinstance(self.K, bool)) or self.K < 1:
            raise ValueError(f"K must be an integer >= 1, got {self.K!r}")
        ratio = self.T / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 2:
            raise ValueError(
                f"T must be a multiple of dt with T/dt >= 2 slots, got T={self.T!r} s, dt={self.dt!r} s"
            )
        check_size(self.N, self.K, self.T, self.dt)
        if self.beta0_mode not in BETA0_MODES:
            raise ValueError(f"beta0_mode must be one of {BETA0_MODES}, got {self.beta0_mode!r}")
        if self.c3_mode not in C3_MODES:
            raise ValueError(f"c3_mode must be one of {C3_MODES}, got {self.c3_mode!r}")
        if self.c13_mode not in C13_MODES:
            raise ValueError(f"c13_mode must be one of {C13_MODES}, got {self.c13_mode!r}")
        dist_I = math.dist(self.q_I, self.q_b)
        if dist_I > self.R2:
            raise ValueError(
                f"q_I must lie in the permitted region ||q_I - q_b|| <= R2 = {self.R2} m, "
                f"got q_I={list(self.q_I)} at {dist_I:.3f} m from the BS"
            )
        if dist_I <= 0:
            raise ValueError("q_I must differ from q_b (a cyclic path needs R_u = ||q_I - q_b|| > 0)")

    # ----------------------------------------------------------------- derived
    @property
    def N(self) -> int:
        """Number of slots N = T / delta_t."""
        return int(round(self.T / self.dt))

    @property
    def beta0(self) -> float:
        """Reference channel power gain at 1 m (linear).

        Table 1's -71 dB by default; ``(c / 4 pi f)^2`` when
        ``beta0_mode == "formula"`` (-90.5 dB at 0.8 THz).
        """
        if self.beta0_mode == "formula":
            return self.beta0_formula
        return _db_to_lin(self.beta0_db)

    @property
    def beta0_formula(self) -> float:
        """(c / 4 pi f)^2, the free-space reference gain at 1 m (linear)."""
        return (SPEED_OF_LIGHT / (4.0 * math.pi * self.f_hz)) ** 2

    @property
    def sigma2_w_hz(self) -> float:
        """Noise spectral density in W/Hz."""
        return _db_to_lin(self.sigma2_dbm_hz) * 1e-3

    @property
    def N0(self) -> float:
        """Noise power N0 = sigma^2 B, W."""
        return self.sigma2_w_hz * self.B_hz

    @property
    def P0(self) -> float:
        """Blade-profile power in hover, P0 = (delta/8) rho s A Omega^3 r^3, W."""
        return self.delta / 8.0 * self.rho * self.s * self.A * self.Omega ** 3 * self.r_rotor ** 3

    @property
    def nu0(self) -> float:
        """Mean rotor induced velocity in hover, nu0 = sqrt(W / (2 rho A)), m/s."""
        return math.sqrt(self.W / (2.0 * self.rho * self.A))

    @property
    def Pi(self) -> float:
        """Induced power in hover, Pi = (1 + k_i) W sqrt(W / (2 rho A)), W."""
        return (1.0 + self.k_i) * self.W * self.nu0

    @property
    def U_tip(self) -> float:
        """Blade tip speed Omega r, m/s."""
        return self.Omega * self.r_rotor

    @property
    def P_hover(self) -> float:
        """Flight power at zero speed, P0 + Pi, W."""
        return self.P0 + self.Pi

    @property
    def R_u(self) -> float:
        """Radius of the initial circle, ||q_I - q_b||, m."""
        return math.dist(self.q_I, self.q_b)

    @property
    def dv_max(self) -> float:
        """Bound on ||v[n+1] - v[n]|| used for C13, m/s (per the ``c13_mode``)."""
        return self.a_max if self.c13_mode == "per-slot" else self.a_max * self.dt

    def slot_times(self) -> np.ndarray:
        """Start time of each slot, ``(n - 1) delta_t`` for n = 1..N, shape ``(N,)``, s.

        C11 moves the UAV from ``q[n]`` to ``q[n+1]`` with the velocity
        ``v[n]`` held over slot n, so ``q[n]`` (and every quantity of slot n)
        belongs to the slot's start: slot 1 at t = 0 s (the UAV at q_I), the
        last slot at ``T - delta_t``.  Every time axis of the library, the
        widgets and the book uses this one.
        """
        return np.arange(self.N) * self.dt

    # ---------------------------------------------------------------- helpers
    DERIVED = ("N", "beta0", "beta0_formula", "sigma2_w_hz", "N0", "P0", "nu0", "Pi",
               "U_tip", "P_hover", "R_u", "dv_max")

    UNITS = {
        "sigma2_dbm_hz": "dBm/Hz", "f_hz": "Hz", "B_hz": "Hz", "beta0_db": "dB",
        "beta0_mode": "", "a_f": "1/m", "pk_ave": "W", "pk_max": "W", "pu_ave": "W",
        "pu_max": "W", "pb_ave": "W", "pb_max": "W", "H": "m", "q_I": "m", "q_b": "m",
        "R1": "m", "R2": "m", "K": "", "P_lim": "W", "v_max": "m/s", "a_max": "m/s^2",
        "Omega": "rad/s", "r_rotor": "m", "rho": "kg/m^3", "s": "", "A": "m^2", "d0": "",
        "delta": "", "k_i": "", "W": "N", "T": "s", "dt": "s", "eps1": "", "eps2": "",
        "c13_mode": "", "c3_mode": "", "N": "slots", "beta0": "linear", "beta0_formula": "linear",
        "sigma2_w_hz": "W/Hz", "N0": "W", "P0": "W", "nu0": "m/s", "Pi": "W",
        "U_tip": "m/s", "P_hover": "W", "R_u": "m", "dv_max": "m/s per slot",
    }

    #: What each derived constant is computed from (the inputs to change instead).
    DERIVED_FROM = {
        "N": "T and dt", "beta0": "beta0_db (or beta0_mode=formula and f_hz)",
        "beta0_formula": "f_hz", "sigma2_w_hz": "sigma2_dbm_hz", "N0": "sigma2_dbm_hz and B_hz",
        "P0": "delta, rho, s, A, Omega and r_rotor", "nu0": "W, rho and A",
        "Pi": "k_i, W, rho and A", "U_tip": "Omega and r_rotor",
        "P_hover": "P0 + Pi (delta, rho, s, A, Omega, r_rotor, k_i, W)", "R_u": "q_I and q_b",
        "dv_max": "a_max, c13_mode and dt",
    }

    def _derived_error(self, name: str, text=None) -> ValueError:
        """The error for an attempt to set the derived constant ``name``."""
        now = getattr(self, name)
        if name != "N":
            return ValueError(f"{name} is derived from {self.DERIVED_FROM[name]} (now {now:g}); "
                              f"change {'it' if ' ' not in self.DERIVED_FROM[name] else 'them'} "
                              "instead")
        msg = f"N is derived: N = T / dt (now {now} = {self.T:g} s / {self.dt:g} s); "
        hint = ""
        try:
            want = float(text)
            if math.isfinite(want) and want == int(want) and want >= 2:
                hint = f", e.g. T={int(want) * self.dt:g} for N = {int(want)} slots of dt = {self.dt:g} s"
        except (TypeError, ValueError):
            pass
        return ValueError(msg + "change T or dt instead" + hint)

    def replace(self, **changes: Any) -> "Params":
        """A copy with some fields changed; unknown names raise ``ValueError``."""
        names = {f.name for f in dataclasses.fields(self)}
        for key in changes:
            if key in self.DERIVED_FROM:
                raise self._derived_error(key, changes[key])
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ValueError(
                f"unknown parameter name(s) {unknown}; valid names: {sorted(names)}"
            )
        return dataclasses.replace(self, **changes)

    def with_strings(self, assignments: Mapping[str, str]) -> "Params":
        """A copy with fields set from strings (``{"T": "7", "q_I": "25,0"}``).

        Numbers are read with ``float``; ``nan`` and ``inf`` are read, then
        refused by the checks of :meth:`__post_init__` like any value out of
        range.  A derived name (``N``) says what to change instead.
        """
        names = {f.name: f for f in dataclasses.fields(self)}
        changes: dict[str, Any] = {}
        for key, text in assignments.items():
            if key in self.DERIVED_FROM:
                raise self._derived_error(key, text)
            if key not in names:
                raise ValueError(
                    f"unknown parameter name {key!r}; valid names: {sorted(names)}"
                )
            current = getattr(self, key)
            try:
                if isinstance(current, tuple):
                    parts = [float(x) for x in str(text).replace("[", "").replace("]", "").split(",")]
                    changes[key] = tuple(parts)
                elif isinstance(current, str):
                    changes[key] = str(text)
                elif isinstance(current, int) and not isinstance(current, bool):
                    val = float(text)
                    if not math.isfinite(val):
                        raise _Unreadable(f"{key} must be a finite integer >= 1, got {text!r}")
                    if val != int(val):
                        raise ValueError
                    changes[key] = int(val)
                else:
                    changes[key] = float(text)
            except _Unreadable as exc:
                raise ValueError(str(exc)) from None
            except ValueError:
                raise ValueError(
                    f"cannot read {key}={text!r}: expected {type(current).__name__}"
                    + (" like '25,0'" if isinstance(current, tuple) else "")
                ) from None
        return self.replace(**changes)

    def to_dict(self, derived: bool = True) -> dict:
        """All fields (and derived constants) as a JSON-ready dict."""
        out = {f.name: (list(getattr(self, f.name)) if isinstance(getattr(self, f.name), tuple)
                        else getattr(self, f.name)) for f in dataclasses.fields(self)}
        if derived:
            for name in self.DERIVED:
                out[name] = getattr(self, name)
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Params":
        """The inverse of :meth:`to_dict`: a Params from its fields (lists become tuples).

        Derived entries (:attr:`DERIVED`) are ignored; any other unknown name
        raises ``ValueError``.

        Examples
        --------
        >>> p = Params().replace(T=7.0)
        >>> Params.from_dict(p.to_dict()) == p
        True
        """
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names - set(cls.DERIVED))
        if unknown:
            raise ValueError(f"unknown parameter name(s) {unknown}; valid names: {sorted(names)}")
        return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()
                      if k in names})

    def with_network_power(self, p_ave: float) -> "Params":
        """The paper's Fig. 9 split of an average network power p_ave (W).

        p_k^ave = 0.1 p_ave, p_b^ave = 0.5 p_ave, p_u^ave = 0.4 p_ave, and
        each peak is 4 times its average, as in Table 1.
        """
        if not p_ave > 0:
            raise ValueError(f"p_ave must be > 0 W, got {p_ave!r}")
        return self.replace(pk_ave=0.1 * p_ave, pk_max=0.4 * p_ave, pb_ave=0.5 * p_ave,
                            pb_max=2.0 * p_ave, pu_ave=0.4 * p_ave, pu_max=1.6 * p_ave)
