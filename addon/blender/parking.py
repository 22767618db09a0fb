"""The small pieces a run's parking is made of (blender/transaction.py): the parked id and name, renaming and
removing datablocks, forgetting the line-track lookup of an owner, the owners of a face's tracks, a scene's
strips by name. Split out of transaction.py (one job: what a parked version is; transaction.py: the run)."""
from __future__ import annotations

import bpy

from . import compat, keys, life as life_mod, targets

PARK = "\x1flafal parked\x1f"     # a parked line's id is PARK + its id (no id a user types starts with \x1f)
PARK_NAME = "Lafal parked: "
KIND_SAVED = "lafal_parked_kind"   # a parked caption's kind (captions count only strips with a kind as busy)


def _parked_name(name: str) -> str:
    raw = (PARK_NAME + name).encode("utf-8")[:63]
    return raw.decode("utf-8", "ignore")


def _rename(thing, name: str) -> None:
    try:
        thing.name = name
    except (AttributeError, TypeError, RuntimeError):   # linked data: keep its name
        pass


def _remove_ids(ids) -> None:
    unused = [i for i in dict.fromkeys(ids) if i is not None and i.users == 0]
    if unused:
        bpy.data.batch_remove(unused)


def _forget_index(owner) -> None:
    """keys.py keeps a lookup record of each owner's line tracks: after retagging or removing tracks here, it is
    rebuilt in one pass on the next lookup."""
    forget = getattr(keys, "forget_index", None)
    if forget is not None:
        forget(owner)


def _nla_owners(obj) -> list:
    """The datablocks whose NLA tracks hold ``obj``'s lines: the Key (mouth and life) or the object (rigs, 2D
    mouths), and the head control's datablock (life)."""
    out = [targets.owner(obj)]
    if obj.type == "MESH":
        ctl = life_mod.head_control(obj)
        if ctl is not None and ctl[0] not in out:
            out.append(ctl[0])
    return [o for o in out if o is not None]


class _Named:
    """A scene's strips by name, read once (collection.get by name is a linear search per call)."""
    def __init__(self):
        self.maps = {}

    def get(self, sc, name):
        m = self.maps.get(sc.name)
        if m is None:
            m = self.maps[sc.name] = {s.name: s for s in compat.strips(sc.sequence_editor)} \
                if sc.sequence_editor is not None else {}
        return m.get(name)
