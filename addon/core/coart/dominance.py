"""Pass 3 — dominance blending per channel (Cohen–Massaro), sampled at integer frames.

Each segment s has a target T_s (per channel) and a dominance D_s(t) = alpha * exp(-theta * d(t)^c), where d is the
distance (mouth time) from the segment's core: the middle CORE (80 %) of a phoneme, the whole interval of a rest/hold
segment (so a long pause is rest throughout) or of a p/b/m/f/v (so the lips get there before the constraint). theta differs before/after the core. A channel's value is
sum(D*T)/sum(D). alpha/theta/c come per class and channel from dominance.tsv, so jaw and lips are separate axes and
the rounding of u spreads over t while p/b/m keep their own lips.
"""
from __future__ import annotations

import functools

import numpy as np

from .. import phonemes, tables
from ..errors import LafalDataError
from . import targets
from .frames import FrameContext

CORE = 0.8        # fraction of a phoneme around its centre where its dominance is full
EPS = 1e-3        # dominance below EPS*alpha is cut (and subtracted, so the cut is continuous)
CHUNK = 4000      # segments per numpy batch (bounds memory for long dialogue)
FUSED = 1 << 16   # (pairs or frames) x channels up to which all channels go through one numpy call


@functools.lru_cache(maxsize=None)
def _rows() -> dict[str, list[tuple[list[int], tuple[float, float, float, float]]]]:
    by_unit: dict[str, list] = {}
    names, ax = targets.channels(), targets.axes()
    for r in tables.load("dominance"):
        group = r["channels"]
        if group in ("lips", "jaw", "tongue"):
            idx = [j for j, a in enumerate(ax) if a == group]
        else:
            idx = [targets.channel_index(group)]
        try:
            vals = tuple(float(r[k]) for k in ("alpha", "theta_before", "theta_after", "c"))
        except ValueError:
            raise LafalDataError(f"dominance.tsv row {r['unit']} {group}: alpha, thetas and c must be numbers.") from None
        if vals[0] <= 0 or vals[1] <= 0 or vals[2] <= 0 or vals[3] <= 0:
            raise LafalDataError(f"dominance.tsv row {r['unit']} {group}: values must be positive.")
        by_unit.setdefault(r["unit"], []).append((idx, vals))
    del names
    return by_unit


@functools.lru_cache(maxsize=None)
def params(symbol: str) -> np.ndarray:
    """(4, n_channels): alpha, theta_before, theta_after, c for a phoneme (class rows, then phoneme rows)."""
    n = len(targets.channels())
    out = np.full((4, n), np.nan)
    cls = str(int(phonemes.viseme_of(symbol)))  # dominance.tsv names a class by its number
    for unit in (cls, symbol):
        for idx, vals in _rows().get(unit, []):
            out[:, idx] = np.array(vals)[:, None]
    if np.isnan(out).any():
        raise LafalDataError(f"dominance.tsv leaves some channel without dominance for {symbol!r} (class {cls}).")
    out.setflags(write=False)
    return out


def unit_tables(segs, controls, target_of):
    """Per distinct unit (a few dozen): (code of each segment, targets (U, C), params (U, 4, C), alpha, theta
    before, theta after, exponent c), the thetas scaled by the controls' gain."""
    units = [s.unit for s in segs]
    names = list(dict.fromkeys(units))
    where = {u: k for k, u in enumerate(names)}
    code = np.array([where[u] for u in units], dtype=np.int64)
    T = np.stack([target_of(u) for u in names])                     # (U, C)
    P = np.stack([params(u) for u in names])                         # (U, 4, C)
    return code, T, P, P[:, 0], P[:, 1] * controls.theta_gain, P[:, 2] * controls.theta_gain, P[:, 3]


def windows(segs, code, th_b, th_a, cexp, fps, s0, f0, n_f):
    """Each segment's core (seconds) and the rows [lo, hi) its dominance reaches. ``fps``, ``s0`` (start frame),
    ``f0`` (first frame) and ``n_f`` (frames): one line's numbers, or one per segment (coart/manyblend.py)."""
    start = np.array([s.start for s in segs])
    end = np.array([s.end for s in segs])
    # rest/hold and p/b/m/f/v are full across their interval; other phonemes over their middle CORE fraction
    from .constraints import constrained_classes
    cc = constrained_classes()   # Segment.constrained, inline (its property looks the classes up per segment)
    plateau = np.array([s.kind in ("rest", "hold") or (s.kind == "phone" and s.viseme in cc) for s in segs])
    mid = 0.5 * (start + end)
    half = np.where(plateau, 0.5 * (end - start), 0.5 * CORE * (end - start))
    core_lo, core_hi = mid - half, mid + half
    # window: where exp(-theta d^c) >= EPS for the slowest channel
    reach = ((np.log(1 / EPS) / np.minimum(th_b, th_a).min(axis=1)) ** (1 / cexp.min(axis=1)))[code]
    # rows (frame - first frame) of the window; kept as (seconds x fps + start) - first, the order of the floats
    lo = np.clip(np.ceil((core_lo - reach) * fps + s0 - f0), 0, n_f).astype(np.int64)
    hi = np.clip(np.floor((core_hi + reach) * fps + s0 - f0) + 1, 0, n_f).astype(np.int64)
    return core_lo, core_hi, lo, hi


def channel_groups(P):
    """Channels whose (alpha, thetas, c) agree for every unit share one dominance column (usually the three
    axes): (distinct signatures, each channel's group, a representative channel per group)."""
    sig = [P[:, :, j].tobytes() for j in range(P.shape[2])]
    uniq = list(dict.fromkeys(sig))
    return uniq, np.array([uniq.index(g) for g in sig]), np.array([sig.index(g) for g in uniq])


def blend(segs, *, ctx: FrameContext, controls, target_of):
    """Per-frame channel values (n_frames, C) and class weights (n_frames, N_CLASSES; column = Viseme), new arrays.

    ``segs``: list of Segment (mouth time), ``ctx``: the frames to sample, ``target_of``: unit -> (C,) scaled
    target. Parameters and targets are
    kept per distinct unit (a few dozen) and indexed per segment only inside a chunk, so a long clip holds no
    (segments x channels) arrays.
    """
    code, T, P, alpha, th_b, th_a, cexp = unit_tables(segs, controls, target_of)
    fps, n_f, n_c = ctx.fps, ctx.count, T.shape[1]
    t_f = ctx.times
    core_lo, core_hi, lo, hi = windows(segs, code, th_b, th_a, cexp, fps, ctx.start_frame, ctx.first_frame, n_f)
    uniq, grp, rep = channel_groups(P)
    gsize = np.bincount(grp, minlength=len(uniq)).astype(float)
    alpha, th_b, th_a, cexp = alpha[:, rep], th_b[:, rep], th_a[:, rep], cexp[:, rep]
    num = np.zeros((n_f, n_c))
    den_g = np.zeros((n_f, len(uniq)))
    n_k = targets.N_CLASSES
    cls_w = np.zeros((n_f, n_k))
    vis = np.array([s.viseme for s in segs])
    all_c1 = bool(np.all(cexp == 1.0))
    for a in range(0, len(segs), CHUNK):
        b = min(a + CHUNK, len(segs))
        counts = np.maximum(hi[a:b] - lo[a:b], 0)
        if not counts.any():
            continue
        # the chunk's frames only: segments are in time order, so the chunk covers a short span of frames and
        # the bincounts below cost its span, not the whole clip (which made a long clip quadratic)
        f_lo = int(lo[a:b][counts > 0].min())
        f_hi = int(hi[a:b][counts > 0].max())
        span = f_hi - f_lo
        seg = np.repeat(np.arange(a, b), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        fi = lo[seg] + offs
        t = t_f[fi]
        fi -= f_lo
        u = code[seg]
        before = t < core_lo[seg]
        d = np.where(before, core_lo[seg] - t, np.maximum(t - core_hi[seg], 0.0))[:, None]
        theta = np.where(before[:, None], th_b[u], th_a[u])
        dc = d if all_c1 else d ** cexp[u]
        D = alpha[u] * np.maximum(np.exp(-theta * dc) - EPS, 0.0)       # (pairs, groups)
        tg = T[u]
        num_c, den_c = num[f_lo:f_hi], den_g[f_lo:f_hi]
        if len(fi) * n_c <= FUSED:
            # one bincount over (frame, channel) bins: each bin sums its pairs in the same order as the
            # per-channel bincounts below, so the same floats, with ~3 numpy calls instead of ~5 per channel
            num_c += np.bincount((fi[:, None] * n_c + np.arange(n_c)).ravel(), weights=(D[:, grp] * tg).ravel(),
                                 minlength=span * n_c).reshape(span, n_c)
            n_g = len(uniq)
            den_c += np.bincount((fi[:, None] * n_g + np.arange(n_g)).ravel(), weights=D.ravel(),
                                 minlength=span * n_g).reshape(span, n_g)
        else:
            for j in range(n_c):
                num_c[:, j] += np.bincount(fi, weights=D[:, grp[j]] * tg[:, j], minlength=span)
            for g in range(len(uniq)):
                den_c[:, g] += np.bincount(fi, weights=D[:, g], minlength=span)
        cls_w[f_lo:f_hi] += np.bincount(fi * n_k + vis[seg], weights=D @ gsize / n_c,
                                        minlength=span * n_k).reshape(span, n_k)
    np.maximum(den_g, 1e-300, out=den_g)
    values = num
    if n_f * n_c <= FUSED:
        values /= den_g[:, grp]
    else:
        for j in range(n_c):  # in place, a column at a time: no (frames x channels) temporaries
            values[:, j] /= den_g[:, grp[j]]
    cls_w /= np.maximum(cls_w.sum(axis=1, keepdims=True), 1e-300)
    return values, cls_w
