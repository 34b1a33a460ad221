"""The output folder of a generation: checked first, locked, written in a staging folder beside it,
and put in place by renaming whole folders only when everything has succeeded.

* The staging folder ``.<name>.ocp-codegen-<random>`` is a sibling of the target, never inside it.
* A new target is the staging folder renamed. An existing one (``force``, or an empty folder) is
  replaced as a whole: it is renamed aside, the staging folder renamed in, and the old one deleted;
  files in it that a generation does not write (a user's notes) are copied into the staging folder
  first, so nothing of theirs is lost, and stale generated files do not survive.
* A lock file ``.<name>.ocp-codegen.lock`` beside the target (``fcntl.flock``) makes a second
  generation into the same folder fail at once with a clear message instead of racing the first.
* Leaving the block without ``commit`` (an error, Ctrl-C, SIGTERM in the ``ocp`` command) removes
  the staging folder; the target is as it was.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
from pathlib import Path

from ocp.core.errors import CodegenError, shorten
from ocp.core.files import check_path_name
from ocp.core.interrupts import deferred

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no lock, the target is re-checked at commit
    fcntl = None

CARRY_LIMIT_BYTES = 100_000_000
"""Most bytes of other files (not written by a generation) that ``force`` copies into the new
generation; a folder holding more is refused rather than copied."""
CARRY_LIMIT_ENTRIES = 1000
"""Most files and folders of a user's own that ``force`` copies into the new generation."""


def check_out_dir(out_dir: Path, force: bool) -> None:
    shown = shorten(str(out_dir))
    check_path_name(out_dir, "output folder", "folder", error=CodegenError)
    if out_dir.exists():
        if not out_dir.is_dir():
            raise CodegenError(f"output folder '{shown}' is a file; give a folder")
        if not force and any(out_dir.iterdir()):
            raise CodegenError(
                f"output folder '{shown}' is not empty; use --force (force=True) to replace the "
                "generated files in it, or choose a new folder"
            )
        if os.path.ismount(out_dir) or not os.access(out_dir, os.W_OK | os.X_OK):
            raise CodegenError(
                f"cannot write to the output folder '{shown}': it is read-only or a mount point"
            )
        try:
            here = Path.cwd().resolve()
        except OSError:
            here = None
        target = out_dir.resolve()
        if here is not None and (target == here or target in here.parents):
            raise CodegenError(
                f"output folder '{shown}' is the working folder or holds it; a generation replaces its "
                "folder as a whole: give a folder of its own (e.g. --out beaver_c)"
            )
    else:
        parent = out_dir.parent
        if not parent.is_dir():
            raise CodegenError(f"output folder '{shown}': folder '{shorten(str(parent))}' does not exist")


class Staging:
    """A temporary folder beside the output folder, under the folder's lock. ``commit`` puts it in
    place; leaving the block without ``commit`` removes it."""

    def __init__(self, out_dir: Path, force: bool = False):
        self.out_dir = out_dir
        self.force = force
        self.path: Path | None = None
        self._lock: int | None = None
        self._lock_path = out_dir.parent / f".{out_dir.name}.ocp-codegen.lock"

    def __enter__(self) -> Staging:
        self._acquire()
        try:
            check_out_dir(self.out_dir, self.force)  # again, now that no other generation can interfere
            self.path = self._make_sibling("ocp-codegen")
        except BaseException:
            self._release()
            raise
        return self

    def _make_sibling(self, tag: str) -> Path:
        base = self.out_dir.parent
        for _ in range(100):
            path = base / f".{self.out_dir.name}.{tag}-{secrets.token_hex(6)}"
            try:
                os.mkdir(path)  # the user's umask applies, as for any folder they create
            except FileExistsError:
                continue
            except OSError as exc:
                raise CodegenError(
                    f"cannot write to the folder '{shorten(str(base))}': {exc.strerror}"
                ) from None
            return path
        raise CodegenError(f"cannot create a temporary folder in '{shorten(str(base))}'")

    def _acquire(self) -> None:
        """Take the lock file beside the target (created if need be, removed on release)."""
        if fcntl is None:
            return
        where = shorten(str(self.out_dir))
        for _ in range(10):
            try:
                fd = os.open(self._lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise CodegenError(
                    f"cannot write to the folder '{shorten(str(self.out_dir.parent))}': {exc.strerror}"
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise CodegenError(
                    f"another ocp codegen is writing '{where}' now (lock '{shorten(str(self._lock_path))}'); "
                    "wait for it to finish, or choose another folder"
                ) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self._lock_path).st_ino
            except OSError:
                same = False
            if same:  # not a lock file that its last holder removed meanwhile
                self._lock = fd
                return
            os.close(fd)
        raise CodegenError(f"cannot lock the output folder '{where}'")

    def _release(self) -> None:
        if self._lock is not None:
            with contextlib.suppress(OSError):
                os.unlink(self._lock_path)
            os.close(self._lock)
            self._lock = None

    def commit(self, own: tuple[str, ...]) -> None:
        assert self.path is not None
        target, shown = self.out_dir, shorten(str(self.out_dir))
        try:
            if not target.exists():
                with deferred():
                    os.rename(self.path, target)
            else:
                self._carry_over(own)
                os.chmod(self.path, os.stat(target).st_mode & 0o7777)
                aside = self._make_sibling("ocp-codegen-old")
                os.rmdir(aside)  # only its name is needed
                with deferred():
                    os.rename(target, aside)
                    try:
                        os.rename(self.path, target)
                    except OSError:
                        os.rename(aside, target)
                        raise
                shutil.rmtree(aside, ignore_errors=True)
        except OSError as exc:
            raise CodegenError(f"cannot put the generated files into '{shown}': {exc.strerror}") from None
        self.path = None

    def _carry_over(self, own: tuple[str, ...]) -> None:
        """Copy the target's entries that a generation does not write into the staging folder."""
        entries = [p for p in self.out_dir.iterdir() if p.name not in own]
        if len(entries) > CARRY_LIMIT_ENTRIES:
            raise CodegenError(
                f"output folder '{shorten(str(self.out_dir))}' holds {len(entries)} files of its own; a "
                f"generation keeps at most {CARRY_LIMIT_ENTRIES}: choose a folder for the generated code"
            )
        size = sum(_size(p) for p in entries)
        if size > CARRY_LIMIT_BYTES:
            raise CodegenError(
                f"output folder '{shorten(str(self.out_dir))}' holds {size / 1e6:.0f} MB of other files; a "
                f"generation keeps at most {CARRY_LIMIT_BYTES / 1e6:.0f} MB: choose a folder for the generated code"
            )
        assert self.path is not None
        for entry in entries:
            destination = self.path / entry.name
            if entry.is_symlink():
                os.symlink(os.readlink(entry), destination)
            elif entry.is_dir():
                shutil.copytree(entry, destination, symlinks=True)
            else:
                shutil.copy2(entry, destination)

    def __exit__(self, *exc) -> None:
        try:
            if self.path is not None:
                shutil.rmtree(self.path, ignore_errors=True)
                self.path = None
        finally:
            self._release()


def _size(path: Path) -> int:
    if path.is_symlink() or not path.is_dir():
        with contextlib.suppress(OSError):
            return path.lstat().st_size
        return 0
    return sum(_size(p) for p in path.iterdir())


def write_text(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
