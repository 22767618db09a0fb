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
