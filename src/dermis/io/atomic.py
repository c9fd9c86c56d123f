"""Atomic file writes: single files, groups of files written as one unit, and whole folders.

What dermis promises about every file it writes (on a local POSIX file system):

- **No truncated file under a final name.** Bytes go to a hidden temporary file in the target's
  folder (``.<name>.<random>.tmp``), are flushed and fsynced, and the temporary file is renamed
  over the target. An interrupted write (Ctrl-C, SIGTERM, kill -9, a full disk) leaves the old file
  or the new one, and at worst a hidden temporary file.
- **A group is one unit** (:func:`atomic_write_group`; a texture and its sidecar). Every temporary
  file is written in full before anything is renamed, so a failure while writing (full disk,
  permissions, a folder where a file should be) changes nothing. The renames happen while an
  exclusive ``flock`` is held on each target folder, so concurrent dermis writers of the same
  files end with one writer's complete group, never a mix. If a rename fails half-way, the files
  already renamed are put back from hard-link backups and the error is raised. Only a kill -9 or
  a power loss in the microseconds between two renames can leave a mixed group; a texture's
  sidecar records the texture's size and SHA-256 for that reason, so readers detect it
  (:func:`dermis.io.read_texture`, :func:`dermis.io.verify`).
- **A folder is one unit** (:func:`replacing_folder`; the skin kit). The new folder is built
  as a hidden sibling and exchanged with the old one in one step (Linux ``renameat2`` with
  ``RENAME_EXCHANGE``; elsewhere two renames), then the old one is removed.
- **Symbolic links are written through**: the file the link points to is replaced (its temporary
  file lives in that file's folder) and the link stays a link. A link to a missing file creates
  that file, as a shell redirection does.
- **FIFOs, terminals and /dev/null are written through** (``/dev/null``, ``/dev/stdout``, a named
  pipe; the devices of :data:`STREAM_DEVICES`): the bytes are written to the open device, which is
  never replaced. Such writes are streams, not atomic, and a texture written to one gets no sidecar
  (a device has no folder of its own to hold one). Other character devices, folders, block devices
  and sockets are refused.
- **Readers see whole groups**: :func:`shared_folder_locks` is what
  :func:`dermis.io.read_texture` holds while it reads a texture and its sidecar.
- **Leftovers are swept.** A writer holds a ``flock`` on its temporary file (or folder) while it
  works; the next write of the same name removes hidden temporaries that are older than a minute
  and that nobody holds, which is what a killed writer leaves.

Permissions: a replaced file keeps its mode; a new file gets ``0o666`` less the umask, as
``open()`` would give it.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import os
import re
import shutil
import stat
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

from dermis.errors import DermisError

#: Longest file name (bytes of one path component) that Linux file systems accept.
MAX_NAME_BYTES = 255

#: Bytes of the target's name kept in a temporary file's name, so that the temporary name
#: (``.`` + kept name + ``.`` + 8 random characters + ``.tmp``) fits :data:`MAX_NAME_BYTES`.
_TEMPORARY_NAME_BYTES = 64

#: Linux ``renameat2`` flag: swap two existing paths atomically.
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _fail(path, error: OSError) -> DermisError:
    """The one-line error for an OS failure while writing ``path``."""
    if error.errno == errno.ENAMETOOLONG:
        return DermisError(f"cannot write {path}: the name is too long for the file system; shorten it")
    if error.errno == errno.ENOSPC:
        return DermisError(f"cannot write {path}: {error.strerror or 'No space left on device'}; nothing was replaced")
    reason = error.strerror or str(error)
    return DermisError(f"cannot write {path}: {reason}")


def as_path(path, what: str = "path") -> Path:
    """``path`` as a :class:`~pathlib.Path`, refusing what cannot name a file.

    Parameters
    ----------
    path : str or os.PathLike
    what : str
        How messages name the argument (e.g. ``"texture path"``).

    Raises
    ------
    DermisError
        For ``None``, numbers, bytes, an empty string, or a name with a NUL character.
    """
    if isinstance(path, (bytes, bytearray)):
        raise DermisError(f"{what} must be a str or pathlib.Path, not bytes; decode it first")
    if not isinstance(path, (str, os.PathLike)):
        raise DermisError(f"{what} must be a file name (str or pathlib.Path), not {type(path).__name__}")
    text = os.fspath(path)
    if not isinstance(text, str):
        raise DermisError(f"{what} must be a str or pathlib.Path, not a bytes path")
    if text == "":
        raise DermisError(f"{what} is empty; give a file name")
    if "\0" in text:
        raise DermisError(f"{what} {text!r} contains a NUL character, which no file name can hold")
    return Path(text)


def _check_name(path: Path) -> None:
    size = len(os.fsencode(path.name))
    if size > MAX_NAME_BYTES:
        shown = f"{path.name[:24]}...{path.name[-16:]}"
        raise DermisError(
            f"cannot write {shown}: the file name is {size} bytes and file systems allow {MAX_NAME_BYTES} "
            "(a texture's sidecar adds 5 to its name); shorten it"
        )


def destination(path) -> tuple[Path, str]:
    """Where a write to ``path`` lands, and how: ``(real path, "file" | "stream")``.

    Symbolic links are followed to the file they name. ``"file"`` is a regular file or a name that
    does not exist yet (replaced atomically; the real path is returned); ``"stream"`` a FIFO or
    one of :data:`STREAM_DEVICES` (written through by the name given, so that ``/dev/stdout``
    reaches a pipe).

    Raises
    ------
    DermisError
        For a folder, another character device, a block device, a socket, a symbolic-link loop, a
        missing folder or a name longer than the file system allows.
    """
    path = as_path(path)
    _check_name(path)
    try:
        followed = os.stat(path)
    except FileNotFoundError:
        followed = None  # a new name, or a link to one
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise DermisError(f"cannot write {path}: the symbolic link loops; point it at a file") from None
        raise _fail(path, error) from None
    if followed is not None and (stat.S_ISCHR(followed.st_mode) or stat.S_ISFIFO(followed.st_mode)):
        # Opened by its own name: /dev/stdout names a pipe that no real path reaches.
        _check_stream(path, followed)
        return path, "stream"
    real = Path(os.path.realpath(path))
    _check_name(real)
    try:
        status = os.lstat(real)
    except FileNotFoundError:
        folder = real.parent
        if not folder.is_dir():
            shown = path.parent if str(path.parent) else Path(".")
            raise DermisError(f"cannot write {path}: folder {shown} does not exist") from None
        return real, "file"
    except OSError as error:
        raise _fail(path, error) from None
    mode = status.st_mode
    if stat.S_ISREG(mode):
        return real, "file"
    if stat.S_ISDIR(mode):
        raise DermisError(f"cannot write {path}: it is a folder; give a file name")
    if stat.S_ISLNK(mode):
        raise DermisError(f"cannot write {path}: the symbolic link loops; point it at a file")
    kind = "block device" if stat.S_ISBLK(mode) else "socket" if stat.S_ISSOCK(mode) else "special file"
    raise DermisError(f"cannot write {path}: it is a {kind}; dermis writes files, character devices and FIFOs")


#: Character devices (Linux major, minor; None: any minor) that dermis writes through: /dev/null,
#: /dev/zero and /dev/full (major 1), virtual consoles and serial lines (4), /dev/tty and
#: /dev/console (5), pseudo-terminals (136-143). Other devices (memory, watchdogs, sound...) react
#: to bytes in ways an output file must not trigger, and are refused.
STREAM_DEVICES = {(1, 3), (1, 5), (1, 7), (4, None), (5, 0), (5, 1)} | {(major, None) for major in range(136, 144)}


def _check_stream(path: Path, status: os.stat_result) -> None:
    if stat.S_ISFIFO(status.st_mode):
        return
    major, minor = os.major(status.st_rdev), os.minor(status.st_rdev)
    if (major, minor) not in STREAM_DEVICES and (major, None) not in STREAM_DEVICES:
        raise DermisError(
            f"cannot write {path}: it is a character device ({major}, {minor}) that dermis does not write to; "
            "give a file name, a pipe, a terminal or /dev/null"
        )


def is_stream(path) -> bool:
    """Whether ``path`` names a FIFO or character device (through links), written through, not replaced.

    A stream keeps its name as given: writers do not append a format's extension to it.
    """
    try:
        mode = os.stat(as_path(path)).st_mode
    except (OSError, DermisError):
        return False
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _new_file_mode() -> int:
    return 0o666 & ~_umask()


def _kept_name(real: Path) -> str:
    return os.fsencode(real.name)[:_TEMPORARY_NAME_BYTES].decode(errors="ignore")


def _temporary(real: Path, data: bytes, shown) -> tuple[str, int]:
    """Write ``data`` to a fsynced temporary file beside ``real``.

    Returns the temporary's path and an open descriptor holding an exclusive ``flock`` on it: the
    mark of a live writer, which :func:`_sweep` leaves alone. Close the descriptor when done.
    """
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{_kept_name(real)}.", suffix=".tmp", dir=real.parent)
    except OSError as error:
        raise _fail(shown, error) from None
    try:
        with contextlib.suppress(OSError):
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        view = memoryview(data)
        while view:
            view = view[os.write(handle, view) :]
        os.fsync(handle)
        try:
            mode = stat.S_IMODE(os.stat(real).st_mode)
        except FileNotFoundError:
            mode = _new_file_mode()
        os.chmod(temporary, mode)
    except OSError as error:
        Path(temporary).unlink(missing_ok=True)
        os.close(handle)
        raise _fail(shown, error) from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        os.close(handle)
        raise
    return temporary, handle


#: A leftover temporary younger than this is never swept (its writer may not have locked it yet), s.
_SWEEP_AGE_S = 60.0


def _leftovers(real: Path):
    """Hidden temporaries (and undo backups) of ``real`` in its folder: ``.<name>.<8 chars>.(tmp|bak)``."""
    pattern = re.compile(rf"\.{re.escape(_kept_name(real))}\.[a-z0-9_]{{8}}\.(tmp|bak)")
    try:
        names = os.listdir(real.parent)
    except OSError:
        return
    for name in names:
        if pattern.fullmatch(name):
            yield real.parent / name


def _abandoned(path: Path) -> bool:
    """Whether a leftover's writer is gone: old enough, and nobody holds its lock."""
    try:
        status = os.lstat(path)
    except OSError:
        return False
    if time.time() - status.st_mtime < _SWEEP_AGE_S or stat.S_ISLNK(status.st_mode):
        return False
    if path.suffix == ".bak":
        return True  # undo backups live for the microseconds of a rename
    try:
        descriptor = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return False
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except OSError:
        return False
    finally:
        os.close(descriptor)


def _sweep(real: Path) -> None:
    """Remove what killed writers of ``real`` left (a kill -9 cannot clean up after itself)."""
    for leftover in _leftovers(real):
        if _abandoned(leftover):
            with contextlib.suppress(OSError):
                if leftover.is_dir():
                    shutil.rmtree(leftover)
                else:
                    leftover.unlink()


def _write_stream(real: Path, data: bytes, shown) -> None:
    """Write ``data`` through to a character device or FIFO (opened without truncation)."""
    try:
        descriptor = os.open(real, os.O_WRONLY | os.O_NOCTTY)
    except OSError as error:
        raise _fail(shown, error) from None
    try:
        view = memoryview(data)
        while view:
            written = os.write(descriptor, view)
            view = view[written:]
    except BrokenPipeError:
        raise DermisError(f"cannot write {shown}: the reading end was closed") from None
    except OSError as error:
        raise _fail(shown, error) from None
    finally:
        os.close(descriptor)


#: Real paths of the hidden folders this process is building (:func:`replacing_folder`); their
#: liveness lock is held for the whole build, so the folder locks of writes inside them are skipped.
_BUILDING: set[str] = set()


@contextlib.contextmanager
def folder_lock(folder, *, shared: bool = False) -> Iterator[int | None]:
    """Hold an advisory ``flock`` on ``folder`` (exclusive, or shared for readers).

    Yields the folder's descriptor (so that callers can fsync it), or ``None`` where the folder
    cannot be opened or the file system has no locks; then nothing is held.
    """
    if os.path.realpath(folder) in _BUILDING:
        yield None  # a folder this process is building aside: nobody else writes there
        return
    try:
        descriptor = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        yield None
        return
    try:
        try:
            fcntl.flock(descriptor, fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
        except OSError:
            pass  # a file system without flock: writes stay atomic one by one
        yield descriptor
    finally:
        os.close(descriptor)  # closing releases the lock


@contextlib.contextmanager
def _folder_locks(folders: Sequence[Path], *, shared: bool = False) -> Iterator[list[int]]:
    """Locks on several folders, taken in a fixed order so that writers cannot deadlock."""
    with contextlib.ExitStack() as stack:
        descriptors = [stack.enter_context(folder_lock(f, shared=shared)) for f in sorted(set(folders))]
        yield [d for d in descriptors if d is not None]


@contextlib.contextmanager
def shared_folder_locks(paths: Sequence[object]) -> Iterator[None]:
    """Shared locks on the folders that hold ``paths`` (after symbolic links), for readers of a group."""
    folders = [Path(os.path.realpath(as_path(path))).parent for path in paths]
    with _folder_locks(folders, shared=True):
        yield


def _backup(real: Path) -> str | None:
    """A hidden hard link to the current ``real`` (to restore it), or None if there is none."""
    if not real.exists():
        return None
    for _ in range(8):
        name = str(real.parent / f".{_kept_name(real)}.{os.urandom(4).hex()}.bak")
        try:
            os.link(real, name)
            return name
        except FileExistsError:
            continue
        except OSError:
            return None  # no hard links here: the group can still be written, without undo
    return None


def atomic_write_group(files: Sequence[tuple[object, bytes]]) -> list[Path]:
    """Write several files as one unit (see the module notes) and return their paths.

    Parameters
    ----------
    files : sequence of (path, bytes)
        Renamed into place in this order. Put the file that describes the others first (a
        sidecar before its texture): an interruption between two renames then leaves at worst
        a description that does not match, which its hash reveals, never an undescribed file.

    Returns
    -------
    list of Path
        The paths as given.

    Raises
    ------
    DermisError
        A target that is a folder or a special file, a missing folder, a name that is too long, or
        an OS error while writing; no target has changed when it is raised.
    """
    plans = []
    for path, data in files:
        given = as_path(path)
        real, kind = destination(given)
        if kind == "stream":
            raise DermisError(f"cannot write {given}: it is a device or FIFO; write this group to files")
        plans.append((given, real, data))
    if len({real for _, real, _ in plans}) != len(plans):
        raise DermisError("two files of one write resolve to the same path; give each its own name")
    for _, real, _ in plans:
        _sweep(real)
    temporaries: list[str] = []
    descriptors_held: list[int] = []
    try:
        for given, real, data in plans:
            temporary, descriptor = _temporary(real, data, given)
            temporaries.append(temporary)
            descriptors_held.append(descriptor)
        with _folder_locks([real.parent for _, real, _ in plans]) as descriptors:
            for given, _, _ in plans:
                destination(given)  # still a file: nothing took its name while the temporaries were written
            _rename_all(plans, temporaries)
            for descriptor in descriptors:
                with contextlib.suppress(OSError):
                    os.fsync(descriptor)  # the renames themselves survive a power loss
    finally:
        for temporary in temporaries:
            Path(temporary).unlink(missing_ok=True)
        for descriptor in descriptors_held:
            os.close(descriptor)
    return [given for given, _, _ in plans]


def _rename_all(plans, temporaries: list[str]) -> None:
    """Rename every temporary over its target, undoing the earlier renames if one fails."""
    done: list[tuple[Path, str | None]] = []
    try:
        for (given, real, _), temporary in zip(plans, temporaries, strict=True):
            backup = _backup(real)
            try:
                os.replace(temporary, real)
            except BaseException as error:
                if backup is not None:
                    Path(backup).unlink(missing_ok=True)
                if isinstance(error, OSError):
                    raise _fail(given, error) from None
                raise
            done.append((real, backup))
    except BaseException:
        for real, backup in reversed(done):
            with contextlib.suppress(OSError):
                if backup is None:
                    real.unlink()
                else:
                    os.replace(backup, real)
        raise
    finally:
        for _, backup in done:
            if backup is not None:
                Path(backup).unlink(missing_ok=True)


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (or through a device/FIFO) and return ``path``.

    Raises
    ------
    DermisError
        If the folder does not exist or is not writable, the target is a folder or a special file,
        or the name is too long.
    """
    given = as_path(path)
    real, kind = destination(given)
    if kind == "stream":
        _write_stream(real, bytes(data), given)
        return given
    return atomic_write_group([(given, bytes(data))])[0]


def atomic_write_text(path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically and return the path."""
    return atomic_write_bytes(path, text.encode("utf-8"))


# --------------------------------------------------------------------------------------- folders
def _libc_renameat2():
    name = ctypes.util.find_library("c")
    try:
        function = ctypes.CDLL(name, use_errno=True).renameat2
    except (OSError, AttributeError, TypeError):
        return None
    function.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    function.restype = ctypes.c_int
    return function


def _exchange(first: Path, second: Path) -> bool:
    """Swap two existing paths in one step; False where the system or file system cannot."""
    renameat2 = _libc_renameat2()
    if renameat2 is None:
        return False
    result = renameat2(_AT_FDCWD, os.fsencode(first), _AT_FDCWD, os.fsencode(second), _RENAME_EXCHANGE)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), str(second))


def _temporary_folder(final: Path) -> Path:
    try:
        return Path(tempfile.mkdtemp(prefix=f".{_kept_name(final)}.", suffix=".tmp", dir=final.parent))
    except OSError as error:
        raise _fail(final, error) from None


def folder_destination(path) -> Path:
    """The folder a write to ``path`` replaces (symbolic links followed); its parent must exist.

    Raises
    ------
    DermisError
        If ``path`` is a file or special file, the current folder or one that holds it, or its
        parent folder is missing.
    """
    given = as_path(path, "folder")
    _check_name(given)
    real = Path(os.path.realpath(given))
    if real.exists() and not real.is_dir():
        raise DermisError(f"cannot write into {given}: it is a file, not a folder")
    here = Path.cwd()
    if real == here or real in here.parents:
        # Swapping it would leave this process (and the shell it runs in) inside the removed folder.
        raise DermisError(f"cannot replace {given}: it is the current folder or holds it; run from outside it")
    if not real.parent.is_dir():
        raise DermisError(f"cannot write {given}: folder {real.parent} does not exist")
    return real


@contextlib.contextmanager
def replacing_folder(path) -> Iterator[Path]:
    """Build a folder's new contents aside, then swap them in for the old folder in one step.

    Yields a new, empty hidden folder beside ``path``. When the ``with`` block ends normally, the
    new folder takes the place of ``path`` (Linux ``renameat2(RENAME_EXCHANGE)``, or two renames
    where the file system cannot exchange) and the old contents are removed; if the block raises,
    the new folder is removed and ``path`` is untouched. Concurrent replacements of one folder
    each swap under an exclusive lock on the parent, so the folder ends as one of them made it.
    A build interrupted by kill -9 leaves its hidden folder, which the next replacement of the
    same folder removes.

    Raises
    ------
    DermisError
        As :func:`folder_destination`, or if the parent is not writable.
    """
    final = folder_destination(path)
    _sweep(final)
    built = _temporary_folder(final)
    marker = os.open(built, os.O_RDONLY | os.O_DIRECTORY)
    _BUILDING.add(os.path.realpath(built))
    try:
        with contextlib.suppress(OSError):
            fcntl.flock(marker, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the mark of a live build, for _sweep
        try:
            yield built
            old = _swap_folder(built, final)
        except BaseException:
            shutil.rmtree(built, ignore_errors=True)
            raise
    finally:
        _BUILDING.discard(os.path.realpath(built))
        os.close(marker)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _swap_folder(built: Path, final: Path) -> Path | None:
    """Put ``built`` where ``final`` is; returns where the old folder went (to remove), if any."""
    try:
        mode = stat.S_IMODE(os.stat(final).st_mode)
    except FileNotFoundError:
        mode = 0o777 & ~_umask()
    except OSError as error:
        raise _fail(final, error) from None
    with folder_lock(final.parent) as descriptor:
        try:
            os.chmod(built, mode)
            if not os.path.lexists(final):
                os.rename(built, final)
                old = None
            elif not final.is_dir() or final.is_symlink():
                raise DermisError(f"cannot replace {final}: it is no longer a folder")
            elif _exchange(built, final):
                old = built
            else:
                old = _temporary_folder(final)
                os.rename(final, old / final.name)
                try:
                    os.rename(built, final)
                except BaseException:
                    os.rename(old / final.name, final)
                    raise
        except OSError as error:
            raise _fail(final, error) from None
        if descriptor is not None:
            with contextlib.suppress(OSError):
                os.fsync(descriptor)
    return old
