"""The guide voice: espeak speaks our phonemes (events match them), e/é reach the audio, WAV + JSON agree."""
import numpy as np
import pytest
import soundfile as sf

from addon.core.audio import espeak, phonemes_espeak as pe, voice
from addon.core.errors import LafalInputError

ALL = [[["b", "a"], ["p", "a", "k"]], [["m", "e"], ["ny", "a"], ["ny", "i"]], [["c", "E"], ["j", "o"]],
       [["f", "i"], ["l", "u"]], [["n", "a"]], [["v", "a"], ["z", "a"]], [["d", "a"], ["t", "i", "ng"]],
       [["r", "o"], ["g", "a"], ["kh", "a", "s"]], [["h", "a"], ["sy", "a"], ["w", "a", "y"]],
       [["s", "a", "m"], ["p", "ai"]], [["p", "u"], ["l", "au"]], [["a", "m"], ["b", "oi"]]]


def test_every_symbol_has_a_mnemonic():
    from addon.core.phonemes import inventory
    assert set(inventory()) - {"sil"} | {"ʔ"} == set(pe.table())   # plus the glottal allophone of k


def test_glottal_stop_between_twin_vowels_is_spoken_as_a_glottal(tmp_path):
    from addon.core.audio import speak
    res = speak("maaf", str(tmp_path / "m.wav"))
    phs = [p for s in res["words"][0]["syllables"] for p in s["phonemes"]]
    assert [p["symbol"] for p in phs] == ["m", "a", "k", "a", "f"] and phs[2].get("allophone") == "ʔ"
    assert pe.word_mnemonics([["m", "a"], ["ʔ", "a", "f"]]) == "m'a?af"


def test_events_match_our_phonemes():
    covered = {p for w in ALL for s in w for p in s}
    assert len(covered) == 32                      # all 33 symbols but silence
    syn = espeak.synth(pe.espeak_input(ALL, [None] * len(ALL)), "id")
    expected = [pe.mnemonic(p) for w in ALL for s in w for p in s]
    names = [e.name.lstrip("',") for e in syn.events]
    assert pe._fast_match(expected, names, 0) is not None, names


def test_schwa_reaches_the_audio():
    # plain text "sekeluarga" makes espeak say é; through our phonemes it must be schwa twice
    words = [[["s", "e"], ["k", "e"], ["l", "u"], ["a", "r"], ["g", "a"]]]
    assert pe.espeak_input(words, [None]) == "[[s@k@lu'arga]],"
    names = [e.name.lstrip("',") for e in espeak.synth(pe.espeak_input(words, [None]), "id").events]
    assert names[:5] == ["s", "@", "k", "@", "l"]
    plain = [e.name.lstrip("',") for e in espeak.synth("sekeluarga", "id", phonemes=False).events]
    assert "@" not in plain[3:4]


def test_e_acute_and_stress():
    assert pe.word_mnemonics([["m", "E"], ["j", "a"]]) == "m'EdZa"
    assert pe.word_mnemonics([["b", "e"], ["s", "a", "r"]]) == "b@s'ar"      # penultimate schwa: final stress
    names = [e.name for e in espeak.synth("[[m'EdZa]]", "id").events]
    assert "'E" in names


def test_speak_words_intervals_and_closures():
    words = [[["b", "a"], ["p", "a", "k"]], [["k", "a"], ["k", "a", "k"]]]
    raw = voice.speak_words(words, [None, None], closures=False)
    sp = voice.speak_words(words, [None, None])
    assert sp.symbols == ["b", "a", "p", "a", "k", "k", "a", "k", "a", "k"]
    starts = [a for a, _ in sp.intervals]
    assert starts == sorted(starts) and all(b >= a for a, b in sp.intervals)
    # voiceless plosives inside the phrase start earlier (closure) than espeak's event (burst)
    moved = [k for k in range(len(words)) if sp.intervals[k][0] < raw.intervals[k][0] - 0.01]
    assert 2 in [k for k in range(len(sp.symbols)) if sp.intervals[k][0] < raw.intervals[k][0] - 0.01] or moved


def test_speak_writes_wav_and_json(tmp_path):
    from addon.core.audio import speak
    out = speak("Bibi sedang mencuci baju.", tmp_path / "g.wav", voice="male", rate=1.2, pitch=40)
    data, sr = sf.read(out["audio"])
    assert sr == out["sample_rate"] == 22050
    assert abs(len(data) / sr - out["duration"]) < 1e-3
    assert [w["text"] for w in out["words"]] == ["bibi", "sedang", "mencuci", "baju"]
    assert out["words"][-1]["end"] <= out["duration"]
    assert np.abs(data).max() > 0.05


def test_speak_rejects_bad_controls(tmp_path):
    from addon.core.audio import speak
    with pytest.raises(LafalInputError):
        speak("saya", tmp_path / "x.wav", voice="robot")
    with pytest.raises(LafalInputError):
        speak("saya", tmp_path / "x.wav", pitch=150)
    with pytest.raises(LafalInputError):
        speak("saya", tmp_path / "x.mp3")
