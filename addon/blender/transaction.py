"""A generate run is all or nothing (issue 9.1, 9.2, 9.7): one run, one consistent scene.

Before the first write, the earlier versions of the lines the run rewrites are *parked*: their NLA tracks (mouth
and life), sound strips, caption strips and marker records are kept, muted, under another id and name, so the
writers (keys, sound, markers, life, captions, which replace a line's old version by its id) do not see them and
the new versions go where they would have gone. ``commit()`` then removes the parked versions (and their guide
voices, when no sound plays them any more); ``rollback()`` removes everything the run wrote under its line ids,
puts the parked versions back, restores the stored timings (``timings_store`` Texts), the frame range, the sync
mode, the records and a mesh that ``line.make_editable`` overrode. ``commit(done)`` keeps the lines ``done``
(Esc that keeps the lines so far) and puts the others' earlier versions back.

Every step is one pass over each collection a run touches (the owner's NLA tracks, the sequencer's strips, the
captions scene's strips, the markers), never a pass per line. (Blender's own cost of a new NLA strip grows with
the strips already on the owner, and while a run writes, the parked versions are there too: regenerating 4,000
lines as one run took 67 s of CPU against 243 s line by line, benchmarks/bench_transactions.py.)

Parked versions are muted and named "Lafal parked: …"; they exist only while a run is open. A modal run (a long
script from the UI) is open across timer steps: a file saved in between keeps them (harmless: muted, under ids
no line has).
"""
from __future__ import annotations

import os

import bpy

from . import captions, compat, keys, life as life_mod, markers, pages, scene as scene_mod, sound, targets, timings_store
from .parking import KIND_SAVED, PARK, _Named, _forget_index, _nla_owners, _parked_name, _remove_ids, _rename


def fresh_voices(reqs) -> set[str]:
    """The guide voices the requests will speak that are not on disk yet (only those may go again when the run
    is taken back: a WAV that was there before may be another file's)."""
    from . import line
    out = set()
    for req in reqs:
        if req.guide_voice and not req.audio:
            path = os.path.abspath(os.path.join(req.audio_dir or os.getcwd(), line.guide_voice_name(req)))
            if not os.path.exists(path):
                out.add(path)
    return out


class Run:
    def __init__(self, scene, reqs=()):
        """``reqs``: the run's LineRequests, before they are planned (see fresh_voices)."""
        self.scene = scene
        self.objs: dict[str, object] = {}          # object name → object
        self.ids: dict[str, set[str]] = {}         # object name → the run's line ids
        self.tracks: list[tuple] = []              # (owner, action, prop, line id, obj name, track name, action name, mute)
        self.pages: list[tuple] = []               # (owner, action, page record, line ids, obj name, track name, action name, mute)
        self.strips: list[tuple] = []              # (scene, parked name, name, line id, obj name, channel, mute, kind)
        self.marks: list[tuple] = []               # (owner, line id, obj name)
        self.texts: dict[tuple, str | None] = {}   # (obj name, line id) → the stored timings before the run
        self.voices = fresh_voices(reqs)           # guide voices the run speaks (new files)
        self.meshes: dict[str, tuple] = {}         # obj name → (mesh before make_editable, note)
        self.props: list[tuple] = []               # (holder, prop, value or None): records the run may create
        self.had_ad: list[tuple] = []              # (datablock, had animation data)
        self.open = False
        self.parked_all = False
        self.failed_line = None                    # write_lines: the line it was writing when it failed

    # --- begin: park the earlier versions -----------------------------------------------------------------------
    def begin(self, pairs) -> None:
        """``pairs``: [(obj, line id)] of every line the run will write (before the first write)."""
        from . import line
        for obj, lid in pairs:
            self.objs.setdefault(obj.name, obj)
            self.ids.setdefault(obj.name, set()).add(str(lid))
        sc = self.scene
        self.range, self.sync = (sc.frame_start, sc.frame_end), sc.sync_mode
        self.open = True      # from here on rollback() can take back whatever begin() did
        self.had_se = sc.sequence_editor is not None
        self.vid_name = sc.name + captions.SUFFIX
        self.had_vid = self.vid_name in bpy.data.scenes
        rec = sc.get(sound.RECORD)
        self.strip_record = rec.to_dict() if rec is not None else None
        for name, obj in self.objs.items():
            before = obj.data
            note = line.make_editable(obj)    # an override's linked mesh: overridden now, undone by rollback()
            if note:
                self.meshes[name] = (before, note)
            key = targets.owner(obj)
            self.props += [(key, p, key.get(p)) for p in (markers.RECORD, timings_store.INDEX_PROP,
                                                          scene_mod.CHAR_PROP)]
            ctl = life_mod.head_control(obj) if obj.type == "MESH" else None
            if ctl is not None:
                holder = ctl[1] if ctl[1] is not None else ctl[0]
                self.props.append((holder, life_mod.BASE_PROP, holder.get(life_mod.BASE_PROP)))
            for owner in _nla_owners(obj):
                self.had_ad.append((owner, owner.animation_data is not None))
                self._park_tracks(owner, name)
            self._park_markers(key, name)
        self.props.append((sc, sound.RECORD, None if rec is None else True))
        self._park_strips()
        self.parked_all = True   # from here on everything under a run's line id is the run's (_sweep_new)

    def _park_tracks(self, owner, name) -> None:
        ad = owner.animation_data
        ids = self.ids[name]
        for t in [t for t in (ad.nla_tracks if ad else ()) if pages.kind(t)]:
            act = t.strips[0].action
            held = pages.ids(act)
            if not ids & set(held):
                continue
            if not set(held) <= ids:   # the run rewrites some of the page's lines: each on its own track first
                pages.unpack(owner, t)
                continue
            self.pages.append((owner, act, act[pages.PAGE_PROP], held, name, t.name, act.name, t.mute))
            pages.retag(act, lambda lid: PARK + lid)
            t.mute = True
            _rename(t, _parked_name(t.name))
            _rename(act, _parked_name(act.name))
        for t in (ad.nla_tracks if ad else ()):
            act = t.strips[0].action if len(t.strips) else None
            if act is None:
                continue
            for prop in (keys.LINE_PROP, life_mod.LIFE_PROP_ACTION):
                lid = act.get(prop)
                if isinstance(lid, str) and lid in ids:
                    self.tracks.append((owner, act, prop, lid, name, t.name, act.name, t.mute))
                    act[prop] = PARK + lid
                    t.mute = True
                    _rename(t, _parked_name(t.name))
                    _rename(act, _parked_name(act.name))
                    break
        _forget_index(owner)

    def _park_markers(self, owner, name) -> None:
        rec = owner.get(markers.RECORD)
        if rec is None:
            return
        for lid in self.ids[name]:
            slot = markers._slot(lid)
            if slot in rec:
                rec[markers._slot(PARK + lid)] = [{"name": str(r["name"]), "frame": int(r["frame"])}
                                                  for r in rec[slot]]
                del rec[slot]
                self.marks.append((owner, lid, name))

    def _park_strips(self) -> None:
        chars = {scene_mod.character_id(o, assign=False): n for n, o in self.objs.items()}
        all_ids = set().union(*self.ids.values()) if self.ids else set()
        vid = bpy.data.scenes.get(self.vid_name)
        for sc, is_vid in ((self.scene, False), (vid, True)):
            se = sc.sequence_editor if sc is not None else None
            if se is None:
                continue
            parked = set()
            for s in list(compat.strips(se)):
                lid = s.get(keys.LINE_PROP)
                if not isinstance(lid, str) or not lid:
                    continue
                if is_vid:   # captions belong to a line id, not to a character
                    if not s.get(captions.KIND_PROP) or lid not in all_ids:
                        continue
                    owner = next(n for n, ids in self.ids.items() if lid in ids)
                else:
                    owner = chars.get(s.get(sound.CHAR_PROP))
                    if owner is None and s.get(sound.CHAR_PROP) is None and len(chars) == 1:
                        owner = next(iter(chars.values()))     # a strip from before characters existed
                    if owner is None or lid not in self.ids[owner]:
                        continue
                kind = s.get(captions.KIND_PROP)
                self.strips.append((sc, None, s.name, lid, owner, s.channel, s.mute, kind))
                i = len(self.strips) - 1
                s[keys.LINE_PROP] = PARK + lid
                if kind is not None:
                    s[KIND_SAVED] = kind
                    del s[captions.KIND_PROP]
                s.mute = True
                _rename(s, _parked_name(s.name))
                if not is_vid:
                    s.channel = 128          # out of the way: the new strip takes the channel the old one had
                self.strips[i] = (sc, s.name) + self.strips[i][2:]
                parked.add(self.strips[i][2])
            rec = sc.get(sound.RECORD) if not is_vid else None
            if rec is not None and parked:   # the record must not send the writers to a parked strip
                for k in [k for k, v in rec.items() if v in parked]:
                    del rec[k]

    # --- during the run -----------------------------------------------------------------------------------------
    def before_write(self, obj, p) -> str | None:
        """Called by line.write before it writes line ``p``: keeps the line's stored timings; returns the note of
        a mesh made editable for this object (once)."""
        key = (obj.name, str(p.request.line_id))
        if key not in self.texts:
            txt = timings_store.find(obj, p.request.line_id)
            self.texts[key] = txt.as_string() if txt is not None else None
        before = self.meshes.get(obj.name)
        if before and before[1]:
            self.meshes[obj.name] = (before[0], None)
            return before[1]
        return None

    # --- the end ------------------------------------------------------------------------------------------------
    def commit(self, done=None) -> None:
        """Keep the run's lines (only ``done`` = [(obj, line id)] when given; the others' earlier versions come
        back) and drop the earlier versions of the lines kept."""
        if not self.open:
            return
        self.open = False
        keep = None if done is None else {(o.name, str(lid)) for o, lid in done}
        kept = (lambda name, lid: True) if keep is None else (lambda name, lid: (name, lid) in keep)
        if keep is not None:   # the lines never written keep nothing of the run (e.g. the line Esc stopped)
            self._sweep_new({n: {lid for lid in ids if (n, lid) not in keep} for n, ids in self.ids.items()})
            self._restore_texts(lambda name, lid: (name, lid) not in keep)
        self._split_pages(kept)
        voices = set()
        acts = []
        by_owner = {}
        for t in self.tracks + [(e[0], e[1], None, e[3][0], e[4]) for e in self.pages if kept(e[4], e[3][0])]:
            if kept(t[4], t[3]):
                by_owner.setdefault(t[0].as_pointer(), (t[0], set()))[1].add(t[1].as_pointer())
                acts.append(t[1])
        for owner, ptrs in by_owner.values():
            ad = owner.animation_data
            for tr in [tr for tr in ad.nla_tracks if len(tr.strips) and tr.strips[0].action is not None
                       and tr.strips[0].action.as_pointer() in ptrs]:
                ad.nla_tracks.remove(tr)
            _forget_index(owner)
        _remove_ids(acts)
        sounds, named = [], _Named()
        for sc, pname, name, lid, owner, *_ in self.strips:
            if not kept(owner, lid):
                continue
            coll = compat.strips(sc.sequence_editor)
            s = named.get(sc, pname)
            if s is None:
                continue
            snd = getattr(s, "sound", None)
            if snd is not None:
                sounds.append(snd)
                if s.get(sound.GUIDE_PROP) and snd.packed_file is None:
                    voices.add(os.path.abspath(bpy.path.abspath(snd.filepath)))
            coll.remove(s)
        _remove_ids(sounds)
        parked_marks = {}
        for o, lid, n in self.marks:
            if kept(n, lid):
                parked_marks.setdefault(o.as_pointer(), (o, []))[1].append(PARK + lid)
        for o, ids in parked_marks.values():
            markers.remove_lines(self.scene, o, ids)
        self._unpark(lambda name, lid: not kept(name, lid))
        from . import line
        line._drop_unused_voices(voices)

    def rollback(self) -> None:
        """Take back everything the run wrote and bring back the earlier versions: the scene is as before.
        The guide voices the run spoke go too (also when planning failed before anything was written)."""
        from . import line
        if self.open:
            self.open = False
            self._take_back()
        line._drop_unused_voices(self.voices)
        self.voices = set()

    def _take_back(self) -> None:
        if not self.parked_all:   # begin() failed part-way: nothing was written, only put back what it parked
            self._unpark(lambda name, lid: True)
            self._restore_mesh()
            return
        self._sweep_new(self.ids)
        self._unpark(lambda name, lid: True)
        self._restore_texts(lambda name, lid: True)
        for obj in self.objs.values():
            if targets.is_other(obj):     # a rig's / 2D mouth's properties no track drives go back to rest
                targets.after_clear(obj)
        sc = self.scene
        sc.frame_start, sc.frame_end = self.range   # end first could be refused when start > end: set both
        sc.frame_start, sc.frame_end = self.range
        sc.sync_mode = self.sync
        for holder, prop, value in self.props:
            if value is None and prop in holder:
                del holder[prop]
        if self.strip_record is not None:
            sc[sound.RECORD] = self.strip_record
        vid = bpy.data.scenes.get(self.vid_name)
        if vid is not None and not self.had_vid:
            bpy.data.scenes.remove(vid)
        elif vid is not None:
            captions.video_scene(sc, create=False)   # its scene strip follows the frame range again
        if not self.had_se and sc.sequence_editor is not None and not len(compat.strips(sc.sequence_editor)):
            sc.sequence_editor_clear()
        for owner, had in self.had_ad:
            ad = owner.animation_data
            if not had and ad is not None and not len(ad.nla_tracks) and ad.action is None and not len(ad.drivers):
                owner.animation_data_clear()
        self._restore_mesh()

    def _restore_mesh(self) -> None:
        """A mesh override made by make_editable goes; the object shows the linked mesh again."""
        from . import line
        for name, (mesh, _) in self.meshes.items():
            line.undo_editable(self.objs[name], mesh)
        self.meshes.clear()

    # --- helpers ------------------------------------------------------------------------------------------------
    def _sweep_new(self, ids_of) -> None:
        """Remove what the run wrote under the line ids ``ids_of`` ({obj name: ids}): after parking, everything
        under a run's line id is the run's (line.clear_lines: one pass per collection)."""
        from . import line
        for name, ids in ids_of.items():
            if ids:
                line.clear_lines(self.scene, self.objs[name], sorted(ids))

    def _split_pages(self, which) -> None:
        """A parked page whose lines ``which`` takes only in part: unpacked (still parked), one entry per line."""
        for entry in list(self.pages):
            owner, act, rec, held, name = entry[:5]
            picks = {bool(which(name, lid)) for lid in held}
            if len(picks) < 2:
                continue
            self.pages.remove(entry)
            track = next(t for t in owner.animation_data.nla_tracks if len(t.strips) and t.strips[0].action == act)
            pages.unpack(owner, track)
            parked = {PARK + lid: lid for lid in held}
            for t in owner.animation_data.nla_tracks:
                a = t.strips[0].action if len(t.strips) else None
                for prop, prefix in ((keys.LINE_PROP, keys.PREFIX), (life_mod.LIFE_PROP_ACTION, life_mod.TRACK_PREFIX)):
                    lid = parked.get(a.get(prop)) if a is not None else None
                    if lid is not None:
                        t.mute = True
                        self.tracks.append((owner, a, prop, lid, name, prefix + lid, prefix + lid, False))
            _forget_index(owner)

    def _unpark(self, which) -> None:
        """Put the parked versions ``which(obj name, line id)`` back as they were."""
        self._split_pages(which)
        for owner, act, rec, held, name, tname, aname, mute in self.pages:
            if which(name, held[0]):
                act[pages.PAGE_PROP] = rec
                _rename(act, aname)
                for t in owner.animation_data.nla_tracks:
                    if len(t.strips) and t.strips[0].action == act:
                        t.mute = mute
                        _rename(t, tname)
                _forget_index(owner)
        by_owner = {}
        for entry in self.tracks:
            if which(entry[4], entry[3]):
                by_owner.setdefault(entry[0].as_pointer(), (entry[0], {}))[1][entry[1].as_pointer()] = entry
        for owner, entries in by_owner.values():   # one pass over each owner's tracks
            ad = owner.animation_data
            for t in list(ad.nla_tracks if ad else ()):
                act = t.strips[0].action if len(t.strips) else None
                entry = entries.get(act.as_pointer()) if act is not None else None
                if entry is not None:
                    t.mute = entry[7]
                    _rename(t, entry[5])
            _forget_index(owner)
        for owner, act, prop, lid, name, tname, aname, mute in self.tracks:
            if which(name, lid):
                act[prop] = lid
                _rename(act, aname)
        for owner, lid, name in self.marks:
            if which(name, lid):
                rec = owner[markers.RECORD]
                rec[markers._slot(lid)] = [{"name": str(r["name"]), "frame": int(r["frame"])}
                                           for r in rec[markers._slot(PARK + lid)]]
                del rec[markers._slot(PARK + lid)]
        back, named = set(), _Named()
        for sc, pname, name, lid, owner, channel, mute, kind in self.strips:
            if not which(owner, lid):
                continue
            s = named.get(sc, pname)
            if s is None:
                continue
            s[keys.LINE_PROP] = lid
            if kind is not None:
                s[captions.KIND_PROP] = kind
                del s[KIND_SAVED]
            s.mute = mute
            _rename(s, name)
            s.channel = channel
            back.add(name)
        rec = self.scene.get(sound.RECORD)
        if rec is not None and self.strip_record:
            for k, v in self.strip_record.items():
                if v in back:
                    rec[k] = v

    def _restore_texts(self, which) -> None:
        for (name, lid), body in self.texts.items():
            if not which(name, lid):
                continue
            obj = self.objs.get(name)
            if obj is None:
                continue
            if body is None:
                timings_store.remove(obj, lid)
            else:
                txt = timings_store.find(obj, lid)
                if txt is not None:
                    txt.clear()
                    txt.write(body)


def write_lines(scene, planned, run: Run | None = None, pool=None) -> list[dict]:
    """``planned`` = [(obj, rows, plan, curves)] written as one run: every line, or (on any failure, Ctrl-C
    included) none and the scene as before; the exception is raised again. ``run``: one made before planning
    (``Run(scene, reqs)``), so that the guide voices spoken for a run that fails go too."""
    from . import line
    run = run if run is not None else Run(scene)
    try:
        run.begin([(o, p.request.line_id) for o, _, p, _ in planned])
        from . import packing
        counts: dict[str, int] = {}
        for o, _, _, _ in planned:
            counts[o.name] = counts.get(o.name, 0) + 1
        out = packing.write_planned(scene, planned, run, counts, pool=pool)   # run.failed_line: the line being written
    except BaseException:
        run.rollback()
        raise
    run.commit()
    return out
