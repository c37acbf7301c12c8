"""Plane geometry shared by the sensing, planning and simulation modules."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

TWO_PI = 2.0 * math.pi


def wrap_angle(a: ArrayLike) -> NDArray[np.float64] | float:
    """Wrap angles to [-pi, pi).

    Parameters
    ----------
    a : float or array_like
        Angles in radians.

    Returns
    -------
    float or numpy.ndarray
        The same angles moved by whole turns into [-pi, pi): a float for a scalar, a
        float array of the same shape otherwise.

    Examples
    --------
    >>> import math
    >>> round(wrap_angle(3 * math.pi / 2), 6)
    -1.570796
    >>> wrap_angle([math.pi, -math.pi, 0.5]).round(6).tolist()
    [-3.141593, -3.141593, 0.5]
    """
    if np.isscalar(a):
        # np.isscalar also admits str and bytes, which float() rejects, as it should.
        return (float(a) + math.pi) % TWO_PI - math.pi  # type: ignore[arg-type]
    out: NDArray[np.float64] | float = (np.asarray(a, dtype=float) + math.pi) % TWO_PI - math.pi
    return out


def as_rows(a: ArrayLike, width: int, name: str) -> NDArray[np.float64]:
    """``a`` as a float array of rows of ``width`` numbers.

    Parameters
    ----------
    a : array_like
        Shape (n, width), or one row of shape (width,).
    width : int
        The number of columns each row must have.
    name : str
        What ``a`` is, for the error message.

    Returns
    -------
    numpy.ndarray
        Float array of shape (n, width); a single row becomes shape (1, width).

    Raises
    ------
    ValueError
        If ``a`` has any other shape; the message names ``name`` and the shape.

    Examples
    --------
    >>> as_rows([1, 2], 2, "point").tolist()
    [[1.0, 2.0]]
    >>> as_rows([[1, 2, 3]], 2, "point")
    Traceback (most recent call last):
    ...
    ValueError: point must have shape (n, 2), got (1, 3)
    """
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
    """Distance along each ray to its first crossing of each disc's boundary.

    Solves ``norm(o + t u - c) = r`` for the smaller root ``t >= 0``. A ray that misses,
    or whose disc lies behind its origin, gets inf. A ray that starts inside (or on) a
    disc also gets inf for that disc: a LIDAR inside a robot's body is an overlap the
    simulation reports elsewhere, and a robot's own disc must never block its own beams
    (callers exclude it anyway).

    Parameters
    ----------
    origins : array_like
        Ray origins, shape (M, 2).
    directions : array_like
        Unit direction vectors, shape (M, 2).
    centres : array_like
        Disc centres, shape (K, 2).
    radius : float or array_like
        One radius for all discs, or one per disc, shape (K,).

    Returns
    -------
    numpy.ndarray
        Shape (M, K): the distance along ray m to disc k, inf where it does not hit.

    Raises
    ------
    ValueError
        If an array has the wrong shape, or origins and directions differ in length.

    Examples
    --------
    A ray from the origin along +x meets a unit disc centred at (5, 0) at 4 and misses
    one centred at (5, 3):

    >>> ray_disc_distance([[0, 0]], [[1, 0]], [[5, 0], [5, 3]], 1.0).tolist()
    [[4.0, inf]]
    """
    o = _as_points(origins, "origins")
    u = _as_points(directions, "directions")
    c = _as_points(centres, "centres")
    if o.shape[0] != u.shape[0]:
        raise ValueError("origins and directions must have the same length")
    rel = c[None, :, :] - o[:, None, :]  # (M, K, 2)
    # the two-term sums written out (einsum's vector loops may fuse multiply and add on
    # some CPUs): the projection of the centre on the ray, and its squared distance
    b = rel[:, :, 0] * u[:, None, 0] + rel[:, :, 1] * u[:, None, 1]
    r = np.asarray(radius, dtype=float)
    c2 = (rel[:, :, 0] * rel[:, :, 0] + rel[:, :, 1] * rel[:, :, 1]) - r * r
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
    """Distance along each ray to each segment from ``a[s]`` to ``b[s]``.

    Rays parallel to a segment never hit it (a grazing beam has no return).

    Parameters
    ----------
    origins : array_like
        Ray origins, shape (M, 2).
    directions : array_like
        Unit direction vectors, shape (M, 2).
    a, b : array_like
        The segments' end points, each of shape (S, 2).

    Returns
    -------
    numpy.ndarray
        Shape (M, S): the distance along ray m to segment s, inf where it misses.

    Raises
    ------
    ValueError
        If an array has the wrong shape, or the pairs differ in length.

    Examples
    --------
    >>> ray_segment_distance([[0, 0]], [[1, 0]], [[3, -1], [3, 1]], [[3, 1], [3, 2]]).tolist()
    [[3.0, inf]]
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
    """The four walls of the arena [0, width] x [0, height] as segments.

    Parameters
    ----------
    width, height : float
        The arena's size in arena units.

    Returns
    -------
    a, b : numpy.ndarray
        Each of shape (4, 2): the walls' start and end points, in the order bottom,
        right, top, left (anticlockwise).

    Examples
    --------
    >>> a, b = arena_walls(500, 300)
    >>> a.tolist()
    [[0.0, 0.0], [500.0, 0.0], [500.0, 300.0], [0.0, 300.0]]
    >>> b[0].tolist()
    [500.0, 0.0]
    """
    w, h = float(width), float(height)
    corners = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
    return corners.copy(), np.roll(corners, -1, axis=0)
