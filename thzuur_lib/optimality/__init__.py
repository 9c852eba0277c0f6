"""How far from optimal: certified upper bounds on the MSEE of (P), and small global optima.

Every function here returns a bound that no design satisfying C1 to C14 can
exceed (or, for :func:`global_optimum`, a feasible design and such a bound):

* :mod:`.slot`: the best priced value of one slot, by a certified
  branch-and-bound over the three powers;
* :mod:`.flight`: certified lower bounds on the flight power of Eq. (11);
* :mod:`.prices`: weights of the max-min and prices of the power budgets
  (Lagrangian duality), and a cutting-plane search for good ones;
* :mod:`.static`: the bounds that ignore the path (crude, shares, budgets);
* :mod:`.cells`, :mod:`.path`: bounds on a grid of cells (reach, a dynamic
  programme over slots, flight energy per move);
* :mod:`.report`: the chain for one setting and the bound for a fixed trajectory;
* :mod:`.small`: branch and bound over the positions of small instances.

This subpackage uses only the core (model, metrics, constraints); the core
does not import it, so the run cache of the schemes does not depend on it.
Rates are in bps/Hz, powers in W, MSEE in Mbit/J.
"""
from .flight import certified_least_power, flight_power_floor
from .prices import Cut, Prices, search_prices
from .report import BoundReport, certified_bounds, fixed_path_bound
from .result import Bound
from .slot import slot_value
from .small import SmallResult, global_optimum, hover_design, small_instance, solve_small_instance
from .static import budget_bound, crude_bound, share_bound

__all__ = ["Bound", "BoundReport", "certified_bounds", "fixed_path_bound", "crude_bound",
           "share_bound", "budget_bound", "certified_least_power", "flight_power_floor",
           "Prices", "Cut", "search_prices", "slot_value", "SmallResult", "global_optimum",
           "hover_design", "small_instance", "solve_small_instance"]
