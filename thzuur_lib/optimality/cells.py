"""A grid of square cells over the permitted region, and certified values on its cells.

The grid has spacing ``h`` (m) and is anchored at q_I (a cell centre).  A cell
is kept when its square meets the disc ``||q - q_b|| <= R2`` (C14).  For a
square (or any axis-aligned box) the largest gain to a point is the gain at
the box's distance from that point, so the priced slot value of user ``k``
on the box is at most :func:`~thzuur_lib.optimality.slot.slot_value` at the
two largest gains (:meth:`CellGrid.box_values`).

Values are refined lazily (:class:`CellValues`): a cell first carries the
bound of a coarse box that contains it (``2^levels`` cells a side), and is
refined, through the intermediate levels, only when a search asks for it.
Every value held is a valid upper bound at every stage.
"""
from __future__ import annotations

import numpy as np

from ..params import Params
from .prices import Prices
from .slot import estimate_slot_value, slot_value
from .static import gain_at

__all__ = ["CellGrid", "CellValues", "box_distance", "box_far", "box_min_distance_sum",
           "box_slot_values", "estimate_cell_values"]


def box_distance(x0, x1, y0, y1, point) -> np.ndarray:
    """Distance (m) from a point to boxes ``[x0, x1] x [y0, y1]`` (arrays, m)."""
    px, py = float(point[0]), float(point[1])
    dx = np.maximum(np.maximum(x0 - px, px - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - py, py - y1), 0.0)
    return np.hypot(dx, dy)


def box_far(x0, x1, y0, y1, point) -> np.ndarray:
    """Largest distance (m) from a point to the points of boxes ``[x0, x1] x [y0, y1]``."""
    px, py = float(point[0]), float(point[1])
    return np.hypot(np.maximum(np.abs(x0 - px), np.abs(x1 - px)),
                    np.maximum(np.abs(y0 - py), np.abs(y1 - py)))


def _edge_min_sum(ax, ay, bx, by, p1, p2):
    """Least ``|x - p1| + |x - p2|`` (m) over segments from ``(ax, ay)`` to ``(bx, by)``.

    The sum is convex along the segment, so its least value is at the
    clipped minimiser over the whole line: the point where the line meets
    ``p1 p2`` (or ``p1`` and the mirror image of ``p2`` when both lie on one
    side of the line).
    """
    dx, dy = bx - ax, by - ay
    L2 = np.maximum(dx * dx + dy * dy, 1e-300)
    nx, ny = -dy, dx                               # a normal of the line
    s1 = (p1[0] - ax) * nx + (p1[1] - ay) * ny
    s2 = (p2[0] - ax) * nx + (p2[1] - ay) * ny
    # mirror p2 when it lies on p1's side (strictly)
    same = s1 * s2 > 0
    f = np.where(same, 2 * s2 / L2, 0.0)
    qx, qy = p2[0] - f * nx, p2[1] - f * ny
    # intersection of the line with the segment p1 -> q, as a parameter t of the edge
    ex, ey = qx - p1[0], qy - p1[1]
    den = dx * ey - dy * ex
    ok = np.abs(den) > 1e-12 * (np.hypot(dx, dy) * np.hypot(ex, ey) + 1e-300)
    num = (p1[0] - ax) * ey - (p1[1] - ay) * ex
    # parallel only when p1, p2 and the edge are collinear: then p1's projection is a minimiser
    t_p1 = ((p1[0] - ax) * dx + (p1[1] - ay) * dy) / L2
    t = np.clip(np.where(ok, num / np.where(ok, den, 1.0), t_p1), 0.0, 1.0)
    x, y = ax + t * dx, ay + t * dy
    return np.hypot(x - p1[0], y - p1[1]) + np.hypot(x - p2[0], y - p2[1])


def box_min_distance_sum(x0, x1, y0, y1, p1, p2) -> np.ndarray:
    """Least ``|x - p1| + |x - p2|`` (m) over boxes ``[x0, x1] x [y0, y1]``.

    At least ``|p1 - p2|`` (triangle inequality), reached when the segment
    ``p1 p2`` meets the box; otherwise the least value of the four edges.
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    edges = [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
    m = np.minimum.reduce([_edge_min_sum(*e, p1, p2) for e in edges])
    inside = (x0 <= p1[0]) & (p1[0] <= x1) & (y0 <= p1[1]) & (p1[1] <= y1)
    return np.maximum(np.where(inside, float(np.linalg.norm(p1 - p2)), m),
                      float(np.linalg.norm(p1 - p2)))


def box_slot_values(x0, x1, y0, y1, u, w, nu, params: Params, pieces: int = 2,
                    tol: float = 1e-3) -> np.ndarray:
    """Certified upper bounds on priced slot values over boxes (m), one user per box.

    Parameters
    ----------
    x0, x1, y0, y1 : (M,) arrays, m
        The boxes.
    u : (M, 2) or (2,) array, m
        The user served in each box.
    w, nu : (M,) and (M, 3) arrays (or broadcastable)
        Weight and prices of each box's user.

    Notes
    -----
    With ``d_b`` and ``d_k`` the distances to the BS and to the user, a point
    of the box has ``d_b >= a``, ``d_k >= b`` (the box's distances) and
    ``d_b + d_k >= S`` (:func:`box_min_distance_sum`), and the value decreases
    in both distances; so it is at most the value on the line ``d_b + d_k = S``
    between ``d_b = max(a, S - B)`` and ``min(A, S - b)`` (``A``, ``B`` the
    largest distances), bounded on ``pieces`` pieces of that line.
    """
    M = len(x0)
    u = np.broadcast_to(np.asarray(u, dtype=float), (M, 2))
    qb = np.asarray(params.q_b, dtype=float)
    a, A = box_distance(x0, x1, y0, y1, qb), box_far(x0, x1, y0, y1, qb)
    b = np.empty(M)
    B = np.empty(M)
    S = np.empty(M)
    for pt in np.unique(u, axis=0):  # one pass per distinct user
        sel = np.all(u == pt, axis=1)
        b[sel] = box_distance(x0[sel], x1[sel], y0[sel], y1[sel], pt)
        B[sel] = box_far(x0[sel], x1[sel], y0[sel], y1[sel], pt)
        S[sel] = box_min_distance_sum(x0[sel], x1[sel], y0[sel], y1[sel], qb, pt)
    lo = np.maximum(a, S - B)
    hi = np.maximum(np.minimum(A, S - b), lo)
    t = np.linspace(0.0, 1.0, pieces + 1)
    r0 = lo[:, None] + (hi - lo)[:, None] * t[:-1]
    r1 = lo[:, None] + (hi - lo)[:, None] * t[1:]
    dk = np.maximum(b[:, None], S[:, None] - r1)
    w = np.repeat(np.broadcast_to(np.asarray(w, dtype=float), (M,)), pieces)
    nu = np.repeat(np.broadcast_to(np.asarray(nu, dtype=float), (M, 3)), pieces, axis=0)
    up = slot_value(gain_at(dk.ravel(), params), gain_at(r0.ravel(), params), w, nu, params,
                    tol=tol).upper
    return up.reshape(r0.shape).max(axis=1)


class CellGrid:
    """Square cells of side ``h`` (m) over the disc of C14, centred on q_I's lattice.

    Attributes
    ----------
    h : float, m
    xs, ys : 1-D arrays, m
        Centre coordinates of the columns and rows.
    inside : (nx, ny) bool array
        Cells whose square meets the permitted disc.
    start : (int, int)
        Index of the cell centred at q_I.
    """

    def __init__(self, params: Params, h: float):
        if not h > 0:
            raise ValueError(f"cell size h must be > 0 m, got {h!r}")
        self.params = params
        self.h = float(h)
        qI = np.asarray(params.q_I, dtype=float)
        qb = np.asarray(params.q_b, dtype=float)
        reach = params.R2 + h
        i_lo = int(np.floor((qb[0] - reach - qI[0]) / h))
        i_hi = int(np.ceil((qb[0] + reach - qI[0]) / h))
        j_lo = int(np.floor((qb[1] - reach - qI[1]) / h))
        j_hi = int(np.ceil((qb[1] + reach - qI[1]) / h))
        self.xs = qI[0] + h * np.arange(i_lo, i_hi + 1)
        self.ys = qI[1] + h * np.arange(j_lo, j_hi + 1)
        self.start = (-i_lo, -j_lo)
        X, Y = np.meshgrid(self.xs, self.ys, indexing="ij")
        self.X, self.Y = X, Y
        self.inside = box_distance(X - h / 2, X + h / 2, Y - h / 2, Y + h / 2, qb) <= params.R2
        self.shape = X.shape

    # ------------------------------------------------------------ geometry
    def boxes(self, level, i, j):
        """Bounds ``(x0, x1, y0, y1)`` (m) of the level-``level`` boxes holding cells ``(i, j)``."""
        s = np.left_shift(1, np.asarray(level))
        i0 = (np.asarray(i) // s) * s
        j0 = (np.asarray(j) // s) * s
        h = self.h
        x0 = self.xs[0] + h * i0 - h / 2
        y0 = self.ys[0] + h * j0 - h / 2
        return x0, x0 + s * h, y0, y0 + s * h

    def moves(self) -> tuple[list, np.ndarray]:
        """Cell offsets one slot can reach and the least power (W) of each move.

        An offset ``(di, dj)`` is kept when the two squares are at most
        ``v_max dt`` apart; its speed lies in ``[d_min, min(d_max, v_max dt)] / dt``
        with ``d_min``, ``d_max`` the least and largest distance between
        points of the squares, and its power is
        :func:`~thzuur_lib.optimality.flight.flight_power_floor` there.
        """
        from .flight import flight_power_floor
        p, h = self.params, self.h
        step = p.v_max * p.dt
        R = int(np.ceil(step / h)) + 1
        offs, lo, hi = [], [], []
        for di in range(-R, R + 1):
            for dj in range(-R, R + 1):
                dmin = np.hypot(max(abs(di) * h - h, 0.0), max(abs(dj) * h - h, 0.0))
                if dmin <= step:
                    offs.append((di, dj))
                    lo.append(dmin / p.dt)
                    hi.append(min(np.hypot(abs(di) * h + h, abs(dj) * h + h), step) / p.dt)
        return offs, flight_power_floor(np.array(lo), np.array(hi), p)

    def slot_radius(self, n: int, N: int | None = None) -> float:
        """How far (m) from q_I the UAV can be at slot ``n`` (0-based): ``v_max dt min(n, N-1-n)``.

        C10 pins slots 0 and N-1 to q_I, and C11 with C12 limits each step to ``v_max dt``.
        """
        p = self.params
        N = p.N if N is None else N
        return p.v_max * p.dt * min(n, N - 1 - n)

    def start_distance(self) -> np.ndarray:
        """Distance (m) from q_I to each cell's square, ``(nx, ny)``."""
        h, (x, y) = self.h, self.params.q_I
        return np.hypot(np.maximum(np.abs(self.X - x) - h / 2, 0.0),
                        np.maximum(np.abs(self.Y - y) - h / 2, 0.0))


class CellValues:
    """Certified per-user values on the cells of a grid for fixed prices, refined on demand.

    Parameters
    ----------
    grid : CellGrid
    ue : (K, 2) array, m
    prices : Prices
    levels : int
        The coarsest boxes have ``2^levels`` cells a side.
    tol : float
        Tolerance of :func:`slot_value` (absolute, bps/Hz times the weight).
    """

    def __init__(self, grid: CellGrid, ue, prices: Prices, levels: int = 3, tol: float = 1e-3,
                 pieces: int = 2):
        self.grid, self.ue, self.prices = grid, np.asarray(ue, dtype=float), prices
        self.tol, self.pieces = tol, pieces
        K = self.ue.shape[0]
        self.level = np.full(grid.shape, levels, dtype=int)   # level of each cell's bound
        self.upper = np.zeros((K,) + grid.shape)
        self.evaluations = 0
        ii, jj = np.nonzero(grid.inside)
        s = 1 << levels
        keys = np.unique(np.stack([ii // s, jj // s], axis=1), axis=0)
        vals = self._values(levels, keys[:, 0] * s, keys[:, 1] * s)
        pos = {tuple(k): n for n, k in enumerate(map(tuple, keys))}
        n_of = np.array([pos[(a // s, b // s)] for a, b in zip(ii, jj)])
        self.upper[:, ii, jj] = vals[:, n_of]

    def _values(self, level, i, j) -> np.ndarray:
        """Certified values ``(K, M)`` on the level-``level`` boxes holding cells ``(i, j)``."""
        x0, x1, y0, y1 = self.grid.boxes(level, i, j)
        K, M = self.ue.shape[0], len(x0)
        rep = lambda z: np.tile(z, K)  # noqa: E731 - rows: user-major
        nus = np.array([self.prices.slot(k) for k in range(K)])
        out = box_slot_values(rep(x0), rep(x1), rep(y0), rep(y1), np.repeat(self.ue, M, axis=0),
                              np.repeat(self.prices.w, M), np.repeat(nus, M, axis=0),
                              self.grid.params, pieces=self.pieces, tol=self.tol)
        self.evaluations += K * M * self.pieces
        return out.reshape(K, M)

    def value(self) -> np.ndarray:
        """``V(c) = max(0, max_k upper_k(c))`` on the grid, ``-inf`` outside the disc."""
        v = np.maximum(self.upper.max(axis=0), 0.0)
        return np.where(self.grid.inside, v, -np.inf)

    def exact(self, cells) -> np.ndarray:
        """Whether cells (an ``(M, 2)`` index array) carry their own (level-0) bound."""
        cells = np.asarray(cells)
        return self.level[cells[:, 0], cells[:, 1]] == 0

    def refine(self, cells) -> int:
        """Refine the given cells one level, with their siblings.

        The level-``L`` box each cell's bound comes from is split into its four
        level-``L-1`` boxes; each is bounded, and every cell in it takes the
        smaller of its value and that bound (one batched evaluation for all).
        Returns the number of boxes bounded.
        """
        cells = np.unique(np.asarray(cells).reshape(-1, 2), axis=0)
        lev = self.level[cells[:, 0], cells[:, 1]]
        cells, lev = cells[lev > 0], lev[lev > 0]
        if len(cells) == 0:
            return 0
        parents = np.unique(np.column_stack([lev, cells[:, 0] >> lev, cells[:, 1] >> lev]), axis=0)
        kids = np.concatenate([np.column_stack([parents[:, 0] - 1, 2 * parents[:, 1] + di,
                                                2 * parents[:, 2] + dj])
                               for di in (0, 1) for dj in (0, 1)])
        L, a, b = kids[:, 0], kids[:, 1], kids[:, 2]
        s = 1 << L
        nx, ny = self.grid.shape
        keep = (a * s < nx) & (b * s < ny)
        L, a, b, s = L[keep], a[keep], b[keep], s[keep]
        vals = self._values(L, a * s, b * s)
        for n in range(len(L)):
            blk = (slice(a[n] * s[n], (a[n] + 1) * s[n]), slice(b[n] * s[n], (b[n] + 1) * s[n]))
            self.upper[(slice(None),) + blk] = np.minimum(self.upper[(slice(None),) + blk],
                                                          vals[:, n, None, None])
            self.level[blk] = np.minimum(self.level[blk], L[n])
        return len(L)


def estimate_cell_values(grid: CellGrid, ue, prices: Prices, table: int = 24):
    """Estimated per-user values ``(K, nx, ny)`` at the cell centres (for searching prices).

    A table of :func:`estimate_slot_value` over ``table x table`` points in
    ``(ln g, ln G)``, interpolated bilinearly.  Not a bound.
    """
    from scipy.interpolate import RegularGridInterpolator
    p = grid.params
    ue = np.asarray(ue, dtype=float)
    pts = np.stack([grid.X.ravel(), grid.Y.ravel()], axis=1)
    G = gain_at(np.linalg.norm(pts - np.asarray(p.q_b), axis=1), p)
    lG = np.linspace(np.log(G.min()), np.log(G.max()), table)
    out = np.zeros((len(ue),) + grid.shape)
    for k, u in enumerate(ue):
        gk = gain_at(np.linalg.norm(pts - u, axis=1), p)
        lg = np.linspace(np.log(gk.min()), np.log(gk.max()), table)
        A, B = np.meshgrid(lg, lG, indexing="ij")
        val, _ = estimate_slot_value(np.exp(A.ravel()), np.exp(B.ravel()), prices.w[k],
                                     prices.slot(k), p, points=5, rounds=4)
        f = RegularGridInterpolator((lg, lG), val.reshape(A.shape))
        out[k] = f(np.stack([np.clip(np.log(gk), lg[0], lg[-1]),
                             np.clip(np.log(G), lG[0], lG[-1])], axis=1)).reshape(grid.shape)
    return out
