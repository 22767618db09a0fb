"""Audio: the embedded guide voice (espeak-ng) and aligning a recording to its text. No bpy.

    speak(text_or_analysis, out_path, rate=1.0, pitch=50, voice="female") -> ANALYSIS JSON + audio, sample_rate
    align(audio_path, text, **opts) -> ANALYSIS JSON + per-word confidence + warnings
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import LafalAudioError, LafalInputError

__all__ = ["speak", "align", "VOICES"]

from .voice import VOICES  # noqa: E402
# load the submodule now: importing it later would rebind the name ``align`` to the module
from . import align as _align_module  # noqa: E402


def _analysis_of(text_or_analysis, rate: float) -> dict:
    from ..analyze import analyze
    if isinstance(text_or_analysis, dict):
        if "words" not in text_or_analysis:
            raise LafalInputError("The analysis has no words.")
        return text_or_analysis
    return analyze(text_or_analysis, rate=rate)


def write_wav(path: str | os.PathLike, samples: np.ndarray, sr: int) -> str:
    import soundfile as sf
    p = Path(path)
    if p.suffix.lower() not in (".wav", ""):
        raise LafalInputError(f"The guide voice is written as WAV; {p.name} should end in .wav.")
    if p.suffix == "":
        p = p.with_suffix(".wav")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_name(p.name + ".part")
        sf.write(str(tmp), np.clip(samples, -1.0, 1.0), sr, subtype="PCM_16", format="WAV")
        os.replace(tmp, p)
    except OSError as exc:
        raise LafalAudioError(f"Cannot write the guide voice to {p} ({exc.strerror or exc}).") from None
    return str(p)


def speak(text_or_analysis, out_path, rate: float = 1.0, pitch: int = 50, voice: str = "female") -> dict:
    """Speak the text with the guide voice, write ``out_path`` (WAV) and return its ANALYSIS JSON."""
    from ..analyze import retime
    from .voice import speak_words, words_from_analysis
    analysis = _analysis_of(text_or_analysis, rate)
    words, pauses = words_from_analysis(analysis, rate)
    spoken = speak_words(words, pauses, rate=rate, pitch=pitch, voice=voice)
    path = write_wav(out_path, spoken.samples, spoken.sample_rate)
    out = retime(analysis, spoken.intervals, duration=len(spoken.samples) / spoken.sample_rate)
    out["audio"] = path
    out["sample_rate"] = spoken.sample_rate
    out["voice"] = {"name": voice, "rate": rate, "pitch": pitch}
    return out


def align(audio_path, text, **opts) -> dict:
    """Align a recording to its transcript; see ``align.align`` for the options."""
    return _align_module.align(audio_path, text, **opts)
