"""The exchange files as hostile input and careful output: bounded reading (regular files only, a size and item
limit, JSON without recursion or giant-integer errors, times within a day, lines split only at newlines) and
writing that either replaces the target whole or leaves it as it was (a temporary file in the target's folder,
created exclusively, renamed over it)."""
from __future__ import annotations

import json
import math
import os
import stat
import tempfile

from .. import validate
from ..errors import LafalInputError

MAX_BYTES = 64 * 2 ** 20              # one exchange file: far above any real lip-sync document
MAX_ITEMS = validate.MAX_PHONEMES     # cues, labels, words or phonemes in one file
MAX_SECONDS = validate.MAX_SECONDS


def show(value) -> str:
    """A bad value, short enough for a one-line message."""
    if isinstance(value, str) and len(value) > 40:
        return repr(value[:37] + "...")
    return validate._show(value)


def lines(text: str) -> list[str]:
    """The lines of a file: only \\n, \\r\\n and a lone \\r (old Mac files) end one — str.splitlines would also
    split at U+2028, form feeds and \\x1c-\\x1e, \\x85 inside a label."""
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def count(n: int, what: str) -> None:
    if n > MAX_ITEMS:
        raise LafalInputError(f"The file has more than {MAX_ITEMS:,} {what}; split it into shorter lines.")


def seconds(x: float, what: str) -> float:
    """A time in seconds from a file: finite, not negative, at most a day."""
    if not math.isfinite(x) or x < 0:
        raise LafalInputError(f"The file has an impossible {what} ({show(x)}).")
    if x > MAX_SECONDS:
        raise LafalInputError(f"The file's {what} ({x:.6g} s) is beyond {MAX_SECONDS // 3600} hours.")
    return x


def frame(value, what: str) -> int:
    """A whole frame number from a file (an int, an integral float or a string of ASCII digits)."""
    if isinstance(value, str) and value.strip().lstrip("-").isascii() and value.strip().lstrip("-").isdigit() \
            and len(value.strip()) <= 12:
        return int(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise LafalInputError(f"The file's {what} is not a frame number ({show(value)}).")
    if isinstance(value, float) and (not math.isfinite(value) or value != int(value)):
        raise LafalInputError(f"The file's {what} is not a whole frame number ({show(value)}).")
    if abs(value) > 10 ** 12:
        raise LafalInputError(f"The file's {what} ({show(value)}) is far beyond any sound's length.")
    return int(value)


def loads_json(text: str, what: str):
    """json.loads with every failure as one sentence (bad syntax, nesting too deep, a 5000-digit integer)."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise LafalInputError(f"The {what} is not valid JSON ({exc.msg}, line {exc.lineno}).") from None
    except RecursionError:
        raise LafalInputError(f"The {what} is nested too deeply to be a lip-sync document.") from None
    except ValueError as exc:    # an integer of more than 4300 digits
        raise LafalInputError(f"The {what} is not valid JSON ({str(exc).split(';')[0]}).") from None


def read_bytes(path: str, pipes: bool = False) -> bytes:
    """The bytes of a regular file of at most MAX_BYTES. A folder or device is refused without opening it
    (/dev/zero never ends); so is a FIFO unless ``pipes`` (the CLI: ``import <(curl …)``, read up to the limit;
    in Blender a FIFO without a writer would block it)."""
    try:
        st = os.stat(path)
    except OSError as exc:
        raise LafalInputError(f"Cannot read {path}: {exc.strerror or exc}.") from None
    if stat.S_ISDIR(st.st_mode):
        raise LafalInputError(f"{path} is a folder; give a file in it.")
    fifo = pipes and stat.S_ISFIFO(st.st_mode)
    if not stat.S_ISREG(st.st_mode) and not fifo:
        raise LafalInputError(f"{path} is not a regular file (a device, pipe or socket).")
    if st.st_size > MAX_BYTES:
        raise LafalInputError(f"{path} is too big ({st.st_size / 2 ** 20:.0f} MB) for a timings file "
                              f"(at most {MAX_BYTES // 2 ** 20} MB).")
    try:
        fd = os.open(path, os.O_RDONLY | (0 if fifo else getattr(os, "O_NONBLOCK", 0)))  # a file swapped for a FIFO
        with os.fdopen(fd, "rb") as fh:
            raw = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise LafalInputError(f"Cannot read {path}: {exc.strerror or exc}.") from None
    if len(raw) > MAX_BYTES:
        raise LafalInputError(f"{path} is too big for a timings file (at most {MAX_BYTES // 2 ** 20} MB).")
    return raw


def check_input(path: str, what: str) -> str:
    """``path`` if it is an existing regular file; else one sentence that says what it is instead (a folder, a
    pipe or device, nothing) — "does not exist" for a folder sends the user looking in the wrong place."""
    if not path:
        raise LafalInputError(f"Choose {what}.")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise LafalInputError(f"{what.capitalize()} {path} does not exist.") from None
    except OSError as exc:
        raise LafalInputError(f"Cannot read {what} {path}: {exc.strerror or exc}.") from None
    if stat.S_ISDIR(st.st_mode):
        raise LafalInputError(f"{what.capitalize()} {path} is a folder; choose a file in it.")
    if not stat.S_ISREG(st.st_mode):
        raise LafalInputError(f"{what.capitalize()} {path} is not a regular file (a device, pipe or socket).")
    return path


def write_text(path: str, text: str, devices: bool = True) -> None:
    """Write ``text`` (UTF-8, \\n line ends) to ``path``: a regular file is replaced whole (through a temporary
    file beside it, keeping an existing file's mode), or left as it was on any failure; a device or pipe
    (/dev/null, /dev/stdout, a shell's process substitution) is written in place when ``devices`` (the CLI) and
    refused otherwise (Blender: a FIFO without a reader would block it); a folder is refused."""
    if not path:
        raise LafalInputError("Choose a file to write.")
    try:
        data = text.encode("utf-8")
    except UnicodeEncodeError:
        raise LafalInputError(f"Cannot write {path}: the text holds characters that are not valid UTF-8 "
                              "(a name or text given as bytes of another encoding?).") from None
    if path.endswith(("/", os.sep)) or os.path.isdir(path):
        raise LafalInputError(f"Cannot write {path.rstrip('/')}: it is a folder; give a file name.")
    real = os.path.realpath(path)          # write through a symlink the user named, as editors do
    try:
        st = os.stat(real)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise LafalInputError(f"Cannot write {path}: {exc.strerror or exc}.") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        if not devices:
            raise LafalInputError(f"Cannot write {path}: it is not a regular file (a device, pipe or socket).")
        try:
            with open(real, "wb") as fh:
                fh.write(data)
        except OSError as exc:
            raise LafalInputError(f"Cannot write {path}: {exc.strerror or exc}.") from None
        return
    folder, name = os.path.split(real)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".part", dir=folder or ".")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        if st is not None:
            os.chmod(tmp, stat.S_IMODE(st.st_mode))
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, real)
        tmp = None
    except OSError as exc:
        raise LafalInputError(f"Cannot write {path}: {exc.strerror or exc}.") from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


# how the image files Blender loads as mouths begin (PNG, JPEG, WebP = RIFF....WEBP, TIFF little/big endian)
_IMAGE_STARTS = ((b"\x89PNG\r\n\x1a\n", 0), (b"\xff\xd8\xff", 0), (b"WEBP", 8), (b"II*\x00", 0), (b"MM\x00*", 0))


def check_image(path: str) -> str:
    """``path`` if it is a regular, non-empty file that starts as a PNG, JPEG, WebP or TIFF image; else one
    sentence (Blender would load a text file named A.png as a pink placeholder, and block on a FIFO)."""
    check_input(path, "the image")
    try:
        with open(path, "rb") as fh:
            head = fh.read(16)
    except OSError as exc:
        raise LafalInputError(f"Cannot read the image {path}: {exc.strerror or exc}.") from None
    if not any(head[at:at + len(sig)] == sig for sig, at in _IMAGE_STARTS):
        raise LafalInputError(f"{os.path.basename(path)} is not a PNG, JPEG, WebP or TIFF image "
                              f"({'empty' if not head else 'other content'}); replace or remove it.")
    return path


def load_json_file(path: str, what: str):
    """A JSON document from ``path`` ('-': standard input), bounded like every exchange file: regular files and
    pipes up to MAX_BYTES, never a device read to the end of memory (/dev/zero)."""
    import sys
    if path == "-":
        stream = getattr(sys.stdin, "buffer", None)
        raw = stream.read(MAX_BYTES + 1) if stream is not None else sys.stdin.read(MAX_BYTES + 1).encode()
        if len(raw) > MAX_BYTES:
            raise LafalInputError(f"The {what} on standard input is bigger than {MAX_BYTES // 2 ** 20} MB.")
    else:
        raw = read_bytes(path, pipes=True)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise LafalInputError(f"The {what} file {path} is not valid UTF-8 (byte 0x{raw[exc.start]:02x} at "
                              f"position {exc.start}).") from None
    return loads_json(text, f"{what} file {path}")
