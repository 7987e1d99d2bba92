#!/usr/bin/env python3
"""Fits the rational initial guesses of kernel/src/lambert_w.rs.

W0(x) on [0, e] as x*P(x)/Q(x), P and Q of degree 3 with P(0) = Q(0) = 1, and on
[e, 64] as P(x)/Q(x), P and Q of degree 4 with Q(0) = 1. Each fit minimises the largest
relative error against mpmath's lambertw by Lawson's iteratively reweighted least
squares on the linearised error x*P - W*Q (or P - W*Q), and prints the coefficients
(GUESS_P, GUESS_Q, GUESS_ABOVE_E_P, GUESS_ABOVE_E_Q) with the largest relative error on
the fitting points.

The kernel takes one Halley step from these guesses. From a guess eps off (relative),
the step leaves about |C| * eps**3 * W**2 relative, with C = (w+3)/(6(w+1)) -
((w+2)/(2(w+1)))**2, |C| <= 1/2: at most 8e-18 here, below the rounding floor.

Requires numpy and mpmath (pip install numpy mpmath). Run:
    python3 spec-tests/reference/fit_lambert_guess.py
"""

import mpmath as mp
import numpy as np

mp.mp.dps = 30
E = float(mp.e)


def lawson(xs, w0, numerator_has_x, degree_p, degree_q, iterations=400):
    """Best (max relative error, p, q) over Lawson iterations."""
    weights = np.ones_like(xs)
    q_previous = np.ones_like(xs)
    best = None
    for _ in range(iterations):
        columns = []
        if numerator_has_x:
            # x (1 + sum p_k x^k) - W (1 + sum q_k x^k) = 0  ->  unknowns p_1.., q_1..
            columns += [xs * xs**k for k in range(1, degree_p + 1)]
            rhs = w0 - xs
        else:
            # (sum_{k>=0} p_k x^k) - W (1 + sum q_k x^k) = 0
            columns += [xs**k for k in range(0, degree_p + 1)]
            rhs = w0
        columns += [-w0 * xs**k for k in range(1, degree_q + 1)]
        matrix = np.array(columns).T
        scale = weights / (w0 * q_previous)
        coefficients, *_ = np.linalg.lstsq(matrix * scale[:, None], rhs * scale, rcond=None)
        n_p = degree_p if numerator_has_x else degree_p + 1
        p, q = coefficients[:n_p], coefficients[n_p:]
        q_values = 1 + sum(q[k - 1] * xs**k for k in range(1, degree_q + 1))
        if numerator_has_x:
            p_values = xs * (1 + sum(p[k - 1] * xs**k for k in range(1, degree_p + 1)))
        else:
            p_values = sum(p[k] * xs**k for k in range(0, degree_p + 1))
        error = np.abs(p_values / q_values - w0) / w0
        if best is None or error.max() < best[0]:
            best = (error.max(), p.copy(), q.copy())
        weights = weights * (error + 1e-300)
        weights /= weights.sum()
        q_previous = q_values
    return best


def lambert(xs):
    return np.array([float(mp.lambertw(x).real) for x in xs])


def main():
    below = np.concatenate([np.linspace(0, E, 4000)[1:], np.geomspace(1e-12, 1e-2, 300)])
    err, p, q = lawson(below, lambert(below), True, 3, 3)
    print(f"[0, e]:  max relative error {err:.3e}")
    print("GUESS_P =", [float(v) for v in p])
    print("GUESS_Q =", [float(v) for v in q])
    above = np.linspace(E, 64.0, 6000)
    err, p, q = lawson(above, lambert(above), False, 4, 4, iterations=300)
    print(f"[e, 64]: max relative error {err:.3e}")
    print("GUESS_ABOVE_E_P =", [float(v) for v in p])
    print("GUESS_ABOVE_E_Q =", [float(v) for v in q])


if __name__ == "__main__":
    main()
