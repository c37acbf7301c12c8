"""`core.libm` gives the C library's results, bit for bit, in numpy's shapes.

The C library is called here independently, through ctypes, so that a mistake in the
compiled module (a wrong function, an argument order, a float32 on the way) shows.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

import numpy as np
import pytest

from polyform_gui.core import libm


def _c_library() -> ctypes.CDLL:
    if sys.platform == "win32":
        return ctypes.CDLL("ucrtbase")
    name = ctypes.util.find_library("m") or ctypes.util.find_library("c")
    return ctypes.CDLL(name)


_C = _c_library()
UNARY = {
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "arcsin": "asin",
    "arccos": "acos",
    "arctan": "atan",
    "exp": "exp",
    "log": "log",
}
BINARY = {"arctan2": "atan2", "hypot": "hypot"}


def _c(name: str, nargs: int):  # noqa: ANN202 - a ctypes function
    f = getattr(_C, name)
    f.restype = ctypes.c_double
    f.argtypes = [ctypes.c_double] * nargs
    return f


def _inputs(name: str) -> np.ndarray:
    g = np.random.default_rng(len(name))
    if name in ("arcsin", "arccos"):
        x = g.uniform(-1.0, 1.0, 3000)
    elif name == "log":
        x = np.exp(g.uniform(-30.0, 30.0, 3000))
    elif name == "exp":
        x = g.uniform(-700.0, 700.0, 3000)
    else:
        x = np.concatenate((g.uniform(-7.0, 7.0, 2000), g.uniform(-1e4, 1e4, 1000)))
    return np.concatenate((x, [0.0, -0.0, np.inf, -np.inf, np.nan]))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("name", sorted(UNARY))
def test_unary_is_the_c_library(name: str) -> None:
    f, c = getattr(libm, name), _c(UNARY[name], 1)
    x = _inputs(name)
    expected = np.array([c(float(v)) for v in x])
    np.testing.assert_array_equal(f(x), expected)
    # a scalar gives a numpy float, as numpy's functions do, with the same bits
    assert isinstance(f(float(x[3])), np.float64)
    assert f(float(x[3])) == expected[3]


@pytest.mark.parametrize("name", sorted(BINARY))
def test_binary_is_the_c_library_and_broadcasts(name: str) -> None:
    f, c = getattr(libm, name), _c(BINARY[name], 2)
    g = np.random.default_rng(7)
    a = np.concatenate((g.uniform(-500.0, 500.0, 4000), [0.0, -0.0, 1.0, np.inf]))
    b = np.concatenate((g.uniform(-500.0, 500.0, 4000), [-0.0, 0.0, np.inf, 2.0]))
    expected = np.array([c(float(u), float(v)) for u, v in zip(a, b, strict=True)])
    np.testing.assert_array_equal(f(a, b), expected)
    # numpy's broadcasting rules and shapes, non-contiguous views included
    col, row = a[:6, None], b[10:30:4][None, :]
    out = f(col, row)
    assert out.shape == (6, 5)
    want = np.array([[c(float(u), float(v)) for v in row[0]] for u in col[:, 0]])
    np.testing.assert_array_equal(out, want)
    assert f(a[:3].reshape(3, 1, 1), 2.0).shape == (3, 1, 1)


def test_shapes_and_dtypes_follow_numpy() -> None:
    x = np.arange(12, dtype=np.int64).reshape(3, 4)[:, ::2]  # ints, not contiguous
    out = libm.sin(x)
    assert out.shape == (3, 2) and out.dtype == np.float64
    np.testing.assert_allclose(out, np.sin(x.astype(float)), rtol=1e-15, atol=0)
    assert libm.cos(np.float64(0.5)) == _c("cos", 1)(0.5)
    assert libm.sin(np.array(2.0)).shape == ()
    assert libm.arctan2([1.0, -1.0], [0.0, 0.0]).tolist() == [np.pi / 2, -np.pi / 2]
    assert libm.hypot(np.zeros((0, 3)), 1.0).shape == (0, 3)
