"""Contacts per segment and per fiber, from the plugin's own contact geometry."""
from __future__ import annotations

import MDAnalysis as mda
import numpy as np

import ctypes

from ..placement import segment_gaps
from .base import FiberAnalysis

_ROWS = 256    # segments per block of the pre-screen, to bound its memory (rows x n x 3 doubles)
_JOINT_TOL = 1e-9    # pair_fiber_contact.cpp: a closest point this close (relative) to an end is at it


def _gap_and_arms(xi, pi, li, bi, xj, pj, lj, bj) -> tuple[float, float, float]:
    """The plugin's gap (``fibercore_segment_gap``) and the axial coordinates s, t of
    the closest points on i and j; ``xj`` is the image to use."""
    from .._runtime import fibercore

    f = fibercore().fibercore_segment_gap
    f.restype = ctypes.c_double
    vec = ctypes.c_double * 3
    ci, cj = vec(), vec()
    h = f(vec(*xi), vec(*pi), ctypes.c_double(li), ctypes.c_double(bi), vec(*xj), vec(*pj), ctypes.c_double(lj),
          ctypes.c_double(bj), ci, cj)
    return h, float(np.dot(np.array(ci[:]) - xi, pi)), float(np.dot(np.array(cj[:]) - xj, pj))


def _foot(u, xu, side, v, xv, axes, hl, radius, ext) -> float:
    """Position from u's joint on ``side`` (positive into u) of the point of u's axis
    line, continued through the joint by ``2 ext``, closest to v's axis (the plugin's
    ``foot_from_joint``)."""
    c = xu + side * ext * axes[u]
    _, s, _ = _gap_and_arms(c, axes[u], hl[u] + ext, radius[u], xv, axes[v], hl[v], radius[v])
    return hl[u] - side * (s + side * ext)


def _weight(u, xu, s, v, xv, x, axes, hl, radius, bonded, box, inv, h_cut) -> float:
    """The plugin's joint rule (docs/model.md section 5.1): the share of the contact of
    u (at image xu, closest point at s) with v (at xv) that u keeps at its joints, the
    product of ``fibercore_joint_share`` at both ends."""
    from .._runtime import fibercore

    share = fibercore().fibercore_joint_share
    share.restype = ctypes.c_double
    ell, weight = radius[u], 1.0
    for side in (-1, 1):
        w = u + side
        if hl[u] - side * s > ell + 2 * _JOINT_TOL * (hl[u] + hl.max()):
            continue
        if not 0 <= w < len(x) or not bonded[min(u, w)]:
            continue
        if w == v or (abs(w - v) == 1 and bonded[min(w, v)]):
            continue    # w and v are no contact pair
        d = x[w] - xu
        xw = xu + d - box @ np.round(inv @ d)
        h, _, _ = _gap_and_arms(xw, axes[w], hl[w], radius[w], xv, axes[v], hl[v], radius[v])
        if not h < h_cut + ell:
            continue
        su = _foot(u, xu, side, v, xv, axes, hl, radius, hl[w])
        sw = _foot(w, xw, -side, v, xv, axes, hl, radius, hl[u])
        weight *= share(ctypes.c_double(su), ctypes.c_double(sw), ctypes.c_double(_JOINT_TOL * (hl[u] + hl[w])),
                        ctypes.c_double(ell), ctypes.c_int(int(u < w)))
    return weight


def contact_pairs(x: np.ndarray, axes: np.ndarray, hl: np.ndarray, radius: np.ndarray, bonded: np.ndarray,
                  box: np.ndarray, h_cut: float) -> tuple[np.ndarray, np.ndarray]:
    """Segment pairs ``i < j`` in contact as pair_style fiber/contact counts them.

    A contact is a pair whose surface gap ``h`` (``fibercore_segment_gap``, the
    plugin's kernel, with the minimum image of j in the tilted box) is below
    ``h_cut``; adjacent segments of a fiber (a bond between them, special weight 0)
    are never in contact, other segments of the same fiber can be.  Near a joint a
    pair counts while it keeps a share of the contact (the plugin's joint rule,
    docs/model.md section 5.1).

    Parameters
    ----------
    x, axes : (n, 3)
        Segment centres (length) and unit axes.
    hl, radius : (n,)
        Half-lengths and radii (length).
    bonded : (n - 1,) bool
        ``bonded[k]``: segments k and k + 1 are joined.
    box : (3, 3)
        Edge matrix, columns a, b, c (length).
    h_cut : float
        Largest gap that is a contact (length), the pair style's ``h_cut``.

    Returns
    -------
    pairs : (m, 2) int
        Row indices ``i < j``.
    gaps : (m,)
        Their gaps (length).
    """
    n = len(x)
    # the numpy gap is the same construction: it only picks the pairs the kernel decides
    margin = 1e-6 * float(np.abs(box).max())
    inv = np.linalg.inv(box)
    found, gaps = [], []
    for lo in range(0, n, _ROWS):
        rows = slice(lo, min(lo + _ROWS, n))
        g = segment_gaps(x[rows, None], axes[rows, None], hl[rows, None], radius[rows, None],
                         x[None], axes[None], hl[None], radius[None], box)
        for i, j in zip(*np.nonzero(g < h_cut + margin)):
            i += lo
            if j <= i or (j == i + 1 and bonded[i]):
                continue
            d = x[j] - x[i]
            xj = x[i] + d - box @ np.round(inv @ d)
            h, si, tj = _gap_and_arms(x[i], axes[i], hl[i], radius[i], xj, axes[j], hl[j], radius[j])
            if h < h_cut and all(_weight(u, xu, su, v, xv, x, axes, hl, radius, bonded, box, inv, h_cut) > 0.0
                                 for u, xu, su, v, xv in ((i, x[i], si, j, xj), (j, xj, tj, i, x[i]))):
                found.append((i, j))
                gaps.append(h)
    return np.array(found, dtype=int).reshape(-1, 2), np.array(gaps)


class Contacts(FiberAnalysis):
    """Contacts of every segment and fiber per frame (:func:`contact_pairs`).

    Parameters
    ----------
    atoms : AtomGroup
        Whole fibers.
    h_cut : float
        The pair style's ``h_cut`` (length).

    Results
    -------
    segment_contacts : (n_frames, n_segments) int
        Contacts of each segment, as ``compute fiber/contacts/atom``.
    per_fiber : (n_frames, n_fibers) int
        Their sum over the fiber's segments, as ``compute reduce/chunk`` over molecules:
        a fiber-fiber contact counts once for each fiber, a contact of a fiber with
        itself twice.
    n_contacts : (n_frames,) int
        Contacts in the frame.
    mean_per_fiber : (n_frames,)
        ``per_fiber`` averaged over fibers.
    distribution : (k_max + 1,)
        Fraction of fibers with 0, 1, ... k_max contacts over all analysed frames.
    """

    def __init__(self, atoms: mda.AtomGroup, h_cut: float, **kwargs) -> None:
        super().__init__(atoms, **kwargs)
        self.h_cut = float(h_cut)

    def _prepare(self) -> None:
        self.results.segment_contacts = np.zeros((self.n_frames, len(self.atoms)), dtype=int)
        self.results.n_contacts = np.zeros(self.n_frames, dtype=int)

    def _single_frame(self) -> None:
        pairs, _ = contact_pairs(self.atoms.positions.astype(float), self._axes(), self._column("d_hl"),
                                 self._column("radius"), self._same_fiber, self._box(), self.h_cut)
        k = self._frame_index
        self.results.segment_contacts[k] = np.bincount(pairs.ravel(), minlength=len(self.atoms))
        self.results.n_contacts[k] = len(pairs)

    def _conclude(self) -> None:
        seg = self.results.segment_contacts
        per = np.array([self._per_fiber(row) for row in seg]).reshape(len(seg), self.n_fibers)
        self.results.per_fiber = np.rint(per).astype(int)
        self.results.mean_per_fiber = per.mean(axis=1)
        counts = np.bincount(self.results.per_fiber.ravel())
        self.results.distribution = counts / max(counts.sum(), 1)
