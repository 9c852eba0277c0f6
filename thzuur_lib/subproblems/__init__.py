"""The four convex blocks of Section III, one module each, on one protocol.

=====================  ==========================================  ===================
block                  paper                                       function
=====================  ==========================================  ===================
``p1``                 (P1) -> (P1.1) -> (P1.2), penalty SCA        :func:`solve_p1`
``p2``                 (P2), convex by Lemma 2                      :func:`solve_p2`
``p3``                 (P3) -> (P3.1), SCA with the tangent f3      :func:`solve_p3`
``p4``                 (P4) -> (P4.5), Dinkelbach (Algorithm 1)     :func:`solve_p4`
=====================  ==========================================  ===================

Each ``solve_pX(design, params, ue, objective="msee", **options)`` returns a
:class:`~thzuur_lib.blocks.BlockProposal`; :func:`~thzuur_lib.blocks.apply_block`
applies the acceptance rule.  :mod:`~thzuur_lib.subproblems.common` holds the
protocol they share (build a model, set its point, solve; one ``info``
schema) and :data:`BLOCK_SPECS` what each block changes; (P1)'s rounding and
repair live in :mod:`~thzuur_lib.subproblems.p1_rounding`.
"""
from .common import BLOCK_SPECS, INFO_KEYS, block_options
from .p1_schedule_power import solve_p1
from .p2_relay_power import solve_p2
from .p3_jamming_power import solve_p3
from .p4_trajectory import solve_p4

BLOCKS = {"p1": solve_p1, "p2": solve_p2, "p3": solve_p3, "p4": solve_p4}

__all__ = ["solve_p1", "solve_p2", "solve_p3", "solve_p4", "BLOCKS", "BLOCK_SPECS",
           "INFO_KEYS", "block_options"]
