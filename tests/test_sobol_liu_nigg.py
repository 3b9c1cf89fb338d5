"""The stored Sobol study of the Liu & Nigg model against a smaller one computed here.

The full study (``liu_nigg_sobol.json``, 8192 base samples, 131,072 runs) is
too long for the tests; a study of 256 base samples (4,096 runs, the same
ranges) is recomputed and must agree with it within its sampling error: every
first-order and total index within three of the small study's bootstrap
confidence half-widths (at least 0.05), the same most influential factor of
each output, and the same answer to "damping dominates stiffness".  The
stored study must hold what it claims (its runs, factors and ranges).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("SALib", reason="SALib is not installed (optional extra 'sensitivity')")

from runimpact.studies import liu_nigg as ln  # noqa: E402


@pytest.fixture(scope="module")
def studies():
    return ln.sobol_load(), ln.sobol_study(256)


def test_stored_study_is_what_it_says(studies):
    full, _ = studies
    problem = ln.sobol_problem()
    assert full["names"] == problem["names"] and np.allclose(full["bounds"], problem["bounds"])
    assert full["n_base"] == ln.SOBOL_N_FULL
    assert full["runs"] == ln.SOBOL_N_FULL * (problem["num_vars"] + 2)
    assert set(full["indices"]) == set(ln.SOBOL_OUTPUTS)
    assert all(v == 0 for v in full["missing"].values())


def test_reduced_study_agrees_with_the_stored_one(studies):
    full, small = studies
    for out in ln.SOBOL_OUTPUTS:
        for idx in ("S1", "ST"):
            a = np.array(full["indices"][out][idx])
            b = np.array(small["indices"][out][idx])
            tol = np.maximum(0.05, 3 * np.array(small["indices"][out][idx + "_conf"]))
            assert np.all(np.abs(a - b) <= tol), (out, idx, a, b)
        assert ln.sobol_ranking(full, out)[0][0] == ln.sobol_ranking(small, out)[0][0]
    assert ln.sobol_damping_dominates(full) == ln.sobol_damping_dominates(small)
