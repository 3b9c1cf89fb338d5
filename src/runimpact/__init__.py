"""runimpact: computer models of running impact, derived with SymPy, simulated fast.

Public API
----------
model(name, **overrides)
    A model from the catalogue (see :func:`catalogue`).
catalogue()
    Names of the catalogue's models.
simulate(model, t_end, ...)
    One simulation from touchdown -> :class:`SimulationResult`.
sweep(model, params, ...)
    Many simulations in one compiled loop -> :class:`SweepResult`.

Modules: :mod:`~runimpact.models` (declaration and derivation),
:mod:`~runimpact.contact` (contact laws), :mod:`~runimpact.codegen` and
:mod:`~runimpact.integrate` (the fast core), :mod:`~runimpact.simulate`,
:mod:`~runimpact.linear` (modes, frequency response), :mod:`~runimpact.fit`,
:mod:`~runimpact.metrics`, :mod:`~runimpact.data` (RBDS), 
:mod:`~runimpact.book.scorecard`, :mod:`~runimpact.book.widgets`, :mod:`~runimpact.book.report`.

Units are SI throughout.  Vertical displacements are positive downward,
zero at touchdown; the ground reaction force is positive upward.
"""

from .catalogue import catalogue, describe, model
from .simulate import SimulationError, SimulationResult, SweepResult, simulate, sweep

__version__ = "0.1.0"

__all__ = ["model", "catalogue", "describe", "simulate", "sweep", "SimulationResult",
           "SweepResult", "SimulationError", "__version__"]
