"""Plane geometry shared by the sensing, planning and simulation modules."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * math.pi


def wrap_angle(a: ArrayLike) -> NDArray[np.float64] | float:
    """Wrap angles to [-pi, pi)."""
    if np.isscalar(a):
        # np.isscalar also admits str and bytes, which float() rejects, as it should.
        return (float(a) + math.pi) % TWO_PI - math.pi  # type: ignore[arg-type]
    return (np.asarray(a, dtype=float) + math.pi) % TWO_PI - math.pi


def as_rows(a: ArrayLike, width: int, name: str) -> NDArray[np.float64]:
    """``a`` as a float (n, width) array (one row may be given alone), or ValueError."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 1 and arr.shape[0] == width:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape (n, {width}), got {arr.shape}")
    return arr


def _as_points(a: ArrayLike, name: str) -> NDArray[np.float64]:
    return as_rows(a, 2, name)


def ray_disc_distance(
    origins: ArrayLike, directions: ArrayLike, centres: ArrayLike, radius: float | ArrayLike
) -> NDArray[np.float64]:
    """Distance along each ray to its first crossing of each disc's boundary, shape (M, K).

    ``radius`` is one for all discs, or one per disc (K,).

    ``directions`` must be unit vectors. Solves |o + t u - c| = r for the smaller root t >= 0.
    A ray that misses, or whose disc lies behind its origin, gets inf. A ray that starts
    inside (or on) a disc also gets inf for that disc: a LIDAR inside a robot's body is an
    overlap the simulation reports elsewhere, and a robot's own disc must never block its
    own beams (callers exclude it anyway).
    """
    o = _as_points(origins, "origins")
    u = _as_points(directions, "directions")
    c = _as_points(centres, "centres")
    if o.shape[0] != u.shape[0]:
        raise ValueError("origins and directions must have the same length")
    rel = c[None, :, :] - o[:, None, :]  # (M, K, 2)
    b = np.einsum("mkd,md->mk", rel, u)  # projection of the centre on the ray
    r = np.asarray(radius, dtype=float)
    c2 = np.einsum("mkd,mkd->mk", rel, rel) - r * r
    return _smaller_root(b, c2)


def _smaller_root(b: NDArray[np.float64], c2: NDArray[np.float64]) -> NDArray[np.float64]:
    """First t >= 0 with t^2 - 2 b t + c2 = 0, inf if none or if the origin is inside."""
    disc = b * b - c2
    hit = (disc >= 0.0) & (c2 > 0.0) & (b > 0.0)
    t = np.full(np.broadcast(b, c2).shape, np.inf)
    # c2 / (b + sqrt) is the smaller root without cancellation when b >> r
    np.divide(c2, b + np.sqrt(np.where(hit, disc, 0.0)), out=t, where=hit)
    return t


def ray_segment_distance(
    origins: ArrayLike, directions: ArrayLike, a: ArrayLike, b: ArrayLike
) -> NDArray[np.float64]:
    """Distance along each ray to each segment [a_s, b_s], shape (M, S); inf when missed.

    Rays parallel to a segment never hit it (a grazing beam has no return).
    """
    o = _as_points(origins, "origins")
    u = _as_points(directions, "directions")
    a_ = _as_points(a, "a")
    e = _as_points(b, "b") - a_  # segment direction, not normalised
    if o.shape[0] != u.shape[0] or a_.shape[0] != e.shape[0]:
        raise ValueError("origins/directions and a/b must pair up")
    # o + t u = a + s e  ->  solve with 2-D cross products
    denom = u[:, 0:1] * e[None, :, 1] - u[:, 1:2] * e[None, :, 0]  # u x e, (M, S)
    w = a_[None, :, :] - o[:, None, :]  # (M, S, 2)
    t_num = w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]  # w x e
    s_num = w[..., 0] * u[:, 1:2] - w[..., 1] * u[:, 0:1]  # w x u
    ok = np.abs(denom) > 1e-12
    safe = np.where(ok, denom, 1.0)
    t = t_num / safe
    s = s_num / safe
    hit = ok & (t >= 0.0) & (s >= 0.0) & (s <= 1.0)
    return np.where(hit, t, np.inf)


def arena_walls(width: float, height: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The four walls of [0, width] x [0, height] as segment end points (a, b), each (4, 2).

    Order: bottom, right, top, left (anticlockwise).
    """
    w, h = float(width), float(height)
    corners = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
    return corners.copy(), np.roll(corners, -1, axis=0)
