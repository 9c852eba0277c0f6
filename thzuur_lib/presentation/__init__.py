"""Presentation: what the book draws and how a reader plays with and is checked on the model.

* :mod:`~thzuur_lib.presentation.plotting`: small drawing helpers (geometry, per-user curves, tables);
* :mod:`~thzuur_lib.presentation.diagrams`: the conceptual diagrams (the scenario,
  a slot's two phases, the block loop of MSEE-Seq and MSEE-MI);
* :mod:`~thzuur_lib.presentation.widgets`: the "Explore the model" chapter's
  :class:`ModelExplorer` and :class:`OptimisationPanel` (ipywidgets);
* :mod:`~thzuur_lib.presentation.exercises`: the exercise checkers.

Nothing here is part of the core: the core never imports it, and the run
cache's source hash does not cover it.  The submodules are imported on
demand (``from thzuur_lib.presentation import plotting``).
"""
