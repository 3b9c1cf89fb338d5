"""Studies that reproduce published numbers, registered for the scorecard.

Each module holds small, reusable functions (used by the book's chapters)
and, decorated with :func:`runimpact.scorecard.reproduces`, the study
functions that compute the targets of the reproduction scorecard.
Importing this package registers every study.

Modules
-------
:mod:`~runimpact.studies.liu_nigg`
    The four-body Liu & Nigg model as published (Nigg & Liu 1999; Liu &
    Nigg 2000): impact peaks and loading rates.
:mod:`~runimpact.studies.five_body`
    The five-body models (Ly et al., Klute & Berge) and the review's claim
    that a passive model's GRF depends strongly on footwear.
:mod:`~runimpact.studies.shoes`
    Pendulum impact tests of the shoe laws (Wright et al.; Liu & Nigg) and
    Miller & Hamill's heel slopes (``not-yet``: their inputs are unpublished).
:mod:`~runimpact.studies.one_body`
    The review's claim that one-body models give one GRF peak and
    multi-body models two.
:mod:`~runimpact.studies.pin_linked`
    Table 1 of Allen, King & Yeadon (2012): its totals recomputed from its
    printed components, decimal points restored by a stated rule.

Other modules of the package (e.g. :mod:`~runimpact.studies.stiffness`,
the one-body chapter's computations) are imported where used; only the
modules above register scorecard studies.
"""

from . import five_body, liu_nigg, one_body, pin_linked, shoes

__all__ = ["five_body", "liu_nigg", "one_body", "pin_linked", "shoes"]
