"""The lip-sync report of one line as a list of problems, each at a frame (the panel's jump buttons, batch output).

Built on ``coart.report`` (closures and lip-teeth contacts hit, holds, flickers, lead) and the aligner's per-word
confidence: a p/b/m the lips do not close on, an f/v without the lip on the teeth, each flicker, the shortest hold
when it is under the minimum, and every word whose confidence is under LOW_CONFIDENCE.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

LOW_CONFIDENCE = 0.5      # align's confidence is 0.5 at its warning threshold (audio/confidence.py)
_AT = re.compile(r"^(?P<what>.*?)@(?P<frame>-?\d+(?:\.\d+)?)")


@dataclass(frozen=True)
class Problem:
    kind: str        # "closure", "contact", "flicker", "hold", "confidence"
    frame: int
    message: str


def _at(entry: str) -> tuple[str, float] | None:
    m = _AT.match(entry)
    return (m["what"], float(m["frame"])) if m else None


def problems(rep: dict, analysis: dict | None = None, start_frame: float = 1, fps: float = 24.0) -> list[Problem]:
    out: list[Problem] = []
    labio = {p["symbol"] for w in (analysis or {}).get("words", []) for s in w["syllables"] for p in s["phonemes"]
             if p.get("viseme") == 8}
    for entry in rep.get("misses", []):
        got = _at(entry)
        if got:
            sym, f = got
            kind = "contact" if sym in labio or sym in ("f", "v") else "closure"
            what = "lower lip does not reach the teeth on" if kind == "contact" else "lips do not close on"
            out.append(Problem(kind, int(round(f)), f"The {what} '{sym}' (frame {f:.0f})."))
    for entry in rep.get("flickers", []):
        got = _at(entry)
        if got:
            out.append(Problem("flicker", int(round(got[1])), f"Flicker on {got[0]} at frame {got[1]:.0f} "
                                                              f"({entry.split('(')[-1].rstrip(')')})."))
    thr = rep.get("flicker_threshold_ms")
    if rep.get("shortest_hold_at") and thr is not None and (rep.get("shortest_hold_ms") or 1e9) < thr:
        got = _at(rep["shortest_hold_at"])
        if got:
            out.append(Problem("hold", int(round(got[1])), f"Shortest hold {rep['shortest_hold_ms']:.0f} ms on "
                                                           f"{got[0]} at frame {got[1]:.0f}."))
    for w in (analysis or {}).get("words", []):
        c = w.get("confidence")
        if isinstance(c, (int, float)) and c < LOW_CONFIDENCE:
            f = start_frame + float(w["start"]) * fps
            out.append(Problem("confidence", int(round(f)), f"'{w['text']}' may not match the recording "
                                                            f"(confidence {c:.2f}), frame {f:.0f}."))
    out.sort(key=lambda p: (p.frame, p.kind))
    return out


def summary(rep: dict) -> list[str]:
    """The report's headline numbers, one short line each (the panel's summary)."""
    pct = lambda r: "n/a" if r is None else f"{100 * r:.0f} %"  # noqa: E731
    lines = [f"Lips close on p/b/m: {pct(rep.get('bilabial_closure_rate'))} of {rep.get('bilabials', 0)}",
             f"Lip to teeth on f/v: {pct(rep.get('labiodental_rate'))} of {rep.get('labiodentals', 0)}"]
    if rep.get("shortest_hold_ms") is not None:
        lines.append(f"Shortest hold: {rep['shortest_hold_ms']:.0f} ms")
    lines.append(f"Flickers: {rep.get('flicker_count', 0)}")
    lead = rep.get("closure_lead_ms_measured")
    when = "" if lead is None else f", lips close {abs(lead):.0f} ms {'before' if lead >= 0 else 'after'} p/b/m"
    lines.append(f"Lead: {rep.get('lead_ms_setting', 0):.0f} ms (setting){when}")
    return lines


def check(analysis: dict, animation: dict) -> dict:
    """{"summary": [...], "problems": [{"kind", "frame", "message"}], "report": coart.report(...)} of one line."""
    from ..coart import report
    return _check(analysis, animation, report(animation, analysis))


def check_many(analyses: list, animations: list) -> list[dict]:
    """[check(analysis, animation)] of many lines, their reports made together (coart.report_many: the same)."""
    from ..coart.report import report_many
    return [_check(a, an, rep) for a, an, rep in zip(analyses, animations, report_many(animations, analyses))]


def _check(analysis: dict, animation: dict, rep: dict) -> dict:
    probs = problems(rep, analysis, float(animation.get("start_frame", 1)), float(animation.get("fps", 24)))
    return {"summary": summary(rep), "problems": [p.__dict__ for p in probs], "report": rep}


def report_lines(analysis: dict, animation: dict, limit: int = 20) -> list[str]:
    """The line's report for text output (batch): the summary, then one line per problem with its frame."""
    return _lines(check(analysis, animation), limit)


def report_lines_many(analyses: list, animations: list, limit: int = 20) -> list[list[str]]:
    """[report_lines(analysis, animation)] of many lines (the batch's shots), the reports made together."""
    return [_lines(chk, limit) for chk in check_many(analyses, animations)]


def _lines(chk: dict, limit: int) -> list[str]:
    out = list(chk["summary"])
    out += [f"frame {p['frame']}: {p['message']}" for p in chk["problems"][:limit]]
    if len(chk["problems"]) > limit:
        out.append(f"… and {len(chk['problems']) - limit} more")
    return out
