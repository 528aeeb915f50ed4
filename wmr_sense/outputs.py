"""Where commands write, and what they may replace: the one gate every command goes through.

- An **output folder** (``run``, ``frames``, ``compare``) is written into a temporary sibling
  ``.NAME.wmr-tmp-*`` that holds the marker file ``.wmr-sense-output`` (command, version, time)
  from its first moment, and swapped into place atomically when complete; the old folder stays
  until the swap.  An existing folder is replaced only when it carries the marker.
- A **study folder** is written in place (its store is resumable): a new or empty folder, or an
  earlier study folder, is accepted; anything else is refused.
- A **file** (``render``, ``gps-map``, ``sense --plot``) is a PNG that carries the text chunk
  ``Software: wmr-sense ...``; an existing file is replaced only when it carries it.

Everything is checked before any work starts; a refusal is one line (:class:`OutputError`).
Temporaries a killed command left beside the same output are removed by the next one - only
those with the project's naming and marker whose writer is gone (it held a lock on the marker).
"""
from __future__ import annotations

import ctypes
import errno
import fcntl
import io
import json
import os
import re
import shutil
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from . import __version__
from .errors import ConfigError, WmrSenseError

MARKER = ".wmr-sense-output"
TMP_TAG = ".wmr-tmp-"
SOFTWARE = f"wmr-sense {__version__}"
STUDY = "study"


class OutputError(WmrSenseError):
    """An output path the command may not write (``OPTION: what is wrong``)."""

    def __init__(self, option: str, message: str):
        line = f"{option}: {message}"
        super().__init__("".join(c if c.isprintable() else repr(c)[1:-1] for c in line))    # one line


# ---------------------------------------------------------------------------- what is ours
def marker_of(folder: Path) -> dict | None:
    """The marker of a folder the project wrote, or None (no marker, or not the project's)."""
    f = folder / MARKER
    try:
        if f.is_symlink() or not f.is_file() or f.stat().st_size > 4096:
            return None
        data = json.loads(f.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("software") == "wmr-sense" else None


def is_our_png(path: Path) -> bool:
    """A PNG this project wrote: its ``Software`` text chunk starts with ``wmr-sense``."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            return im.format == "PNG" and str(im.text.get("Software", "")).startswith("wmr-sense")
    except Exception:          # Pillow raises many kinds for a file that is not an image
        return False


#: Figure formats a command may write, and where each carries the software mark.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def is_our_file(path: Path) -> bool:
    """A PNG, SVG or PDF this project wrote: the PNG's ``Software`` chunk, the SVG's
    ``dc:creator`` or the PDF's ``/Creator`` entry starts with ``wmr-sense``."""
    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        return is_our_png(path)
    try:
        with open(path, "rb") as f:
            head = f.read(8192)
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 8192))
            tail = f.read()
    except OSError:
        return False
    if suffix == ".svg":
        return head.lstrip().startswith((b"<?xml", b"<svg")) and \
            re.search(rb"<dc:creator>\s*<cc:Agent>\s*<dc:title>wmr-sense", head) is not None
    if suffix == ".pdf":
        return head.startswith(b"%PDF") and b"/Creator (wmr-sense" in tail + head
    return False


def _marker_text(command: str) -> str:
    return json.dumps({"software": "wmr-sense", "version": __version__, "command": command,
                       "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}) + "\n"


# ---------------------------------------------------------------------------- checks
def safe_name(name: str, file: str, field: str) -> str:
    """A name used as a folder name: refuses '', '.', '..' and path separators."""
    if name in ("", ".", "..") or any(c in name for c in "/\\\0"):
        raise ConfigError(file, field, f"{name!r} cannot name an output folder (no '.', '..' or separators); "
                                       f"rename it or give --out")
    return name


#: Longest name (bytes) of an output: room is left for its temporary's prefix and suffix.
NAME_MAX = 255 - 32
PATH_MAX = 4000


def _short(path) -> str:
    text = str(path)
    return text if len(text) <= 120 else f"{text[:60]}...{text[-40:]}"


def _resolve(path, option: str) -> Path:
    try:
        p = Path(os.path.expanduser(str(path))).resolve()
    except (OSError, ValueError, RuntimeError) as exc:
        raise OutputError(option, f"cannot use {_short(path)!r} as a path ({exc})") from None
    if len(os.fsencode(str(p))) > PATH_MAX or any(len(os.fsencode(part)) > NAME_MAX for part in p.parts):
        raise OutputError(option, f"{_short(p)} is too long (at most {NAME_MAX} bytes a name, {PATH_MAX} in all)")
    return p


def _check_parent(path: Path, option: str) -> None:
    """The nearest existing ancestor must be a writable folder (the rest is created)."""
    anc = path.parent
    while not os.path.lexists(anc):
        anc = anc.parent
    if not anc.is_dir():
        raise OutputError(option, f"cannot create {path}: {anc} is not a folder")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(option, f"cannot create {path}: {anc} is not writable")
    try:                                  # permissions do not tell (root, read-only or pseudo file systems)
        os.rmdir(tempfile.mkdtemp(prefix=f".wmr-sense-probe{TMP_TAG}", dir=anc))
    except OSError as exc:
        raise OutputError(option, f"cannot create {path}: {exc.strerror or exc}") from None


def _refuse(option: str, path: Path, what: str = "a wmr-sense output folder"):
    return OutputError(option, f"{path} exists and is not {what} (choose another or remove it)")


def check_folder(path, option: str = "--out") -> Path:
    """The resolved path of an output folder the command may (re)place, or OutputError."""
    p = _resolve(path, option)
    try:
        cwd = Path.cwd().resolve()
    except OSError:                       # the current folder was removed: it cannot be in the way
        cwd = None
    if cwd is not None and (p == cwd or p in cwd.parents):
        raise OutputError(option, f"{p} holds the current folder; choose another")
    if os.path.lexists(p):
        mark = marker_of(p) if p.is_dir() else None
        if mark is None:
            raise _refuse(option, p)
        if mark.get("command") == STUDY:
            raise OutputError(option, f"{p} holds a study (a resumable store) and is never replaced; "
                                      f"choose another or remove it")
    _check_parent(p, option)
    return p


def check_file(path, option: str, suffixes: tuple[str, ...] = (".png",)) -> Path:
    """The resolved path of a PNG (or, with ``suffixes``, an SVG or PDF figure) the command
    may (re)place, or OutputError."""
    p = _resolve(path, option)
    if p.is_dir():
        raise OutputError(option, f"{p} is a folder; give the path of a {suffixes[0]} file")
    if p.suffix.lower() not in suffixes:
        raise OutputError(option, f"{p} must end in {' or '.join(suffixes)}"
                                  + (" (the images are PNG)" if suffixes == (".png",) else ""))
    if os.path.lexists(p):
        if not is_our_file(p):
            raise _refuse(option, p, f"a {p.suffix.lower().lstrip('.').upper()} written by wmr-sense")
    _check_parent(p, option)
    return p


def check_marked_file(path, option: str, suffixes: tuple[str, ...], is_ours, what: str) -> Path:
    """The resolved path of a non-PNG output file (a bag, a robot file) the command may
    (re)place: it ends in one of ``suffixes``; an existing file is replaced only when
    ``is_ours(path)`` recognizes it as written by wmr-sense (``what`` names the kind)."""
    p = _resolve(path, option)
    if p.is_dir():
        raise OutputError(option, f"{p} is a folder; give the path of a {'/'.join(suffixes)} file")
    if p.suffix.lower() not in suffixes:
        raise OutputError(option, f"{p} must end in {' or '.join(suffixes)}")
    if os.path.lexists(p) and not is_ours(p):
        raise _refuse(option, p, f"{what} written by wmr-sense")
    _check_parent(p, option)
    return p


def install_file(src: Path, path: Path, option: str) -> Path:
    """Move the finished file ``src`` (written beside ``path``, checked by
    :func:`check_marked_file`) over ``path`` in one rename."""
    try:
        os.chmod(src, 0o644)
        os.replace(src, path)
    except OSError as exc:
        raise OutputError(option, f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def write_marked_file(path: Path, data: bytes, option: str) -> Path:
    """Write a file checked by :func:`check_marked_file` whole (temporary sibling, then renamed)."""
    return _write_whole(path, data, option)


def distinct(paths: dict[str, Path]) -> None:
    """Refuse two options naming the same file (option -> resolved path)."""
    seen: dict[Path, str] = {}
    for option, p in paths.items():
        if p in seen:
            raise OutputError(option, f"{p} is also given to {seen[p]}")
        seen[p] = option


# ---------------------------------------------------------------------------- writing
def _mkdir(folder: Path, option: str) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(option, f"cannot create {folder}: {exc.strerror or exc}") from None


def _lock(fd: int) -> bool:
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except OSError:
        return False


def clean_stale(target: Path) -> list[Path]:
    """Remove the temporaries of ``target`` that a killed command of this project left: named
    ``.NAME.wmr-tmp-*``, holding the project's marker (folders) or being its PNG (files), and
    whose writer is gone (nobody holds the marker's lock).  Returns what was removed."""
    removed = []
    for cand in target.parent.glob(f".{target.name}{TMP_TAG}*"):
        if cand.is_symlink():
            continue
        if cand.is_dir() and marker_of(cand) is not None and _writer_gone(cand / MARKER):
            shutil.rmtree(cand, ignore_errors=True)
            removed.append(cand)
        elif cand.is_file() and is_our_png(cand) and _writer_gone(cand):
            cand.unlink(missing_ok=True)
            removed.append(cand)
    return removed


def _writer_gone(locked: Path) -> bool:
    """Nobody holds the lock a writer keeps on ``locked`` while it works."""
    try:
        fd = os.open(locked, os.O_RDONLY)
    except OSError:
        return False
    try:
        return _lock(fd)
    finally:
        os.close(fd)


_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    if fn(-100, os.fsencode(a), -100, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _swap_in(tmp: Path, out: Path) -> None:
    """Put ``tmp`` at ``out``; the old ``out`` stays whole until the swap, then is removed."""
    if not os.path.lexists(out):
        os.rename(tmp, out)
        return
    if not _exchange(tmp, out):          # no atomic exchange: two renames, the old one aside first
        aside = tmp.with_name(tmp.name + "-old")      # a temporary of ours too, if we die here
        os.rename(out, aside)
        os.rename(tmp, out)
        tmp = aside
    shutil.rmtree(tmp, ignore_errors=True)      # now the old folder


@contextmanager
def replacing_folder(path, command: str, option: str = "--out") -> Iterator[Path]:
    """Write an output folder: yields the temporary folder to fill; on success it replaces
    ``path``, on an exception it is removed and ``path`` is untouched."""
    out = check_folder(path, option)
    _mkdir(out.parent, option)
    clean_stale(out)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}{TMP_TAG}", dir=out.parent))
    except OSError as exc:
        raise OutputError(option, f"cannot write in {out.parent}: {exc.strerror or exc}") from None
    try:
        tmp.chmod(0o755)
        fd = os.open(tmp / MARKER, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    try:
        _lock(fd)                               # held while we write: marks the temporary as live
        os.write(fd, _marker_text(command).encode())
        yield tmp
        try:
            _swap_in(tmp, out)
        except OSError as exc:
            raise OutputError(option, f"cannot replace {out}: {exc.strerror or exc}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        os.close(fd)


def check_study_folder(path, option: str = "--out") -> Path:
    """The resolved path of a folder a study may write in place: new, empty, or an earlier
    study folder; anything else is refused (nothing is created yet)."""
    p = _resolve(path, option)
    if os.path.lexists(p):
        _require_study(p, option, allow_empty=True)
    else:
        _check_parent(p, option)
    return p


def existing_study_folder(path, option: str) -> Path:
    """The resolved path of an earlier study folder (``study-report``), or OutputError."""
    p = _resolve(path, option)
    if not p.is_dir():
        raise OutputError(option, f"{p} is not a study folder (no such folder)")
    _require_study(p, option, allow_empty=False)
    return p


def _require_study(p: Path, option: str, allow_empty: bool) -> None:
    what = "a wmr-sense study folder"
    if not p.is_dir():
        raise _refuse(option, p, what)
    mark = marker_of(p)
    if mark is not None:
        if mark.get("command") != STUDY:
            raise OutputError(option, f"{p} is a wmr-sense '{mark.get('command')}' output, not a study folder; "
                                      f"choose another")
    elif not (p / "study.sqlite").is_file() and not (allow_empty and not any(p.iterdir())):
        raise _refuse(option, p, what)        # (a store alone: a study folder from before the marker)


def make_study_folder(p: Path, option: str = "--out") -> None:
    """Create the study folder ``p`` (checked by :func:`check_study_folder`) and mark it."""
    _mkdir(p, option)
    if marker_of(p) is None:
        _write_whole(p / MARKER, _marker_text(STUDY).encode(), option)


def write_png(path, data: bytes, option: str) -> Path:
    """Write a PNG file whole (checked by :func:`check_file` again: never over a file that
    wmr-sense did not write); returns its resolved path."""
    return _write_whole(check_file(path, option), data, option)


def write_file(path, data: bytes, option: str) -> Path:
    """Write a figure (PNG, SVG or PDF, by its suffix) whole, checked like :func:`write_png`."""
    return _write_whole(check_file(path, option, FIGURE_SUFFIXES), data, option)


def _write_whole(path: Path, data: bytes, option: str) -> Path:
    """Into a temporary sibling, then renamed over ``path``."""
    _mkdir(path.parent, option)
    clean_stale(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}{TMP_TAG}", dir=path.parent)
    except OSError as exc:
        raise OutputError(option, f"cannot write in {path.parent}: {exc.strerror or exc}") from None
    try:
        _lock(fd)                               # held while we write: marks the temporary as live
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(option, f"cannot write {path}: {exc.strerror or exc}") from None
    return path


# ---------------------------------------------------------------------------- marked PNGs
def png_bytes(image) -> bytes:
    """An RGB (H, W, 3) uint8 or a 16-bit grey (H, W) uint16 array as a marked PNG."""
    import numpy as np
    from PIL import Image, PngImagePlugin

    info = PngImagePlugin.PngInfo()
    info.add_text("Software", SOFTWARE)
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buf, format="PNG", pnginfo=info)
    return buf.getvalue()


def figure_png(fig, dpi=None) -> bytes:
    """A matplotlib figure as a marked PNG (the figure is closed)."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=dpi if dpi is not None else "figure", metadata={"Software": SOFTWARE})
    finally:
        plt.close(fig)
    return buf.getvalue()
