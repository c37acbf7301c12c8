"""The constants of polyform_gui/core/pf_math.h, from exact arithmetic.

    python packaging/make_pf_math_constants.py          # print the block
    python packaging/make_pf_math_constants.py --write  # replace it in pf_math.h

pi comes from its first 100 decimal digits (the constants need about 160 bits), ln 2
and atan(j / 8) from their series in 80-digit decimal arithmetic; each double is the
nearest to its exact value (``float(Fraction)`` rounds correctly), and each "split"
constant keeps only the leading bits of its value (so that a product by a small whole
number is exact). tests/core/test_libm.py checks the header's block against this
script's output and the functions against decimal references.
"""

from __future__ import annotations

import argparse
import decimal
from decimal import Decimal
from fractions import Fraction
from math import factorial
from pathlib import Path

HEADER = Path(__file__).resolve().parent.parent / "polyform_gui" / "core" / "pf_math.h"
BEGIN = "/* BEGIN CONSTANTS (packaging/make_pf_math_constants.py) */"
END = "/* END CONSTANTS */"

PI_DIGITS = (
    "3.14159265358979323846264338327950288419716939937510"
    "58209749445923078164062862089986280348253421170679"
)
PI = Fraction(Decimal(PI_DIGITS))


def _split(value: Fraction, bits: int) -> Fraction:
    """``value`` (> 0) truncated to its leading ``bits`` bits: a double, exactly."""
    e = 0
    while value >= 2**e:
        e += 1
    while value < 2 ** (e - 1):
        e -= 1
    unit = Fraction(2) ** (e - bits)  # value in [2^(e-1), 2^e): bits bits above unit
    return (value // unit) * unit


def _atan(x: Fraction) -> Fraction:
    """atan(x) for 0 <= x <= 1, to about 75 digits."""
    with decimal.localcontext() as ctx:
        ctx.prec = 80
        d = Decimal(x.numerator) / Decimal(x.denominator)
        one = Decimal(1)
        for _ in range(3):  # atan(x) = 2 atan(x / (1 + sqrt(1 + x^2))): x below 0.1
            d = d / (one + (one + d * d).sqrt())
        total, term, k, z = Decimal(0), d, 0, d * d
        while abs(term) > Decimal("1e-78"):
            total += term / (2 * k + 1) * (1 if k % 2 == 0 else -1)
            term *= z
            k += 1
        return Fraction(total * 8)


def _ln2() -> Fraction:
    """ln 2 = 2 atanh(1/3), to about 75 digits."""
    with decimal.localcontext() as ctx:
        ctx.prec = 80
        third = Decimal(1) / 3
        total, term, k = Decimal(0), third, 0
        while term > Decimal("1e-78"):
            total += term / (2 * k + 1)
            term *= third * third
            k += 1
        return Fraction(total * 2)


def constants() -> list[tuple[str, float | list[float], str]]:
    """(name, value or values, comment) of every constant, in the header's order."""
    pio2 = PI / 2
    p1 = _split(pio2, 33)
    p2 = _split(pio2 - p1, 33)
    p3 = _split(pio2 - p1 - p2, 33)
    ln2 = _ln2()
    ln2_hi = _split(ln2, 32)
    atans = [_atan(Fraction(j, 8)) for j in range(9)]
    out: list[tuple[str, float | list[float], str]] = [
        ("PF_INV_PIO2", float(1 / pio2), "2 / pi"),
        ("PF_PIO2_1", float(p1), "pi / 2: its first 33 bits"),
        ("PF_PIO2_2", float(p2), "the next 33"),
        ("PF_PIO2_3", float(p3), "the next 33"),
        ("PF_PIO2_3T", float(pio2 - p1 - p2 - p3), "the rest, rounded"),
        ("PF_PIO2_HI", float(pio2), "pi / 2, rounded"),
        ("PF_PIO2_LO", float(pio2 - Fraction(float(pio2))), "pi / 2 - PF_PIO2_HI"),
        ("PF_PI_HI", float(PI), "pi, rounded"),
        ("PF_PI_LO", float(PI - Fraction(float(PI))), "pi - PF_PI_HI"),
        ("PF_3PIO4", float(3 * PI / 4), "3 pi / 4, rounded"),
        ("PF_LN2_HI", float(ln2_hi), "ln 2: its first 32 bits"),
        ("PF_LN2_LO", float(ln2 - ln2_hi), "ln 2 - PF_LN2_HI, rounded"),
        ("PF_INV_LN2", float(1 / ln2), "1 / ln 2"),
        ("PF_ATAN_HI", [float(a) for a in atans], "atan(j / 8), rounded"),
        (
            "PF_ATAN_LO",
            [float(a - Fraction(float(a))) for a in atans],
            "atan(j / 8) - PF_ATAN_HI[j], rounded",
        ),
        (
            "PF_SIN_C",
            [float(Fraction((-1) ** k, factorial(2 * k + 1))) for k in range(1, 9)],
            "(-1)^k / (2k + 1)!, k = 1..8",
        ),
        (
            "PF_COS_C",
            [float(Fraction((-1) ** k, factorial(2 * k))) for k in range(2, 10)],
            "(-1)^k / (2k)!, k = 2..9",
        ),
        (
            "PF_ATAN_C",
            [float(Fraction((-1) ** k, 2 * k + 1)) for k in range(1, 8)],
            "(-1)^k / (2k + 1), k = 1..7",
        ),
        (
            "PF_ATANH_C",
            [float(Fraction(1, 2 * k + 1)) for k in range(1, 12)],
            "1 / (2k + 1), k = 1..11",
        ),
        (
            "PF_EXP_C",
            [float(Fraction(1, factorial(k))) for k in range(2, 15)],
            "1 / k!, k = 2..14",
        ),
    ]
    return out


def block() -> str:
    """The header's block of constants, between its markers."""
    lines = [BEGIN]
    for name, value, comment in constants():
        if isinstance(value, list):
            body = ", ".join(repr(v) for v in value)
            lines.append(f"static const double {name}[{len(value)}] = {{{body}}};  /* {comment} */")
        else:
            lines.append(f"static const double {name} = {value!r};  /* {comment} */")
    lines.append(END)
    return "\n".join(lines)


def main() -> None:
    """Print the block, or write it into pf_math.h between its markers."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="replace the block in pf_math.h")
    args = ap.parse_args()
    text = block()
    if not args.write:
        print(text)
        return
    src = HEADER.read_text()
    head, rest = src.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    HEADER.write_text(head + text + tail)


if __name__ == "__main__":
    main()
