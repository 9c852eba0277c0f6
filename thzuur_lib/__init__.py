"""thzuur_lib: the model and algorithms of Mamaghani and Hong (2022),
"Terahertz Meets Untrusted UAV-Relaying: Minimum Secrecy Energy Efficiency
Maximization via Trajectory and Communication Co-design", IEEE TVT.

Shape convention: per slot and user ``(N, K)``; per slot ``(N,)``;
trajectories and velocities ``(N, 2)``; users ``(K, 2)``.  Rates are in
bps/Hz, powers in W, MSEE in Mbit/J.

``import thzuur_lib`` loads the core only (model, bounds, blocks,
algorithms; see ARCHITECTURE.md): the run cache's source hash covers exactly
the modules it reaches.  The experiments (:mod:`thzuur_lib.reproduce`), the
presentation (:mod:`thzuur_lib.presentation`) and the command line
(:mod:`thzuur_lib.cli`, also reachable as ``thzuur_lib.cli`` on first use)
are imported on demand.
"""
import importlib as _importlib

from . import interrupt as _interrupt

if _interrupt.started_as_command():  # python -m thzuur_lib: Ctrl-C while importing -> one line, 130
    _interrupt.exit_on_sigint_while_starting()

from .params import Params, C13_MODES, C3_MODES, BETA0_MODES, SPEED_OF_LIGHT
from .geometry import (paper_drop, random_drop, user_positions, load_ue_file, check_users,
                       parse_drop)
from .channel import (distance_uav_users, distance_uav_bs, thz_gain, inverse_path_loss,
                      gain_users, gain_bs, normalised_gain_users, normalised_gain_bs)
from .rates import (snr_bs, snr_relay, rate_bs, rate_relay, secrecy_rate,
                    average_secrecy_rate)
from .power import (blade_profile_power, parasite_power, induced_power, flight_power,
                    flight_power_terms, speed_of_least_power, average_flight_power)
from .design import Design
from .metrics import Metrics, evaluate, asr, see, msee, masr, afpc, mbit_per_joule
from .constraints import ConstraintResult, FeasibilityReport, check_constraints, CONSTRAINTS
from .initial import (NoCyclicPathError, circle_path, piriform_path, initial_trajectory,
                      initial_schedule, initial_design, velocities_from_path)

__version__ = "0.1.0"

__all__ = [
    "Params", "C13_MODES", "C3_MODES", "BETA0_MODES", "SPEED_OF_LIGHT",
    "paper_drop", "random_drop", "user_positions", "load_ue_file", "check_users", "parse_drop",
    "distance_uav_users", "distance_uav_bs", "thz_gain", "inverse_path_loss", "gain_users",
    "gain_bs",
    "normalised_gain_users", "normalised_gain_bs",
    "snr_bs", "snr_relay", "rate_bs", "rate_relay", "secrecy_rate", "average_secrecy_rate",
    "blade_profile_power", "parasite_power", "induced_power", "flight_power",
    "flight_power_terms", "speed_of_least_power", "average_flight_power",
    "Design", "Metrics", "evaluate", "asr", "see", "msee", "masr", "afpc", "mbit_per_joule",
    "ConstraintResult", "FeasibilityReport", "check_constraints", "CONSTRAINTS",
    "NoCyclicPathError", "circle_path", "piriform_path", "initial_trajectory",
    "initial_schedule", "initial_design", "velocities_from_path",
]

from .schemes import RunResult, SCHEMES, register_scheme, run_scheme, scheme_names  # noqa: E402

__all__ += ["RunResult", "SCHEMES", "register_scheme", "run_scheme", "scheme_names"]

#: Subpackages outside the core, imported on first attribute access
#: (``thzuur_lib.cli.main``) and never by ``import thzuur_lib``.
_ON_DEMAND = ("cli", "reproduce", "presentation")


def __getattr__(name):
    if name in _ON_DEMAND:  # importlib, not an import statement: the source hash follows those
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
