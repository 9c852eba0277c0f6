"""thzuur_lib: the model and algorithms of Mamaghani and Hong (2022),
"Terahertz Meets Untrusted UAV-Relaying: Minimum Secrecy Energy Efficiency
Maximization via Trajectory and Communication Co-design", IEEE TVT.

Shape convention: per slot and user ``(N, K)``; per slot ``(N,)``;
trajectories and velocities ``(N, 2)``; users ``(K, 2)``.  Rates are in
bps/Hz, powers in W, MSEE in Mbit/J.
"""
from .params import Params, C13_MODES, C3_MODES, BETA0_MODES, SPEED_OF_LIGHT
from .geometry import paper_drop, random_drop, user_positions, load_ue_file, check_users
from .channel import (distance_uav_users, distance_uav_bs, thz_gain, gain_users, gain_bs,
                      normalised_gain_users, normalised_gain_bs)
from .rates import (snr_bs, snr_relay, rate_bs, rate_relay, secrecy_rate,
                    average_secrecy_rate)
from .power import (blade_profile_power, parasite_power, induced_power, flight_power,
                    flight_power_terms, speed_of_least_power, average_flight_power)
from .design import Design
from .metrics import Metrics, evaluate, asr, see, msee, masr, afpc
from .constraints import ConstraintResult, FeasibilityReport, check_constraints, CONSTRAINTS
from .initial import (NoCyclicPathError, circle_path, piriform_path, initial_trajectory,
                      initial_schedule, initial_design, velocities_from_path)

__version__ = "0.1.0"

__all__ = [
    "Params", "C13_MODES", "C3_MODES", "BETA0_MODES", "SPEED_OF_LIGHT",
    "paper_drop", "random_drop", "user_positions", "load_ue_file", "check_users",
    "distance_uav_users", "distance_uav_bs", "thz_gain", "gain_users", "gain_bs",
    "normalised_gain_users", "normalised_gain_bs",
    "snr_bs", "snr_relay", "rate_bs", "rate_relay", "secrecy_rate", "average_secrecy_rate",
    "blade_profile_power", "parasite_power", "induced_power", "flight_power",
    "flight_power_terms", "speed_of_least_power", "average_flight_power",
    "Design", "Metrics", "evaluate", "asr", "see", "msee", "masr", "afpc",
    "ConstraintResult", "FeasibilityReport", "check_constraints", "CONSTRAINTS",
    "NoCyclicPathError", "circle_path", "piriform_path", "initial_trajectory",
    "initial_schedule", "initial_design", "velocities_from_path",
]

from . import cli  # noqa: E402,F401
from .schemes import RunResult, SCHEMES, register_scheme, run_scheme, scheme_names  # noqa: E402

__all__ += ["RunResult", "SCHEMES", "register_scheme", "run_scheme", "scheme_names"]
