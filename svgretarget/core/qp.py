"""Key weights by quadratic programming (paper eq. 6 and 14, constraints of section 2.3).

Each problem is ``min 1/2 w'Gw - a'w`` subject to ``sum(w) = 1``, optionally ``w >= 0``, and at
most ``J`` non-zero weights. Two solvers give the same answer:

* ``enumerate``: exact. Every admissible support is solved in closed form from its KKT system,
  batched across problems with numpy, and the best feasible one is kept. With ``w >= 0`` the
  optimum lies in the relative interior of some face, so enumerating supports of size <= J is exact.
* ``quadprog``: one ``quadprog.solve_qp`` call per problem and support of size ``J``.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import combinations

import numpy as np

#: Added to the diagonal of every Gram matrix, relative to ``trace(G)/K`` (see :func:`solve_weights`).
RIDGE = 1e-9

#: Supports are enumerated exactly while there are at most this many; past it, a greedy choice.
MAX_SUPPORTS = 4096


@lru_cache(maxsize=64)
def supports(k: int, j: int, nonneg: bool) -> tuple[tuple[int, ...], ...]:
    """The key subsets a solution may use: all of size ``<= J`` with ``w >= 0``, else size ``J``."""
    j = min(j, k)
    sizes = range(1, j + 1) if nonneg else (j,)
    return tuple(c for size in sizes for c in combinations(range(k), size))


def _support_count(k: int, j: int, nonneg: bool) -> int:
    from math import comb

    j = min(j, k)
    return sum(comb(k, s) for s in range(1, j + 1)) if nonneg else comb(k, j)


def _solve_on_supports(g, a, subsets, nonneg):
    """Best feasible KKT solution over the given supports; g (B,K,K), a (B,K)."""
    b, k = a.shape
    best_w = np.zeros((b, k))
    best_f = np.full(b, np.inf)
    by_size: dict[int, list[tuple[int, ...]]] = {}
    for sub in subsets:
        by_size.setdefault(len(sub), []).append(sub)
    shared = b > 1 and g.strides[0] == 0
    for size, subs in by_size.items():
        idx = np.array(subs)  # (S, size)
        as_ = a[:, idx]  # (B, S, size)
        rhs = np.concatenate([as_, np.ones((b, len(subs), 1))], axis=-1)
        if shared:
            # the same KKT matrices for every problem: invert them once
            g0 = g[0][idx[:, :, None], idx[:, None, :]]  # (S, size, size)
            kkt = np.zeros((len(subs), size + 1, size + 1))
            kkt[:, :size, :size] = g0
            kkt[:, :size, size] = 1.0
            kkt[:, size, :size] = 1.0
            sol = np.einsum("sij,bsj->bsi", np.linalg.inv(kkt), rhs)
            gs = np.broadcast_to(g0, (b,) + g0.shape)
        else:
            gs = g[:, idx[:, :, None], idx[:, None, :]]  # (B, S, size, size)
            kkt = np.zeros((b, len(subs), size + 1, size + 1))
            kkt[..., :size, :size] = gs
            kkt[..., :size, size] = 1.0
            kkt[..., size, :size] = 1.0
            sol = np.linalg.solve(kkt, rhs[..., None])[..., 0]
        w = sol[..., :size]
        if len(subsets) == 1 and not nonneg:  # one support, no bounds: its KKT solution is the answer
            best_w[:, idx[0]] = w[:, 0]
            return best_w
        f = 0.5 * np.einsum("bsi,bsij,bsj->bs", w, gs, w) - np.einsum("bsi,bsi->bs", as_, w)
        if nonneg:
            f = np.where(np.all(w >= -1e-12, axis=-1), f, np.inf)
        pick = np.argmin(f, axis=1)
        fp = f[np.arange(b), pick]
        better = fp < best_f
        if np.any(better):
            rows = np.nonzero(better)[0]
            full = np.zeros((rows.size, k))
            chosen = idx[pick[rows]]
            np.put_along_axis(full, chosen, w[rows, pick[rows]], axis=1)
            best_w[rows] = full
            best_f[rows] = fp[rows]
    if nonneg:
        best_w = np.clip(best_w, 0.0, None)
        best_w /= best_w.sum(axis=1, keepdims=True)
    return best_w


def _quadprog_one(g, a, sub, nonneg):
    import quadprog

    sub = list(sub)
    size = len(sub)
    cons = [np.ones((size, 1))]
    b = [1.0]
    if nonneg:
        cons.append(np.eye(size))
        b += [0.0] * size
    c = np.hstack(cons)
    gs = np.ascontiguousarray(g[np.ix_(sub, sub)])
    x, f, *_ = quadprog.solve_qp(gs, np.ascontiguousarray(a[sub]), c, np.array(b), meq=1)
    return x, f


def solve_weights(
    g: np.ndarray,
    a: np.ndarray,
    max_keys: int | None = None,
    nonneg: bool = False,
    ridge: float = RIDGE,
    solver: str = "enumerate",
) -> np.ndarray:
    """Solve a batch of simplex-constrained least-squares problems.

    Parameters
    ----------
    g : ndarray, shape (B, K, K)
        Symmetric positive semi-definite Gram matrices.
    a : ndarray, shape (B, K)
        Linear terms.
    max_keys : int, optional
        ``J``, the most non-zero weights (default: all ``K``).
    nonneg : bool
        Require ``w >= 0``.
    ridge : float
        Added to the diagonal, relative to ``trace(G)/K``, so that ``G`` is positive definite
        (quadprog needs it; it also fixes ties between identical keys).
    solver : {"enumerate", "quadprog"}

    Returns
    -------
    w : ndarray, shape (B, K)
        Weights summing to 1.
    """
    g = np.asarray(g, dtype=float)
    a = np.asarray(a, dtype=float)
    b, k = a.shape
    j = k if max_keys is None else max(1, min(int(max_keys), k))
    shared = g.ndim == 3 and g.shape[0] > 1 and g.strides[0] == 0
    if shared:  # one matrix for all problems: add the ridge once and keep the broadcast
        s0 = np.trace(g[0]) / k
        g = np.broadcast_to(g[0] + ridge * (s0 if s0 > 0 else 1.0) * np.eye(k), g.shape)
    else:
        scale = np.trace(g, axis1=1, axis2=2) / k
        scale = np.where(scale > 0, scale, 1.0)
        g = g + (ridge * scale)[:, None, None] * np.eye(k)
    if _support_count(k, j, nonneg) > MAX_SUPPORTS:
        # too many supports: solve on all keys, keep the J largest weights, re-solve on them
        full = solve_weights(g, a, None, nonneg, 0.0, solver)
        top = np.argsort(-np.abs(full), axis=1)[:, :j]
        out = np.zeros((b, k))
        for i in range(b):
            keep = sorted(top[i])
            subs = [tuple(keep[c] for c in sub) for sub in supports(j, j, nonneg)]
            out[i] = _solve_on_supports(g[i : i + 1], a[i : i + 1], subs, nonneg)[0]
        return out
    subs = supports(k, j, nonneg)
    if solver == "enumerate":
        return _solve_on_supports(g, a, subs, nonneg)
    if solver != "quadprog":
        raise ValueError(f"unknown solver {solver!r}")
    out = np.zeros((b, k))
    qp_subs = [s for s in subs if len(s) == j]
    for i in range(b):
        best = (np.inf, None, None)
        for sub in qp_subs:
            x, f = _quadprog_one(g[i], a[i], sub, nonneg)
            if f < best[0]:
                best = (f, sub, x)
        out[i, list(best[1])] = best[2]
    if nonneg:
        out = np.clip(out, 0.0, None)
        out /= out.sum(axis=1, keepdims=True)
    return out


def bound_system(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What :func:`within_bound` derives from one Gram matrix shared by all its rows, to compute
    once where the matrix serves many calls (each band of :func:`~svgretarget.core.bands.band_maps`,
    every alternation).

    Parameters
    ----------
    g : ndarray, shape (K, K)

    Returns
    -------
    gb : ndarray, shape (K, K)
        ``g`` with the ridge of :func:`solve_weights`.
    free : ndarray, shape (K + 1, K + 1)
        The KKT matrix of ``min 1/2 x'Gx - a'x, sum x = 1`` with nothing held; a round of
        :func:`within_bound` replaces a held weight's row by ``e_i`` (``x_i = lower``).
    """
    k = g.shape[-1]
    s0 = np.trace(g) / k
    gb = g + RIDGE * (s0 if s0 > 0 else 1.0) * np.eye(k)
    free = np.zeros((k + 1, k + 1))
    free[:k, :k] = gb
    free[:k, k] = free[k, :k] = 1.0
    return gb, free


def within_bound(g: np.ndarray, a: np.ndarray, w: np.ndarray, lower: float, solver: str = "enumerate",
                 start: np.ndarray | None = None, system: tuple | None = None) -> np.ndarray:
    """Weights ``w`` (B, K) of the problems ``(g, a)`` with the rows that leave the trust region
    ``w >= lower`` (``lower <= 0``) solved again under it.

    The rows out of bounds are solved by a primal active-set method, all at once: weights at the
    bound are held there and the others solved from the KKT system; a free weight that falls
    below the bound joins the held ones, a held one whose multiplier has the wrong sign is let go.
    With K small it ends in a few rounds; a row that has not (it would cycle) is solved exactly by
    the substitution ``u = (w - lower) / c``, ``c = 1 - K lower``, which makes the bound the
    simplex ``u >= 0, sum(u) = 1`` of :func:`solve_weights`.

    Parameters
    ----------
    g : ndarray, shape (B, K, K) (may be a broadcast view), or (K, K) shared by all problems
    a : ndarray, shape (B, K)
    w : ndarray, shape (B, K)
        Solutions without the bound.
    lower : float
    start : bool ndarray, shape (B, K), optional
        Weights to hold at the bound from the first round, e.g. those at it in the solution of a
        nearby problem (``w_prev <= lower``: the previous alternation's). A good guess ends a row
        in one round; the answer is the same, since the problem is strictly convex: its optimum and
        its active set are unique, and the last round solves the same KKT system. Rows with nothing
        (or everything) to start from hold the weights below the bound.
    system : tuple, optional
        :func:`bound_system` of the shared ``g``, if at hand.
    """
    out = np.asarray(w, dtype=float)
    bad = np.flatnonzero(np.any(out < lower - 1e-12, axis=1))  # integer rows: one gather each
    if not bad.size:
        return out
    out = out.copy()
    k = out.shape[1]
    nbad = bad.size
    ab = a[bad]
    shared = g.ndim == 2 or (g.shape[0] > 1 and g.strides[0] == 0)
    if shared:  # one matrix for all problems: its ridge and KKT matrix once
        gb, free = system if system is not None else bound_system(g if g.ndim == 2 else g[0])
    else:
        gb = np.ascontiguousarray(g[bad])
        s0 = np.trace(gb, axis1=1, axis2=2) / k
        gb = gb + (RIDGE * np.where(s0 > 0, s0, 1.0))[:, None, None] * np.eye(k)  # as solve_weights
        # KKT of min 1/2 x'Gx - a'x, sum x = 1 with nothing held; a held weight's row becomes e_i
        # (x_i = lower), and the last column (sum x = 1) is never held
        free = np.zeros(gb.shape[:-2] + (k + 1, k + 1))
        free[..., :k, :k] = gb
        free[..., :k, k] = free[..., k, :k] = 1.0
    rhs_free = np.concatenate([ab, np.ones((nbad, 1))], axis=1)
    unit = np.eye(k + 1)
    x = out[bad]
    held = np.zeros((nbad, k + 1), dtype=bool)
    held[:, :k] = x < lower
    if start is not None:  # warm: the guessed sets where there is one (all K held cannot sum to 1)
        guess = start[bad]
        held[:, :k] = np.where((guess.any(1) & ~guess.all(1))[:, None], guess, held[:, :k])
    todo = slice(None)  # the rows still moving (all, by a slice: no gathers); a row done keeps its held set
    for _ in range(2 * k + 2):
        ht = held[todo]
        kkt = np.where(ht[:, :, None], unit, free if shared else free[todo])
        sol = np.linalg.solve(kkt, np.where(ht, lower, rhs_free[todo])[..., None])[..., 0]
        xt, nu, ht, at = sol[:, :k], sol[:, k], ht[:, :k], ab[todo]
        low = (xt < lower - 1e-12) & ~ht
        gx = np.einsum("ij,bj->bi", gb, xt) if shared else np.einsum("bij,bj->bi", gb[todo], xt)
        mult = gx - at + nu[:, None]  # the bound's multiplier where held
        release = ht & (mult < -1e-12 * (1 + np.abs(at)))
        x[todo] = xt
        moved = low.any(1)
        held[todo, :k] = (ht | low) & ~(release & ~moved[:, None])  # lets go only when none joins
        still = moved | release.any(1)
        todo = np.flatnonzero(still) if isinstance(todo, slice) else todo[still]
        if not todo.size:
            break
    x = np.where(held[:, :k], lower, x)
    if todo.size:
        c = 1.0 - k * lower
        gt = np.repeat(gb[None], todo.size, axis=0) if shared else gb[todo]  # one per problem
        u = solve_weights(gt, (ab[todo] - lower * gt.sum(-1)) / c, nonneg=True, solver=solver, ridge=0.0)
        x[todo] = c * u + lower
    out[bad] = x
    return out
