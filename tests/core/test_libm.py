"""`core.libm`: the engine's own transcendental functions (``pf_math.h``), checked
against references computed here in 60-digit decimal arithmetic, C99's special values,
numpy's shapes, and the constants' generator.

The references share nothing with the compiled code: pi from its printed digits, sin
and cos by their Taylor series after an exact decimal reduction, atan by its series
after halving the argument, exp, ln and sqrt from the decimal module.
"""

from __future__ import annotations

import math
import sys
from decimal import Decimal, localcontext
from pathlib import Path

import numpy as np
import pytest

from polyform_gui.core import libm

ROOT = Path(__file__).resolve().parents[2]
PI = Decimal(
    "3.14159265358979323846264338327950288419716939937510"
    "58209749445923078164062862089986280348253421170679"
)
PREC = 60


def _sin_cos(x: float) -> tuple[Decimal, Decimal]:
    with localcontext() as ctx:
        ctx.prec = PREC + 20
        d = Decimal(x)
        k = (d / (PI / 2)).to_integral_value()
        r = d - k * (PI / 2)
        s, c, term, n = Decimal(0), Decimal(0), Decimal(1), 0
        while n < 80:
            if n % 2 == 0:
                c += term * (-1 if n % 4 == 2 else 1)
            else:
                s += term * (-1 if n % 4 == 3 else 1)
            n += 1
            term = term * r / n
        q = int(k) % 4
        return [(s, c), (c, -s), (-s, -c), (-c, s)][q]


def _atan(x: Decimal) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = PREC + 20
        if x < 0:
            return -_atan(-x)
        one, halvings = Decimal(1), 0
        while x > Decimal("0.05"):
            x = x / (one + (one + x * x).sqrt())
            halvings += 1
        total, term, k, z = Decimal(0), x, 0, x * x
        while abs(term) > Decimal(10) ** -(PREC + 10):
            total += term / (2 * k + 1) * (1 if k % 2 == 0 else -1)
            term *= z
            k += 1
        return total * 2**halvings


def _atan2(y: float, x: float) -> Decimal:
    dy, dx = Decimal(y), Decimal(x)
    with localcontext() as ctx:
        ctx.prec = PREC + 20
        if x > 0:
            return _atan(dy / dx)
        if x < 0:
            return _atan(dy / dx) + (PI if y >= 0 else -PI)
        return PI / 2 if y > 0 else -PI / 2


def _ref(name: str, *args: float) -> Decimal:
    with localcontext() as ctx:
        ctx.prec = PREC + 20
        d = [Decimal(a) for a in args]
        if name == "sin":
            return _sin_cos(args[0])[0]
        if name == "cos":
            return _sin_cos(args[0])[1]
        if name == "tan":
            s, c = _sin_cos(args[0])
            return s / c
        if name == "arctan":
            return _atan(d[0])
        if name == "arcsin":
            return (
                _atan2(args[0], float(0))
                if abs(d[0]) == 1
                else _atan(d[0] / (1 - d[0] * d[0]).sqrt())
            )
        if name == "arccos":
            if d[0] == 1:
                return Decimal(0)
            return PI / 2 - _atan(d[0] / (1 - d[0] * d[0]).sqrt())
        if name == "exp":
            return d[0].exp()
        if name == "log":
            return d[0].ln()
        if name == "tanh":
            e = (2 * d[0]).exp()
            return (e - 1) / (e + 1)
        if name == "arctan2":
            return _atan2(args[0], args[1])
        if name == "hypot":
            return (d[0] * d[0] + d[1] * d[1]).sqrt()
    raise AssertionError(name)


def _ulps(got: float, want: Decimal) -> float:
    """|got - want| in units in the last place of the double nearest ``want``."""
    with localcontext() as ctx:
        ctx.prec = PREC
        ulp = math.ulp(float(want)) if float(want) != 0 else 5e-324
        return float(abs(Decimal(got) - want) / Decimal(ulp))


def _inputs(name: str) -> list[tuple[float, ...]]:
    g = np.random.default_rng(sum(map(ord, name)))
    if name in ("arcsin", "arccos"):
        x = np.concatenate((g.uniform(-1.0, 1.0, 400), 1.0 - np.exp(g.uniform(-40, -1, 60))))
    elif name == "log":
        x = np.exp(g.uniform(-700.0, 700.0, 400))
        x = np.concatenate((x, 1.0 + g.uniform(-1e-3, 1e-3, 60)))
    elif name == "exp":
        x = np.concatenate((g.uniform(-740.0, 709.0, 400), g.uniform(-1e-3, 1e-3, 60)))
    elif name == "tanh":
        x = np.concatenate((g.uniform(-25.0, 25.0, 300), g.uniform(-0.4, 0.4, 160)))
    elif name == "arctan":
        x = np.concatenate((g.uniform(-3, 3, 300), np.exp(g.uniform(-30, 30, 160))))
    elif name in ("arctan2", "hypot"):
        a = g.uniform(-500.0, 500.0, (400, 2))
        tiny = g.uniform(-1e-3, 1e-3, (60, 2)) * [[1.0, 1e6]]
        return [tuple(map(float, r)) for r in np.concatenate((a, tiny))]
    else:  # sin, cos, tan: where the engine works, and far out
        x = np.concatenate(
            (g.uniform(-7.0, 7.0, 300), g.uniform(-1e4, 1e4, 100), g.uniform(-1e6, 1e6, 60))
        )
    return [(float(v),) for v in x]


#: The largest error allowed, in units in the last place (what the functions give; the
#: C library's own are within 1).
BOUND = {
    "sin": 1.0,
    "cos": 1.0,
    "tan": 2.0,
    "arctan": 2.0,
    "arcsin": 2.0,
    "arccos": 2.0,
    "exp": 1.0,
    "log": 2.0,
    "tanh": 2.5,
    "arctan2": 2.0,
    "hypot": 1.0,
}


@pytest.mark.parametrize("name", sorted(BOUND))
def test_within_a_few_units_in_the_last_place_of_decimal_references(name: str) -> None:
    f = getattr(libm, name)
    worst = 0.0
    for args in _inputs(name):
        got = float(f(*args))
        err = _ulps(got, _ref(name, *args))
        worst = max(worst, err)
        assert err <= BOUND[name], f"{name}{args} = {got!r}: {err:.2f} ulp"
    assert worst > 0.0 or name == "hypot"  # the references are not the code's own numbers


SPECIAL = [
    # C99 Annex F's values (signed zeros, infinities, NaN in, NaN out)
    ("sin", (0.0,), 0.0), ("sin", (-0.0,), -0.0), ("sin", (math.inf,), math.nan),
    ("cos", (-0.0,), 1.0), ("cos", (math.nan,), math.nan), ("tan", (-0.0,), -0.0),
    ("arcsin", (1.0,), math.pi / 2), ("arcsin", (-1.0,), -math.pi / 2),
    ("arcsin", (-0.0,), -0.0), ("arcsin", (1.5,), math.nan),
    ("arccos", (1.0,), 0.0), ("arccos", (-1.0,), math.pi), ("arccos", (-1.5,), math.nan),
    ("arctan", (math.inf,), math.pi / 2), ("arctan", (-math.inf,), -math.pi / 2),
    ("arctan", (-0.0,), -0.0),
    ("arctan2", (0.0, 0.0), 0.0), ("arctan2", (-0.0, 0.0), -0.0),
    ("arctan2", (0.0, -0.0), math.pi), ("arctan2", (-0.0, -0.0), -math.pi),
    ("arctan2", (0.0, -3.0), math.pi), ("arctan2", (-0.0, -3.0), -math.pi),
    ("arctan2", (2.0, 0.0), math.pi / 2), ("arctan2", (-2.0, -0.0), -math.pi / 2),
    ("arctan2", (1.0, math.inf), 0.0), ("arctan2", (-1.0, math.inf), -0.0),
    ("arctan2", (1.0, -math.inf), math.pi), ("arctan2", (math.inf, math.inf), math.pi / 4),
    ("arctan2", (-math.inf, -math.inf), -3 * math.pi / 4),
    ("arctan2", (math.inf, 5.0), math.pi / 2), ("arctan2", (math.nan, 1.0), math.nan),
    ("exp", (0.0,), 1.0), ("exp", (-math.inf,), 0.0), ("exp", (math.inf,), math.inf),
    ("exp", (710.0,), math.inf), ("exp", (-746.0,), 0.0), ("exp", (math.nan,), math.nan),
    ("log", (1.0,), 0.0), ("log", (0.0,), -math.inf), ("log", (-1.0,), math.nan),
    ("log", (math.inf,), math.inf), ("log", (5e-324,), -744.4400719213812),
    ("tanh", (-0.0,), -0.0), ("tanh", (30.0,), 1.0), ("tanh", (-math.inf,), -1.0),
    ("hypot", (math.inf, math.nan), math.inf), ("hypot", (math.nan, -math.inf), math.inf),
    ("hypot", (3.0, -4.0), 5.0), ("hypot", (1e300, 1e300), 1.4142135623730952e300),
    ("hypot", (3e-320, 4e-320), 5e-320), ("hypot", (-0.0, 0.0), 0.0),
]  # fmt: skip


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize(("name", "args", "want"), SPECIAL, ids=[f"{s[0]}{s[1]}" for s in SPECIAL])
def test_special_values(name: str, args: tuple[float, ...], want: float) -> None:
    got = float(getattr(libm, name)(*args))
    if math.isnan(want):
        assert math.isnan(got)
    else:
        assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want), got


def test_the_scalar_functions_are_python_floats_with_the_array_bits() -> None:
    g = np.random.default_rng(3)
    x = g.uniform(-9.0, 9.0, 50)
    for f, arr in ((libm.fsin, libm.sin), (libm.fcos, libm.cos), (libm.ftanh, None)):
        for v in x:
            got = f(float(v))
            assert type(got) is float
            if arr is not None:
                assert got == float(arr(float(v)))
    for v in x:
        assert libm.fatan2(float(v), 1.5) == float(libm.arctan2(float(v), 1.5))
        assert libm.flog(abs(float(v))) == float(libm.log(abs(float(v))))
        assert libm.fasin(float(v) / 9.0) == float(libm.arcsin(float(v) / 9.0))
    with pytest.raises(ValueError, match="math domain error"):
        libm.flog(0.0)
    with pytest.raises(ValueError, match="math domain error"):
        libm.fasin(1.0000001)
    # as math's: nan in, nan out, no error
    assert math.isnan(libm.flog(math.nan)) and math.isnan(math.log(math.nan))
    assert math.isnan(libm.fasin(math.nan)) and math.isnan(math.asin(math.nan))
    with pytest.raises(ValueError, match="math domain error"):
        libm.flog(-math.inf)


def test_shapes_and_dtypes_follow_numpy() -> None:
    x = np.arange(12, dtype=np.int64).reshape(3, 4)[:, ::2]  # ints, not contiguous
    out = libm.sin(x)
    assert out.shape == (3, 2) and out.dtype == np.float64
    np.testing.assert_allclose(out, np.sin(x.astype(float)), rtol=1e-15, atol=0)
    assert isinstance(libm.cos(0.5), np.float64)
    assert libm.sin(np.array(2.0)).shape == ()
    assert libm.arctan2([1.0, -1.0], [0.0, 0.0]).tolist() == [np.pi / 2, -np.pi / 2]
    assert libm.hypot(np.zeros((0, 3)), 1.0).shape == (0, 3)
    a = np.random.default_rng(7).uniform(-5, 5, 40)
    col, row = a[:6, None], a[10:30:4][None, :]
    out = libm.arctan2(col, row)
    assert out.shape == (6, 5)
    want = [[float(libm.arctan2(float(u), float(v))) for v in row[0]] for u in col[:, 0]]
    np.testing.assert_array_equal(out, want)
    assert libm.hypot(a[:3].reshape(3, 1, 1), 2.0).shape == (3, 1, 1)


def test_the_header_holds_the_generators_constants() -> None:
    sys.path.insert(0, str(ROOT / "packaging"))
    try:
        import make_pf_math_constants as gen
    finally:
        sys.path.pop(0)
    header = (ROOT / "polyform_gui" / "core" / "pf_math.h").read_text()
    assert gen.block() in header
    # and the generator's pi is pi: its split parts add up to pi / 2 within 2^-150
    c = {name: v for name, v, _ in gen.constants()}
    parts = sum(Decimal(c[k]) for k in ("PF_PIO2_1", "PF_PIO2_2", "PF_PIO2_3", "PF_PIO2_3T"))
    assert abs(parts - PI / 2) < Decimal(2) ** -150
    assert float(c["PF_PIO2_HI"]) == math.pi / 2 and c["PF_ATAN_HI"][8] == math.pi / 4
