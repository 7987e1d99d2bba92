#!/usr/bin/env python3
"""Reference quantiles of the Henyey-Greenstein phase function (method §2).

Writes hg_quantiles.csv beside this script; kernel/tests/phase.rs reads it with
include_str!. Self-contained: needs only python3 and mpmath (tested with mpmath 1.3).

Every input is an exact f32: g and xi are chosen as decimals, rounded to the nearest f32
(through struct packing), and the reference is computed at that exact binary value, so the
table tests the kernel's arithmetic and nothing else.

The quantile comes from the TEXTBOOK inverse CDF

    cos = (1 / 2g) (1 + g^2 - ((1 - g^2) / (1 - g + 2 g xi))^2)        (g != 0)
    cos = 2 xi - 1                                                     (g == 0)

evaluated with mp.dps = 50 (the textbook form loses about log10(1/|g|) digits to
cancellation at small |g|, and 1 - cos loses log10(1/(1 - cos)) more; 50 digits leave more
than 25 for every row). As a check, each row is recomputed from the kernel's product form
(method §2: a = 1 - cos, b = 1 + cos as products of positive factors) and the two must
agree to 1e-22 relative, else the script fails.

Columns:
  g_bits_hex, xi_bits_hex   the f32 inputs as IEEE-754 bit patterns (the test uses these)
  g, xi                     the same values as exact-enough decimals (for humans)
  cos_ref                   cos(theta) = the quantile at xi
  one_minus_cos_ref         a = 1 - cos(theta)
  one_plus_cos_ref          b = 1 + cos(theta)
  sin2_ref                  sin^2(theta) = a b
  pdf_ref                   p(cos theta) = (1/4pi)(1 - g^2)/(1 + g^2 - 2g cos)^(3/2) at cos_ref
  cos_f32_bits_hex          cos_ref rounded to the nearest f32 (round-half-even, 24 bits)
  xi_at_cos_f32             the CDF evaluated exactly at that f32 cos (tests the inverse)
"""

import os
import struct

import mpmath
from mpmath import mp, mpf

mp.dps = 50

G_VALUES = [
    "-0.99999994",  # -(1 - 2^-24), the kernel's clamp bound
    "-0.999999", "-0.999", "-0.99", "-0.9", "-0.5", "-1e-3", "-1e-6", "-1e-7",
    "0",
    "1e-7", "1e-6", "1e-4", "1e-3", "0.3", "0.5", "0.9", "0.99", "0.999", "0.999999",
    "0.99999994",  # 1 - 2^-24
]

# 0, the RNG grid's extremes (2^-24 and 1 - 2^-24 = 0x3f7fffff), and values between,
# some on the 2^-24 grid of rng::unit_f32 and some (1e-6, 1e-3) off it.
XI_VALUES = [
    "0", "5.9604644775390625e-8", "1e-6", "1e-3", "0.1", "0.25", "0.3", "0.5", "0.7",
    "0.75", "0.9", "0.999", "0.999999", "0.99999994",
]
# 16 more points of the 2^-24 grid, spread by the golden ratio (k * 0x9E3779B9 mod 2^24).
XI_VALUES += [repr(((k * 0x9E3779B9) % (1 << 24)) / float(1 << 24)) for k in range(1, 17)]


def f32_bits(x):
    """Bits of the f32 nearest to the Python float x."""
    return struct.unpack(">I", struct.pack(">f", x))[0]


def f32_from_bits(bits):
    """The exact value of an f32, as an mpf."""
    return mpf(struct.unpack(">f", struct.pack(">I", bits))[0])


def round_to_f32_bits(x):
    """Correctly rounded f32 of an mpf in the normal range (no double rounding)."""
    if x == 0:
        return 0x80000000 if mpmath.sign(x) < 0 else 0
    with mp.workprec(24):
        r = +x  # mpmath rounds to nearest, ties to even, at 24 bits
    f = float(r)  # exact: 24 bits fit a double
    assert mpf(f) == r
    return f32_bits(f)


def textbook_cos(g, xi):
    if g == 0:
        return 2 * xi - 1
    t = (1 - g * g) / (1 - g + 2 * g * xi)
    return (1 + g * g - t * t) / (2 * g)


def product_ends(g, xi):
    d = 1 - g + 2 * g * xi
    a = 2 * (1 - xi) * (1 - g) ** 2 * (1 + g * xi) / d**2
    b = 2 * xi * (1 + g) ** 2 * (1 - g + g * xi) / d**2
    return a, b


def pdf(g, cos):
    return (1 - g * g) / (4 * mp.pi * (1 + g * g - 2 * g * cos) ** mpf(1.5))


def cdf(g, cos):
    """P(cos theta' <= cos), the exact HG CDF, written without dividing by g."""
    dd = 1 + g * g - 2 * g * cos
    sd = mpmath.sqrt(dd)
    return (1 - g) * (1 + cos) / (sd * ((1 + g) + sd))


def fmt(x):
    return mpmath.nstr(x, 21, min_fixed=1, max_fixed=0)


def close(x, y, rel):
    if x == y:
        return True
    return abs(x - y) <= rel * max(abs(x), abs(y))


def main():
    rows = []
    for gs in G_VALUES:
        gb = f32_bits(float(gs))
        g = f32_from_bits(gb)
        for xs in XI_VALUES:
            xb = f32_bits(float(xs))
            xi = f32_from_bits(xb)
            assert 0 <= xi < 1
            cos = textbook_cos(g, xi)
            a = 1 - cos
            b = 1 + cos
            pa, pb = product_ends(g, xi)
            assert close(a, pa, mpf("1e-22")), (gs, xs, a, pa)
            assert close(b, pb, mpf("1e-22")), (gs, xs, b, pb)
            # Keep the product form's ends (they carry the digits that the textbook form
            # cancels away); cos itself from the textbook form.
            a, b = pa, pb
            sin2 = a * b
            p = pdf(g, cos)
            cb = round_to_f32_bits(cos)
            xi_c = cdf(g, f32_from_bits(cb))
            rows.append(
                [
                    f"{gb:08x}", f"{xb:08x}", fmt(g), fmt(xi), fmt(cos), fmt(a), fmt(b),
                    fmt(sin2), fmt(p), f"{cb:08x}", fmt(xi_c),
                ]
            )
    # Sanity: the CDF at the exact quantile is xi.
    g = f32_from_bits(f32_bits(0.9))
    xi = mpf("0.3")
    assert close(cdf(g, textbook_cos(g, xi)), xi, mpf("1e-40"))

    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hg_quantiles.csv")
    header = [
        "g_bits_hex", "xi_bits_hex", "g", "xi", "cos_ref", "one_minus_cos_ref",
        "one_plus_cos_ref", "sin2_ref", "pdf_ref", "cos_f32_bits_hex", "xi_at_cos_f32",
    ]
    with open(out, "w", newline="\n") as f:
        f.write("# Henyey-Greenstein quantile references, method §2.\n")
        f.write("# Generated by hg_reference.py (mpmath, 50 digits); do not edit by hand.\n")
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(r) + "\n")


if __name__ == "__main__":
    main()
