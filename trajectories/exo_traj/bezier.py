"""Bezier polynomials for the desired outputs h_d(t) (Section IX-D, eq. 45).

h_d(t) = sum_k alpha_k C(n, k) s^k (1 - s)^(n - k), s = t_bez = (t - t0) / (t1 - t0), with
degree n = 5 for the sitting domain and 6 for the standing ones. Coefficients are the
control values alpha_k, one row per output: an (ny, n + 1) array. Polynomials are evaluated
as they are for any s (no clamping to [0, 1]); the supervisor decides what happens past 1.
"""

from __future__ import annotations

from math import comb

import numpy as np

DEGREE = {"sitting": 5, "standing": 6}


def t_bez(t, t0: float, t1: float):
    """Eq. 45: the phase s = (t - t0) / (t1 - t0)."""
    if not t1 > t0:
        raise ValueError(f"need t1 > t0, got t0={t0}, t1={t1}")
    return (np.asarray(t, dtype=float) - t0) / (t1 - t0)


def bernstein(degree: int, s) -> np.ndarray:
    """The Bernstein basis b_{k,n}(s), k = 0..n: (n + 1, len(s))."""
    if degree < 0:
        raise ValueError("degree must be >= 0")
    s = np.atleast_1d(np.asarray(s, dtype=float))
    k = np.arange(degree + 1)[:, None]
    binom = np.array([comb(degree, i) for i in range(degree + 1)], dtype=float)[:, None]
    return binom * s[None, :] ** k * (1.0 - s[None, :]) ** (degree - k)


def _rate_basis(degree: int, s) -> np.ndarray:
    """d/ds of the Bernstein basis: n (b_{k-1,n-1} - b_{k,n-1}), (n + 1, len(s))."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    out = np.zeros((degree + 1, s.size))
    if degree == 0:
        return out
    low = bernstein(degree - 1, s)
    out[1:] += degree * low
    out[:-1] -= degree * low
    return out


def fit(t, values, degree: int, t0: float | None = None, t1: float | None = None, rates=None) -> np.ndarray:
    """Least-squares Bezier fit of values (ny x N, or N) sampled at times t (N).

    The phase runs over [t0, t1] (default: the first and last sample times). With `rates`
    (dvalues/dt at the same times, same shape as values) the derivative samples join the
    least squares, each weighted by (t1 - t0) so that both residuals are in the values' units.
    Returns the coefficients, (ny, degree + 1) (a 1-D input gives a 1 x (degree + 1) array).
    """
    t = np.asarray(t, dtype=float).ravel()
    values = np.atleast_2d(np.asarray(values, dtype=float))
    if values.shape[1] != t.size:
        raise ValueError(f"values must be ny x {t.size}, got {values.shape}")
    t0 = float(t[0]) if t0 is None else float(t0)
    t1 = float(t[-1]) if t1 is None else float(t1)
    s = t_bez(t, t0, t1)
    rows = [bernstein(degree, s).T]
    rhs = [values.T]
    if rates is not None:
        rates = np.atleast_2d(np.asarray(rates, dtype=float))
        if rates.shape != values.shape:
            raise ValueError(f"rates must have the shape of values {values.shape}, got {rates.shape}")
        # d/dt = (1 / T) d/ds; weighted by T the row is the s-derivative against T * rate.
        rows.append(_rate_basis(degree, s).T)
        rhs.append((t1 - t0) * rates.T)
    a = np.vstack(rows)
    if np.linalg.matrix_rank(a) < degree + 1:
        raise ValueError(f"{t.size} samples do not determine a degree-{degree} Bezier polynomial")
    coeffs, *_ = np.linalg.lstsq(a, np.vstack(rhs), rcond=None)
    return coeffs.T


def evaluate(coeffs, s, duration: float = 1.0):
    """(h, dh/dt, d2h/dt2) at phases s, each (ny, len(s)); duration = t1 - t0 (chain rule:
    d/dt = (1 / duration) d/ds)."""
    coeffs = np.atleast_2d(np.asarray(coeffs, dtype=float))
    n = coeffs.shape[1] - 1
    s = np.atleast_1d(np.asarray(s, dtype=float))
    value = coeffs @ bernstein(n, s)
    if n >= 1:
        first = n * np.diff(coeffs, axis=1) @ bernstein(n - 1, s)
    else:
        first = np.zeros_like(value)
    if n >= 2:
        second = n * (n - 1) * np.diff(coeffs, n=2, axis=1) @ bernstein(n - 2, s)
    else:
        second = np.zeros_like(value)
    return value, first / duration, second / duration**2


def fit_error(coeffs, t, values, t0: float | None = None, t1: float | None = None) -> dict:
    """Per output, the max and RMS of |h_d(t) - values| over the samples: {"max", "rms"}."""
    t = np.asarray(t, dtype=float).ravel()
    values = np.atleast_2d(np.asarray(values, dtype=float))
    t0 = float(t[0]) if t0 is None else float(t0)
    t1 = float(t[-1]) if t1 is None else float(t1)
    err = evaluate(coeffs, t_bez(t, t0, t1))[0] - values
    return {"max": np.max(np.abs(err), axis=1), "rms": np.sqrt(np.mean(err**2, axis=1))}


def reanchor(coeffs, h_start) -> np.ndarray:
    """Re-anchor at a domain start (Section IX-D): new coefficients with h_d(t0) = h_start,
    i.e. y(t0) = h0(q(t0)) - h_d(t0) = 0, and the same dh_d/dt at t0 (so ydot(t0) is the
    same as with the old coefficients): alpha_0 and alpha_1 both move by h_start - alpha_0.
    The others, and with them h_d(t1) (degree >= 2), are unchanged.
    """
    coeffs = np.atleast_2d(np.asarray(coeffs, dtype=float))
    if coeffs.shape[1] < 3:
        raise ValueError("re-anchoring keeps the end value only for degree >= 2")
    h_start = np.asarray(h_start, dtype=float).ravel()
    if h_start.size != coeffs.shape[0]:
        raise ValueError(f"h_start must have {coeffs.shape[0]} entries, got {h_start.size}")
    out = coeffs.copy()
    shift = h_start - coeffs[:, 0]
    out[:, 0] += shift
    out[:, 1] += shift
    return out
