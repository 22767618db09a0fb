"""Prosody of a recording (or the guide voice): pitch (f0) and loudness curves, with numpy only.

Pitch: normalised autocorrelation of 40 ms frames every 10 ms (computed by FFT, all frames at once), the best lag
between 1/400 and 1/70 s, refined by parabolic interpolation; a frame is voiced when its autocorrelation peak
passes VOICED and it is not much quieter than the speech. Loudness: RMS in dBFS per frame (absolute: a copy
scaled in gain reads louder, which the strength pass relies on).

For a text-only line ``from_syllables`` builds the contour the voice would likely have: a declining phrase,
accents on the stressed syllables, a rise at the end of a question, a fall at the end of a statement.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

HOP_S = 0.01
WIN_S = 0.04
FMIN, FMAX = 70.0, 400.0
VOICED = 0.5          # autocorrelation peak for a voiced frame
QUIET_DB = 30.0       # frames this far under the loudest part count as silence


@dataclass
class Prosody:
    times: np.ndarray     # frame centres, seconds
    f0: np.ndarray        # Hz, NaN where unvoiced
    energy_db: np.ndarray  # RMS dBFS (text contours: relative dB)
    source: str           # "voice" | "text"

    @property
    def voiced(self) -> np.ndarray:
        return np.isfinite(self.f0)

    def semitones(self) -> np.ndarray:
        """f0 in semitones around the median of the voiced frames (NaN where unvoiced)."""
        v = self.voiced
        if not v.any():
            return np.full_like(self.f0, np.nan)
        return 12.0 * np.log2(self.f0 / median_finite(self.f0[v]))

    def pitch_filled(self) -> np.ndarray:
        """Semitones with the unvoiced frames interpolated from their voiced neighbours (0 when nothing is voiced)."""
        st = self.semitones()
        v = np.isfinite(st)
        if not v.any():
            return np.zeros_like(st)
        return np.interp(self.times, self.times[v], st[v])


def median_finite(x: np.ndarray) -> np.float64:
    """np.median of a 1-D float array without NaN, the same float (np.median's own steps: the middle order
    statistics by np.partition, their mean), without its general-case overhead (~4x faster on a line)."""
    n = len(x)
    k = n // 2
    if n % 2:
        return np.partition(x, k)[k] / 1
    part = np.partition(x, (k - 1, k))
    return np.add.reduce(part[k - 1:k + 1]) / 2


BLOCK = 4096          # frames analysed at a time (an hour is 360,000 frames: bounded temporaries)


ANALYSIS_RATE = 11025  # pitch up to FMAX needs no more; half the guide voice's rate, a third of the work


def analyse(samples: np.ndarray, sr: int, hop_s: float = HOP_S) -> Prosody:
    x = np.asarray(samples, np.float32)
    if sr > 1.5 * ANALYSIS_RATE:
        from ..audio.audio_io import resample
        x, sr = resample(x, sr, ANALYSIS_RATE), ANALYSIS_RATE
    hop, win = max(1, int(round(hop_s * sr))), int(round(WIN_S * sr))
    if len(x) < win:
        x = np.pad(x, (0, win - len(x)))
    n = 1 + (len(x) - win) // hop
    nfft = 1 << int(np.ceil(np.log2(2 * win)))
    hann = np.hanning(win)
    # unbias by the window's own autocorrelation so long lags are not penalised
    wac = np.fft.irfft(np.abs(np.fft.rfft(hann, nfft)) ** 2, nfft)[:win]
    wac = np.maximum(wac, 1e-9 * wac[0])
    lo, hi = int(sr / FMAX), min(int(sr / FMIN), win - 2)
    f0 = np.empty(n)
    peak = np.empty(n)
    energy = np.empty(n)
    for a in range(0, n, BLOCK):
        m = min(BLOCK, n - a)
        idx = np.arange(win)[None, :] + hop * np.arange(a, a + m)[:, None]
        frames = x[idx].astype(np.float64)
        frames -= frames.mean(axis=1, keepdims=True)
        energy[a:a + m] = 20.0 * np.log10(np.sqrt(np.mean(frames ** 2, axis=1)) + 1e-10)
        spec = np.fft.rfft(frames * hann[None, :], nfft, axis=1)
        ac = np.fft.irfft(np.abs(spec) ** 2, nfft, axis=1)[:, :win] / wac[None, :]
        ac /= np.maximum(ac[:, :1], 1e-12)
        f0[a:a + m], peak[a:a + m] = _best_lag(ac, lo, hi, sr)
    loud = energy > (np.max(energy) - QUIET_DB)
    voiced = (peak > VOICED) & loud & (f0 >= FMIN) & (f0 <= FMAX)
    f0 = _despike(np.where(voiced, f0, np.nan))
    times = (np.arange(n) * hop + win / 2) / sr
    return Prosody(times, f0, energy, "voice")


def _best_lag(ac: np.ndarray, lo: int, hi: int, sr: int) -> tuple[np.ndarray, np.ndarray]:
    """f0 and the autocorrelation peak per frame. The unbiased autocorrelation peaks as high at 2, 3 ... periods:
    take the first local peak within 10 % of the best one (the period itself, not a multiple), refined by a
    parabola through its neighbours."""
    n, win = ac.shape
    seg = ac[:, lo:hi]
    best = seg.max(axis=1, keepdims=True)
    local = np.zeros(seg.shape, bool)
    local[:, 1:-1] = (seg[:, 1:-1] >= seg[:, :-2]) & (seg[:, 1:-1] >= seg[:, 2:])
    good = local & (seg >= 0.9 * best)
    k = np.where(good.any(axis=1), np.argmax(good, axis=1), np.argmax(seg, axis=1))
    rows = np.arange(n)
    peak = seg[rows, k]
    i = np.clip(k + lo, 1, win - 2)
    a, b, c = ac[rows, i - 1], ac[rows, i], ac[rows, i + 1]
    den = a - 2 * b + c
    lag = (k + lo) + np.where(np.abs(den) > 1e-12, 0.5 * (a - c) / np.where(den == 0, 1, den), 0.0)
    return sr / lag, peak


def _despike(f0: np.ndarray) -> np.ndarray:
    """Octave jumps of single frames: a voiced frame more than 5 semitones off the median of its voiced neighbours
    (3 each side) is unvoiced (the tracker's usual error)."""
    n = len(f0)
    if n < 3:
        return f0
    pad = np.pad(f0, 3, constant_values=np.nan)
    win = np.lib.stride_tricks.sliding_window_view(pad, 7)          # (n, 7), frame k in the middle
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # all-NaN windows (unvoiced runs)
        med = np.nanmedian(win, axis=1)
    count = np.isfinite(win).sum(axis=1)
    off = np.abs(12 * np.log2(f0 / med))
    bad = np.isfinite(f0) & (count >= 3) & (off > 5)
    return np.where(bad, np.nan, f0)


def from_file(path) -> Prosody:
    from ..audio import audio_io
    sr = audio_io.WORK_RATE
    return analyse(audio_io.load(path, sr), sr)


def from_syllables(syls, duration: float, hop_s: float = HOP_S) -> Prosody:
    """The contour a text-only line would likely have (see the module doc), in semitones around 150 Hz."""
    times = np.arange(0.0, max(duration, hop_s) + hop_s, hop_s)
    st = np.full(len(times), np.nan)
    en = np.full(len(times), -60.0)
    if not _contour_at_once(syls, times, st, en):
        by_phrase: dict[int, list] = {}
        for s in syls:
            by_phrase.setdefault(s.phrase, []).append(s)
        for ph in by_phrase.values():
            a, b = ph[0].start, ph[-1].end
            for s in ph:
                m = slice(*np.searchsorted(times, [s.start, s.end], side="left"))
                pos = (times[m] - a) / max(b - a, 1e-6)
                pitch = 1.0 - 2.0 * pos                      # declination: +1 .. -1 st over the phrase
                pitch = pitch + (2.0 if s.stressed else 0.0) + (1.0 if s.nuclear else 0.0)
                if s.last_in_phrase:
                    pitch = pitch + (4.0 if s.mark == "?" else -1.5)
                st[m] = pitch
                en[m] = -20.0 + (3.0 if s.stressed else 0.0) - (3.0 if s.last_in_phrase and s.mark != "?" else 0.0)
    f0 = 150.0 * 2.0 ** (st / 12.0)
    return Prosody(times, f0, en, "text")


def _contour_at_once(syls, times, st, en) -> bool:
    """from_syllables' loop over the syllables as a few array operations on all their frames at once, the same
    float operations per frame (an added 0.0 for a syllable the loop leaves alone changes nothing: no value here
    is -0.0). Only when the loop's writes cannot overlap (phrases in order, syllable frame ranges in order and
    disjoint, as phrasing.syllables gives); returns False (nothing written) otherwise."""
    if not syls:
        return True
    ph = [s.phrase for s in syls]
    if any(b < a for a, b in zip(ph, ph[1:])):
        return False
    first, last = {}, {}
    for s in syls:
        first.setdefault(s.phrase, s.start)
        last[s.phrase] = s.end
    i, j = np.searchsorted(times, np.array([[s.start, s.end] for s in syls]).T, side="left")
    n = np.maximum(j - i, 0)
    if (i[1:] < np.maximum(j, i)[:-1]).any():
        return False
    who = np.repeat(np.arange(len(syls)), n)
    at = np.arange(int(n.sum())) + np.repeat(i - (np.cumsum(n) - n), n)    # the frames of each syllable's range
    a = np.array([first[s.phrase] for s in syls])
    span = np.array([max(last[s.phrase] - first[s.phrase], 1e-6) for s in syls])
    stress = np.array([2.0 if s.stressed else 0.0 for s in syls])
    nuclear = np.array([1.0 if s.nuclear else 0.0 for s in syls])
    end = np.array([(4.0 if s.mark == "?" else -1.5) if s.last_in_phrase else 0.0 for s in syls])
    pos = (times[at] - a[who]) / span[who]
    pitch = 1.0 - 2.0 * pos
    st[at] = pitch + stress[who] + nuclear[who] + end[who]
    en[at] = np.array([-20.0 + (3.0 if s.stressed else 0.0) - (3.0 if s.last_in_phrase and s.mark != "?" else 0.0)
                       for s in syls])[who]
    return True


def syllable_features(pro: Prosody, syls) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per syllable: peak pitch (semitones, NaN if unvoiced), loudness (dB: the loudest 30 ms over the syllable,
    a 3-frame mean so one odd frame does not count) and the voiced share of its frames. Vectorised with reduceat
    over the syllables' frame ranges (they are in time order)."""
    n = len(pro.times)
    if not syls or n == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    st = np.append(pro.semitones(), np.nan)          # one extra sample: a range may end at the last frame
    en = np.convolve(pro.energy_db, np.ones(3) / 3, mode="same") if n >= 3 else pro.energy_db.copy()
    en = np.append(en, en[-1])
    starts = np.array([s.start for s in syls])
    ends = np.array([max(s.end, s.start + HOP_S) for s in syls])
    i = np.minimum(np.searchsorted(pro.times, starts, side="left"), n - 1)
    j = np.maximum(np.minimum(np.searchsorted(pro.times, ends, side="left"), n), i + 1)
    i = np.minimum(i, np.maximum(j - 1, 0))
    # reduceat over [i0, j0, i1, j1, ...] gives each range at the even positions; ranges must not go backwards
    j = np.maximum(j, i + 1)
    i = np.maximum.accumulate(i)
    j = np.maximum.accumulate(np.maximum(j, i + 1))
    idx = np.empty(2 * len(i), dtype=np.int64)
    idx[0::2], idx[1::2] = i, j
    idx = np.minimum(idx, n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        pitch = np.fmax.reduceat(st, idx)[0::2]
    loud = np.maximum.reduceat(en, idx)[0::2]
    vshare = np.add.reduceat(np.isfinite(st).astype(float), idx)[0::2] / (j - i)
    return pitch, loud, vshare
