"""The JSON of an ANALYSIS dict as the add-on stores a line's timings (blender/timings_store.py): one word a
line. Here, without bpy, so a worker process can make it with the line's other results (blender/jobs.py)."""
from __future__ import annotations

import json

COMPACT = {"ensure_ascii": False, "separators": (",", ":")}
# one encoder for every call: json.dumps with options builds a new JSONEncoder each time (30 calls a line)
encode = json.JSONEncoder(**COMPACT).encode


def analysis_json(a: dict) -> str:
    head = encode({k: v for k, v in a.items() if k != "words"})
    words = ",\n ".join(map(encode, a["words"]))
    return head[:-1] + ("," if len(head) > 2 else "") + '"words":[\n ' + words + "\n]}"
