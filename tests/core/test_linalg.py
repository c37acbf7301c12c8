"""`_linalg`, the engine's fixed-order linear algebra, against scipy and numpy (LAPACK)
and against cases worked by hand.

Tolerances. Both sides are backward stable, so their answers differ by a small multiple
of the unit roundoff (2.2e-16) times the condition number of the matrix. The random
matrices here are a a^T / n + I (condition below 10 at every size drawn), so 1e-12
relative to the largest entry is several hundred times what rounding can explain at
n = 60, and far below what a wrong index, sign or missing term gives.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl

from polyform_gui.core import _linalg

RTOL = 1e-12
SIZES = [*range(1, 13), 17, 24, 31, 45, 60]


def _close(got: np.ndarray, want: np.ndarray) -> None:
    scale = float(np.abs(want).max()) if want.size else 0.0
    np.testing.assert_allclose(got, want, rtol=RTOL, atol=RTOL * scale)


def _spd(n: int, seed: int) -> np.ndarray:
    g = np.random.default_rng(seed)
    a = g.normal(size=(n, n))
    h = a @ a.T / n + np.eye(n)
    return 0.5 * (h + h.T)


# --------------------------------------------------------------------------- by hand


A3 = np.array([[4.0, 2.0, -2.0], [2.0, 10.0, 2.0], [-2.0, 2.0, 5.0]])
# A3 = U^T U with U = [[2, 1, -1], [0, 3, 1], [0, 0, sqrt(3)]]:
# 2*2 = 4; 2*1 = 2; 2*(-1) = -2; 1 + 9 = 10; -1 + 3 = 2; 1 + 1 + 3 = 5
U3 = np.array([[2.0, 1.0, -1.0], [0.0, 3.0, 1.0], [0.0, 0.0, np.sqrt(3.0)]])


def test_a_3x3_spd_matrix_factors_as_worked_by_hand() -> None:
    u, info = _linalg.cholesky(A3)
    assert info == 0
    np.testing.assert_allclose(u, U3, rtol=0, atol=4e-16)
    np.testing.assert_array_equal(u[np.tril_indices(3, -1)], 0.0)


def test_a_3x3_solve_and_inverse_as_worked_by_hand() -> None:
    # A3 x = b for x = (1, -1, 2): b = (4 - 2 - 4, 2 - 10 + 4, -2 - 2 + 10)
    x_true = np.array([1.0, -1.0, 2.0])
    b = np.array([-2.0, -4.0, 6.0])
    u, _ = _linalg.cholesky(A3)
    np.testing.assert_allclose(_linalg.cho_solve(u, b), x_true, rtol=0, atol=1e-15)
    x, info = _linalg.solve(A3, b)
    assert info == 0
    np.testing.assert_allclose(x, x_true, rtol=0, atol=1e-15)
    # inv(A3) = adj(A3) / det(A3), det = 4 (50 - 4) - 2 (10 + 4) - 2 (4 + 20) = 108
    adj = np.array([[46.0, -14.0, 24.0], [-14.0, 16.0, -12.0], [24.0, -12.0, 36.0]])
    inv, info = _linalg.spd_inverse(A3)
    assert info == 0
    np.testing.assert_allclose(inv, adj / 108.0, rtol=0, atol=4e-16)  # two units in the last place
    np.testing.assert_array_equal(inv, inv.T)


def test_the_blocks_of_a_block_diagonal_inverse_are_the_blocks_inverted() -> None:
    # two uncoupled 3 x 3 blocks: the inverse's diagonal blocks are each one's inverse
    a = np.zeros((6, 6))
    a[:3, :3] = A3
    a[3:, 3:] = np.diag([2.0, 4.0, 8.0])
    blocks, info = _linalg.spd_inverse_blocks(a)
    assert info == 0
    adj = np.array([[46.0, -14.0, 24.0], [-14.0, 16.0, -12.0], [24.0, -12.0, 36.0]])
    # within two units in the last place
    np.testing.assert_allclose(blocks[0], adj / 108.0, rtol=0, atol=4e-16)
    np.testing.assert_allclose(blocks[1], np.diag([0.5, 0.25, 0.125]), rtol=4e-16, atol=0)


def test_pivoting_picks_the_larger_entry_and_a_zero_pivot_is_reported() -> None:
    # without a row swap the first pivot would be 1e-20 and the answer lost
    a = np.array([[1e-20, 1.0], [1.0, 1.0]])
    x, info = _linalg.solve(a, np.array([1.0, 2.0]))
    assert info == 0
    np.testing.assert_allclose(x, [1.0, 1.0], rtol=1e-15)
    _, info = _linalg.solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 1.0]))
    assert info == 2  # dgesv's info: the second pivot is exactly zero
    _, info = _linalg.solve(np.zeros((3, 3)), np.ones(3))
    assert info == 1


def test_a_dot_product_adds_left_to_right() -> None:
    # 1e16 + 1 - 1e16 is 0 left to right (1 is lost), 1 in any other order that pairs
    # the large terms first
    x = np.array([1e16, 1.0, -1e16])
    assert _linalg.dot_product(x, np.ones(3)) == 0.0
    assert _linalg.dot_product([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]) == 32.0
    assert _linalg.dot_product([], []) == 0.0
    with pytest.raises(ValueError, match="one length"):
        _linalg.dot_product([1.0], [1.0, 2.0])


# --------------------------------------------------------------------------- scipy


@pytest.mark.parametrize("n", SIZES)
def test_cholesky_solve_and_inverse_agree_with_scipy(n: int) -> None:
    h = _spd(n, n)
    assert np.linalg.cond(h) < 10
    u, info = _linalg.cholesky(h)
    assert info == 0
    _close(u, sl.cholesky(h, lower=False))
    b = np.random.default_rng(100 + n).normal(size=n)
    _close(_linalg.cho_solve(u, b), sl.cho_solve(sl.cho_factor(h), b))
    inv, info = _linalg.spd_inverse(h)
    assert info == 0
    _close(inv, sl.inv(h))
    np.testing.assert_array_equal(inv, inv.T)  # symmetric to the bit
    inv2, info = _linalg.factor_inverse(u)
    assert info == 0
    np.testing.assert_array_equal(inv2, inv)


@pytest.mark.parametrize("m", [1, 2, 5, 13, 20])
def test_the_inverse_blocks_agree_with_scipys_inverse(m: int) -> None:
    h = _spd(3 * m, 7 * m)
    blocks, info = _linalg.spd_inverse_blocks(h)
    assert info == 0
    full = sl.inv(h)
    want = np.stack([full[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(m)])
    _close(blocks, want)
    np.testing.assert_array_equal(blocks, blocks.transpose(0, 2, 1))
    u, _ = _linalg.cholesky(h)
    from_factor, _ = _linalg.factor_inverse_blocks(u)
    np.testing.assert_array_equal(from_factor, blocks)


@pytest.mark.parametrize("n", SIZES)
def test_a_general_solve_agrees_with_numpy(n: int) -> None:
    g = np.random.default_rng(200 + n)
    a = g.normal(size=(n, n)) + n * np.eye(n)  # diagonally dominant: well conditioned
    b = g.normal(size=(n, 3))
    x, info = _linalg.solve(a, b)
    assert info == 0
    _close(x, np.linalg.solve(a, b))


def test_only_the_upper_triangle_is_read() -> None:
    h = _spd(8, 3)
    junk = h.copy()
    junk[np.tril_indices(8, -1)] = np.nan
    u, info = _linalg.cholesky(junk)
    assert info == 0
    np.testing.assert_array_equal(u, _linalg.cholesky(h)[0])


@pytest.mark.parametrize(
    ("a", "minor"),
    [
        (np.array([[1.0, 2.0], [2.0, 1.0]]), 2),  # indefinite: the second minor is -3
        (np.array([[-1.0]]), 1),
        (np.zeros((3, 3)), 1),
        (np.diag([1.0, 1.0, 0.0]), 3),  # singular: semidefinite is not enough
        (np.array([[1.0, 0.0], [0.0, np.nan]]), 2),
        (np.array([[np.inf, 0.0], [0.0, 1.0]]), 1),
    ],
)
def test_a_matrix_not_positive_definite_gives_the_minor_scipy_names(
    a: np.ndarray, minor: int
) -> None:
    """The status the engine's callers turn into scipy's LinAlgError ("k-th leading
    minor of the array is not positive definite"), with scipy's k where scipy answers."""
    _, info = _linalg.cholesky(a)
    assert info == minor
    _, info = _linalg.spd_inverse(a)
    assert info == minor
    if np.isfinite(a).all():
        with pytest.raises(sl.LinAlgError, match=f"{minor}-th leading minor"):
            sl.cho_factor(a)


def test_a_factor_with_a_zero_on_its_diagonal_is_reported() -> None:
    u = np.triu(np.ones((3, 3)))
    u[1, 1] = 0.0
    _, info = _linalg.factor_inverse(u)
    assert info == 2
    _, info = _linalg.factor_inverse_blocks(u)
    assert info == 2


@pytest.mark.parametrize("seed", range(8))
def test_least_squares_agree_with_numpys_lstsq(seed: int) -> None:
    g = np.random.default_rng(300 + seed)
    m = int(g.integers(4, 40))
    n = int(g.integers(1, 4))
    a = g.normal(size=(m, n)) * g.choice([1e-3, 1.0, 1e3], n)
    b = g.normal(size=m)
    x, rank = _linalg.least_squares(a, b)
    want, _, want_rank, sv = np.linalg.lstsq(a, b, rcond=None)
    assert rank == want_rank == n
    cond = sv[0] / sv[-1]
    np.testing.assert_allclose(x, want, rtol=64 * np.finfo(float).eps * cond * m)


def test_least_squares_of_a_rank_deficient_system_is_the_minimal_norm_one() -> None:
    # a zero column (a pose's heading that no sighting constrains) and two equal ones
    g = np.random.default_rng(5)
    a = g.normal(size=(10, 3))
    a[:, 2] = 0.0
    b = g.normal(size=10)
    x, rank = _linalg.least_squares(a, b)
    want, _, want_rank, _ = np.linalg.lstsq(a, b, rcond=None)
    assert rank == want_rank == 2
    assert x[2] == 0.0
    np.testing.assert_allclose(x, want, rtol=1e-13, atol=1e-15)
    a[:, 1] = a[:, 0]
    x, rank = _linalg.least_squares(a, b)
    want, _, want_rank, _ = np.linalg.lstsq(a, b, rcond=None)
    assert rank == want_rank == 1
    np.testing.assert_allclose(x, want, rtol=1e-13, atol=1e-15)
    assert x[0] == pytest.approx(x[1], rel=1e-14)  # the minimal norm splits it evenly


def test_least_squares_of_an_exact_system_is_its_solution_by_hand() -> None:
    # rows of the 3 x 3 identity and their sum: x = (1, 2, 3) fits every row exactly
    a = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]])
    x, rank = _linalg.least_squares(a, [1.0, 2.0, 3.0, 6.0])
    assert rank == 3
    np.testing.assert_allclose(x, [1.0, 2.0, 3.0], rtol=0, atol=4e-15)


def test_bad_shapes_are_refused_with_their_names() -> None:
    with pytest.raises(ValueError, match=r"cholesky: a square matrix, not shape \(2, 3\)"):
        _linalg.cholesky(np.ones((2, 3)))
    with pytest.raises(ValueError, match="multiple of 3, not 4"):
        _linalg.spd_inverse_blocks(np.eye(4))
    with pytest.raises(ValueError, match="b with 3 rows"):
        _linalg.solve(np.eye(3), np.ones(2))
    with pytest.raises(ValueError, match="n <= 8"):
        _linalg.least_squares(np.ones((10, 9)), np.ones(10))


def _inverse_in_order(u: np.ndarray) -> np.ndarray:
    """inv(U^T U) from U, each entry's sum in the order `_linalg` documents, in numpy's
    elementwise IEEE arithmetic (one rounding per multiply and per add): V = inv(U) from
    the last row up, row i of V (e_i minus U[i, k] V[k, :] for k > i ascending, each only
    where row k of V is nonzero) times 1 / U[i, i]; then entry (i, j), j <= i, of V V^T
    as the sum from 0.0 over k >= i ascending of V[i, k] V[j, k]; mirrored."""
    n = u.shape[0]
    v = np.zeros((n, n))
    for i in range(n - 1, -1, -1):
        row = np.zeros(n)
        row[i] = 1.0
        for k in range(i + 1, n):
            row[k:] = row[k:] - u[i, k] * v[k, k:]
        v[i, i:] = row[i:] * (1.0 / u[i, i])
    w = v.T
    out = np.zeros((n, n))
    for i in range(n):
        row = np.zeros(i + 1)
        for k in range(i, n):
            row = row + w[k, i] * w[k, : i + 1]
        out[i, : i + 1] = row
    low = np.tril(out, -1)
    return np.tril(out) + low.T


@pytest.mark.parametrize("n", [*range(1, 20), 31, 32, 33, 64, 67])
def test_the_inverse_adds_every_entry_in_its_documented_order(n: int) -> None:
    """`factor_inverse` (tiles of four rows and eight columns, the rows left over one at a
    time) gives, bit for bit, each entry's sum in the one documented order, whatever the
    tiling, the width of the vector registers or the size: signed zeros included."""
    g = np.random.default_rng(500 + n)
    b = g.normal(size=(n, n)) * 10.0 ** g.integers(-3, 4, size=(n, n))
    a = b @ b.T + n * np.eye(n)
    u, info = _linalg.cholesky(a)
    assert info == 0
    if n > 6:
        u[0, 5] = -0.0  # a signed zero in the factor
    exp = _inverse_in_order(u)
    got, info = _linalg.factor_inverse(u)
    assert info == 0
    np.testing.assert_array_equal(got, exp)
    assert (np.signbit(got) == np.signbit(exp)).all()
