"""Channel → shape key matching: FACS names, ARKit aliases, viseme rigs; weighted sums."""
import numpy as np
import pytest

from addon.blender import mapping

ARKIT = ["Basis", "jawOpen", "mouthSmileLeft", "mouthSmileRight", "mouthPressLeft", "mouthPressRight",
         "mouthPucker", "mouthFunnel", "mouthClose", "eyeBlinkLeft"]


def test_facs_names_match_case_insensitively():
    rows = mapping.automap(["Basis", "au26_jawdrop", "AU24 Lip Pressor", "JawDrop"])
    assert ("AU26_JawDrop", "au26_jawdrop", 1.0) in rows
    assert ("AU24_LipPressor", "AU24 Lip Pressor", 1.0) in rows


def test_arkit_aliases_left_and_right():
    rows = mapping.automap(ARKIT)
    keys = {k for _, k, _ in rows}
    assert {"jawOpen", "mouthSmileLeft", "mouthSmileRight", "mouthPressLeft", "mouthPucker"} <= keys
    assert "mouthClose" not in keys  # inverted relative to AU25: not auto-mapped
    assert "eyeBlinkLeft" not in keys


def test_arkit_preset_case_insensitive_and_restricted_to_rig():
    rows = mapping.automap([k.upper() for k in ARKIT], "arkit")
    assert ("AU26_JawDrop", "JAWOPEN", 1.0) in rows
    assert all(k.upper() == k for _, k, _ in rows)


@pytest.mark.parametrize("prefix", ["vrc.v_", "viseme_"])
def test_viseme_rigs(prefix):
    names = ["Basis"] + [prefix + v for v in ("sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa",
                                              "E", "I", "O", "U")]
    if prefix == "vrc.v_":
        names = [n.lower() for n in names]
    rows = mapping.automap(names)
    assert rows and all(src.startswith("viseme:") for src, _, _ in rows)
    assert any(src == "viseme:b" and k.lower().endswith("pp") for src, k, _ in rows)


def test_no_match_gives_empty():
    assert mapping.automap(["Basis", "Smile", "Frown"]) == []


def test_unknown_preset_is_a_data_error():
    from addon.core.errors import LafalDataError
    with pytest.raises(LafalDataError):
        mapping.automap(ARKIT, "nope")


def test_key_curves_sum_weights_and_clamp():
    anim = {"channels": {"AU26_JawDrop": [[1, 0.0], [5, 0.8], [9, 0.0]],
                         "AU27_MouthStretch": [[1, 0.0], [3, 1.0], [9, 0.0]]},
            "frames": [{"frame": 1, "weights": [1] + [0] * 9}, {"frame": 2, "weights": [0, 1] + [0] * 8}]}
    rows = [("AU26_JawDrop", "jawOpen", 1.0), ("AU27_MouthStretch", "jawOpen", 0.5), ("AU26_JawDrop", "solo", 2.0),
            ("viseme:a", "vrc.v_aa", 1.0)]
    out = mapping.key_curves(anim, rows)
    f, v = out["jawOpen"]
    assert list(f) == [1, 3, 5, 9]
    assert v[1] == pytest.approx(0.4 + 0.5) and v[2] == pytest.approx(1.0)  # 0.8 + 0.5 * 2/3 clamped
    assert out["solo"][1].max() == 1.0  # clamped to the slider range
    assert list(out["vrc.v_aa"][1]) == [0, 1]
    assert np.all(out["jawOpen"][1] >= 0)


def _key_curves_before(animation, rows, limits=None):
    """mapping.key_curves as it was before its channels were read in one call (the reference)."""
    sources = {}
    for ch, pts in (animation.get("channels") or {}).items():
        arr = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if len(arr):
            sources[ch] = (arr[:, 0], arr[:, 1])
    sources.update({mapping.VISEME_PREFIX + k: v for k, v in mapping.viseme_curves(animation).items()})
    per_key = {}
    for src, key, weight in rows:
        if src in sources and key:
            per_key.setdefault(key, []).append((src, weight))
    out = {}
    for key, feeds in per_key.items():
        if len(feeds) == 1:
            f, v = sources[feeds[0][0]]
            v = v * feeds[0][1]
        else:
            f = np.unique(np.concatenate([sources[s][0] for s, _ in feeds]))
            v = np.zeros_like(f)
            for s, w in feeds:
                sf, sv = sources[s]
                v += w * np.interp(f, sf, sv)
        lo, hi = (limits or {}).get(key, (0.0, 1.0))
        out[key] = (f, np.clip(v, lo, hi))
    return out


def test_key_curves_read_in_one_call_are_the_curves_read_channel_by_channel():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from script_lines import distinct_lines
    from addon.core import analyze, coart
    rows_sets = [[(c, c, 1.0) for c in mapping.channels()],
                 [(c, "Mix", 0.5) for c in mapping.channels()[:3]] + [("viseme:PP", "PP", 1.0), ("AU26_JawDrop", "J", 1.7)]]
    limits = {"J": (-0.5, 1.2), "Mix": (0.0, 0.4)}
    for i, text in enumerate(distinct_lines(60)):
        doc = coart.animate(analyze.analyze(text), fps=24.0, start_frame=1 + 100 * i,
                            frames="weights" if i % 5 == 0 else "none")
        if i % 7 == 3:
            doc["channels"] = {k: [tuple(p) for p in v] for k, v in doc["channels"].items()}   # tuples: one by one
        for rows in rows_sets:
            want, got = _key_curves_before(doc, rows, limits), mapping.key_curves(doc, rows, limits)
            assert list(want) == list(got)
            for k in want:
                assert np.array_equal(want[k][0], got[k][0]) and np.array_equal(want[k][1], got[k][1])
                assert want[k][1].dtype == got[k][1].dtype
    with pytest.raises(ValueError):
        mapping.key_curves({"channels": {"AU26_JawDrop": [[1, 0.0, 3]]}}, rows_sets[0])
