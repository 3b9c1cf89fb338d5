"""The book's own tooling, apart from the science.

:mod:`~runimpact.book.scorecard`
    The reproduction scorecard: published targets, the studies that compute
    them, and the verdicts (``python -m runimpact scorecard``).
:mod:`~runimpact.book.widgets`
    Explorers that respond in the static HTML pages and live in Jupyter.
:mod:`~runimpact.book.report`
    The tables the chapters display.
:mod:`~runimpact.book.errata`
    The review's printed matrices compared with the derived ones.

The science (models, simulation, metrics, data, fits) never imports this
package; the chapter studies (:mod:`runimpact.studies`) do.
"""
