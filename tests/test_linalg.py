"""smc_mm._linalg.cholesky_solve against numpy's LAPACK solve and the factor's definition."""

from __future__ import annotations

import numpy as np
import pytest

from smc_mm._linalg import cholesky_solve


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_cholesky_solve_matches_lapack_on_a_leading_block(n):
    rng = np.random.default_rng(100 + n)
    B = rng.normal(size=(n, n))
    K = B @ B.T + n * np.eye(n)  # symmetric positive definite
    y = rng.normal(size=n)
    big = np.full((n + 3, n + 3), 7.0)  # the kernel must use only the leading n x n block
    big[:n, :n] = K
    yb = np.concatenate([y, [9.0, 9.0]])
    x = np.full(n + 2, -5.0)
    cholesky_solve(big, n, yb, x)
    np.testing.assert_allclose(x[:n], np.linalg.solve(K, y), rtol=1e-12, atol=1e-14)
    assert np.all(x[n:] == -5.0) and np.all(yb[n:] == 9.0)
    L = np.tril(big[:n, :n])
    np.testing.assert_allclose(L @ L.T, K, rtol=1e-12, atol=1e-12)  # K = L L^T in place
    np.testing.assert_array_equal(np.triu(big[:n, :n], 1), np.triu(K, 1))  # upper untouched
