"""Writing a set of files all or nothing: a staging folder on the target's file system,
then a move.

An earlier result in the target folder is replaced only once the new set is complete; on
any failure (an exception, SIGINT or SIGTERM) the staging folder is removed and the
target is left as it was. Where the staging folder goes is decided before anything is
solved (:func:`check_output_folder` tries it):

- next to the target (``.<name>.tmp-<pid>-<hex>`` in its parent), when the target does
  not exist yet or is a plain folder on its parent's file system: the whole folder is
  then swapped in one rename;
- inside the target (``<target>/.planner-tmp-<pid>-<hex>``), when the target is a mount
  point, a symlink, on another file system than its parent, or its parent cannot be
  written: the files are then moved into it one by one, each move atomic;
- when a move still fails across file systems (``EXDEV``), the files are copied into
  the target as ``.<file>.part-<pid>`` under a marker ``.planner-writing-<pid>`` and
  renamed onto their names, each rename atomic.

Names carry the writing process's id: a run killed with SIGKILL leaves its staging
folder, parts or marker behind, and the next run into the same place removes those whose
process no longer runs.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import shutil
import signal
import tempfile
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path

from planner import interrupts
from planner.errors import InputError

INSIDE_PREFIX = ".planner-tmp-"
MARKER_PREFIX = ".planner-writing-"
PROBE_PREFIX = ".planner-probe-"


def absolute(path: str | Path) -> Path:
    """``path`` made absolute and normalised ('..' resolved, symlinks kept)."""
    return Path(os.path.abspath(os.fspath(path)))


def check_output_folder(out_dir: str | Path) -> Path:
    """Check that ``out_dir`` can receive the files, before any work is done: the path is
    a folder or can be made one, and the place where the files will be staged can be
    written (tried by making and removing an empty folder there).

    Returns:
        The absolute folder path.

    Raises:
        InputError: the path is a file, lies under a file, or cannot be written.
    """
    given = str(out_dir)
    out = absolute(out_dir)
    if out.parent == out:
        raise InputError("cannot write into the file system's root; name a folder",
                         key="--out")
    if out.exists() and not out.is_dir():
        raise InputError(f"'{given}' exists and is not a folder", key="--out")
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"cannot create the output folder '{given}': {ancestor} is a file, "
                         "not a folder", key="--out")
    where = staging_parent(out) if out.exists() else ancestor
    try:  # (access() would not tell a read-only mount, a full disk, ...)
        os.rmdir(tempfile.mkdtemp(prefix=f"{PROBE_PREFIX}{os.getpid()}-", dir=where))
    except OSError as exc:
        what = "write into" if where == out else "create the output folder in"
        raise InputError(f"cannot {what} '{where}': {exc.strerror or exc}",
                         key="--out") from None
    return out


def staging_parent(out: Path) -> Path:
    """The folder in which the staging folder of target ``out`` is made: its parent when
    one rename can swap it in, else ``out`` itself (see the module's docstring)."""
    if not out.exists():
        return out.parent
    if out.is_symlink() or os.path.ismount(out) or not os.access(out.parent, os.W_OK | os.X_OK):
        return out
    if os.stat(out).st_dev != os.stat(out.parent).st_dev or not _renames_into(out):
        return out
    return out.parent


def _renames_into(out: Path) -> bool:
    """Can a folder made in ``out``'s parent be renamed into ``out``? (Not across a bind
    mount, which keeps the device number and so escapes the test above.)"""
    try:
        probe = Path(tempfile.mkdtemp(prefix=f"{PROBE_PREFIX}{os.getpid()}-", dir=out.parent))
    except OSError:
        return False
    inside = out / probe.name
    try:
        os.rename(probe, inside)
    except OSError:
        os.rmdir(probe)
        return False
    os.rmdir(inside)
    return True


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except (OSError, OverflowError):  # not ours to judge: leave it alone
        return True
    return True


def clean_stale(out: Path, managed: Iterable[str] = ()) -> list[Path]:
    """Remove what killed runs left around target ``out``: staging, swapped-out and probe
    folders in its parent; staging and probe folders, markers and parts of the
    ``managed`` files inside it; those whose process id no longer runs. Returns what was
    removed."""
    probe = re.escape(PROBE_PREFIX)
    parts = "|".join(re.escape(name) for name in managed) or "(?!)"
    patterns = [(out.parent, re.compile(rf"^(?:\.{re.escape(out.name)}\.(?:tmp|old)-|{probe})"
                                        rf"(\d+)-")),
                (out, re.compile(rf"^(?:{re.escape(INSIDE_PREFIX)}|{re.escape(MARKER_PREFIX)}|"
                                 rf"{probe}|\.(?:{parts})\.part-)(\d+)"))]
    removed = []
    for folder, pattern in patterns:
        try:
            names = os.listdir(folder) if folder.is_dir() else []
        except OSError:
            continue
        for name in names:
            m = pattern.match(name)
            if not m or _running(int(m.group(1))):
                continue
            path = folder / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                try:
                    path.unlink()
                except OSError:
                    continue
            removed.append(path)
    return removed


@contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM until the block ends (they are delivered then)."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # no such call here
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


class Staging:
    """A temporary folder on the target's file system whose files replace the target's
    on commit.

    Use as a context manager: files are written into :attr:`path`; :meth:`commit` moves
    them into place; leaving the block without a commit (or with an exception) removes
    the staging folder and changes nothing in the target.

    Args:
        out_dir: the target folder.
        managed: the file names this writer owns; when the target already holds only
            such names (an earlier result), the whole folder is swapped; otherwise (or
            when it is the working folder, a symlink or a mount point) the owned files
            are replaced one by one and other files are left alone.
    """

    def __init__(self, out_dir: str | Path, managed: Iterable[str]) -> None:
        self.out_dir = check_output_folder(out_dir)
        self.managed = frozenset(managed)
        self.path: Path | None = None
        self.removed_stale: list[Path] = []

    def __enter__(self) -> Staging:
        try:
            self.removed_stale = clean_stale(self.out_dir, self.managed)
            parent = staging_parent(self.out_dir)
            parent.mkdir(parents=True, exist_ok=True)
            prefix = (INSIDE_PREFIX if parent == self.out_dir
                      else f".{self.out_dir.name}.tmp-") + f"{os.getpid()}-"
            self.path = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
            self.path.chmod(0o777 & ~_umask())  # mkdtemp makes it private (0700)
        except OSError as exc:
            raise InputError(f"cannot create the output folder '{self.out_dir}': "
                             f"{exc.strerror or exc}", key="--out") from None
        return self

    def __exit__(self, *exc_info) -> None:
        if self.path is not None and self.path.exists():
            shutil.rmtree(self.path, ignore_errors=True)
        self.path = None

    def commit(self) -> list[Path]:
        """Move the staged files into the target; returns their final paths, sorted."""
        assert self.path is not None, "commit() outside the with block"
        names = sorted(os.listdir(self.path))
        interrupts.check()  # a signal whose KeyboardInterrupt was lost: nothing moves
        try:
            with _signals_held():
                try:
                    self._install(names)
                except OSError as exc:
                    if exc.errno != errno.EXDEV:
                        raise
                    self._copy_in(names)
        except OSError as exc:
            raise InputError(f"cannot move the files into '{self.out_dir}': "
                             f"{exc.strerror or exc}", key="--out") from None
        return [self.out_dir / n for n in names]

    def _install(self, names: list[str]) -> None:
        out, staged = self.out_dir, self.path
        if not out.exists():
            os.rename(staged, out)
            return
        existing = set(os.listdir(out)) - {staged.name}
        cwd = absolute(os.getcwd())
        holds_cwd = cwd == out or out in cwd.parents  # renaming it would move the shell
        beside = staged.parent != out
        if existing <= self.managed and not holds_cwd and beside:
            old = out.with_name(f".{out.name}.old-{os.getpid()}-{secrets.token_hex(4)}")
            os.rename(out, old)
            try:
                os.rename(staged, out)
            except OSError:
                os.rename(old, out)
                raise
            shutil.rmtree(old, ignore_errors=True)
            return
        for name in names:
            os.replace(staged / name, out / name)
        for stale in (existing & self.managed) - set(names):
            (out / stale).unlink()
        staged.rmdir()

    def _copy_in(self, names: list[str]) -> None:
        """The fallback when no move crosses to the target's file system: copy each file
        beside its final name under a marker, then rename it onto that name."""
        out, staged, pid = self.out_dir, self.path, os.getpid()
        out.mkdir(parents=True, exist_ok=True)
        marker = out / f"{MARKER_PREFIX}{pid}"
        marker.write_text("\n".join(names) + "\n", encoding="utf-8")
        left = [name for name in names if (staged / name).exists()]  # not moved yet
        parts = [out / f".{name}.part-{pid}" for name in left]
        try:
            for name, part in zip(left, parts, strict=True):
                shutil.copyfile(staged / name, part)
            for name, part in zip(left, parts, strict=True):
                os.replace(part, out / name)
            existing = set(os.listdir(out))
            for stale in (existing & self.managed) - set(names):
                (out / stale).unlink()
        finally:
            for part in parts:
                if part.exists():
                    part.unlink()
            marker.unlink()
        shutil.rmtree(staged, ignore_errors=True)


__all__ = ["Staging", "absolute", "check_output_folder", "clean_stale", "staging_parent"]
