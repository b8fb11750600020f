"""Opening the files a store names, under the reader contract of ``docs/format.md``
("Reading hostile stores"); the C++ twin is ``Library/Store/rafStoreFiles.h``.

A store is untrusted input. Every file it names is opened relative to a directory the reader
already trusts (the store or entry directory the user gave, or an entry directory reached from
it) one path component at a time, without following symbolic links (``O_NOFOLLOW``), and must be
a regular file: a link (even one that stays inside the store), a FIFO, a device or a socket is
refused before it is read, so a store can neither make a reader open files outside it nor hang
it on a pipe nor feed it ``/dev/zero``. The descriptor is checked again with ``fstat`` after
opening, so a file swapped for a FIFO in between is refused too. Reads are bounded by the size
``fstat`` reported and by the caller's limit; every failure is a :class:`~raf.RafError` naming
the file.
"""

import os
import stat as _stat
from pathlib import Path

from .errors import RafError

_O_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
_O_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_O_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
_O_DIRECTORY = getattr(os, "O_DIRECTORY", 0)
_O_BINARY = getattr(os, "O_BINARY", 0)


def _kind(mode):
    if _stat.S_ISLNK(mode):
        return "a symbolic link (stores may not hold links)"
    if _stat.S_ISDIR(mode):
        return "a directory"
    if _stat.S_ISFIFO(mode):
        return "a FIFO"
    if _stat.S_ISCHR(mode) or _stat.S_ISBLK(mode):
        return "a device"
    if _stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _components(rel, where):
    parts = str(rel).split("/")
    if not rel or any(p in ("", ".", "..") for p in parts) or "\0" in str(rel):
        raise RafError("%s: %r is not a plain relative path" % (where, str(rel)))
    return parts


def _prefix(where):
    return "%s: " % where if where else ""


def _fail(where, path, exc):
    if isinstance(exc, FileNotFoundError):
        if not where:
            return RafError("%s: file not found" % path)
        return RafError("%s: names %s, which does not exist" % (where, path))
    return RafError("%s%s: cannot open: %s" % (_prefix(where), path, exc.strerror or exc))


def _walk(directory, parts, where):
    """A descriptor of ``directory/parts[0]/.../parts[-2]``, each component a real directory."""
    try:
        dfd = os.open(str(directory), os.O_RDONLY | _O_DIRECTORY | _O_CLOEXEC)
    except OSError as exc:
        raise _fail(where, directory, exc) from None
    try:
        for i, part in enumerate(parts[:-1]):
            sub = Path(directory, *parts[:i + 1])
            try:
                st = os.stat(part, dir_fd=dfd, follow_symlinks=False)
            except OSError as exc:
                raise _fail(where, sub, exc) from None
            if not _stat.S_ISDIR(st.st_mode):
                raise RafError("%s%s is %s, expected a directory"
                               % (_prefix(where), sub, _kind(st.st_mode)))
            try:
                nfd = os.open(part, os.O_RDONLY | _O_DIRECTORY | _O_NOFOLLOW | _O_CLOEXEC,
                              dir_fd=dfd)
            except OSError as exc:
                raise _fail(where, sub, exc) from None
            os.close(dfd)
            dfd = nfd
    except BaseException:
        os.close(dfd)
        raise
    return dfd


def open_fd(directory, rel, where=None):
    """An open descriptor of the regular file ``directory/rel`` (see the module docstring) and
    its size: ``(fd, size)``. The caller closes ``fd``."""
    path = Path(directory) / str(rel)
    parts = _components(rel, where or str(path))
    dfd = _walk(directory, parts, where)
    try:
        try:
            st = os.stat(parts[-1], dir_fd=dfd, follow_symlinks=False)
        except OSError as exc:
            raise _fail(where, path, exc) from None
        if not _stat.S_ISREG(st.st_mode):
            raise RafError("%s%s is %s, expected a regular file"
                           % (_prefix(where), path, _kind(st.st_mode)))
        try:
            fd = os.open(parts[-1], os.O_RDONLY | _O_NOFOLLOW | _O_NONBLOCK | _O_CLOEXEC
                         | _O_BINARY, dir_fd=dfd)
        except OSError as exc:
            raise _fail(where, path, exc) from None
    finally:
        os.close(dfd)
    st = os.fstat(fd)
    if not _stat.S_ISREG(st.st_mode):
        os.close(fd)
        raise RafError("%s%s is %s, expected a regular file"
                       % (_prefix(where), path, _kind(st.st_mode)))
    return fd, st.st_size


def size(directory, rel, where=None):
    """The size in bytes of regular file ``directory/rel``."""
    fd, n = open_fd(directory, rel, where)
    os.close(fd)
    return n


def check_directory(directory, rel, where=None):
    """Refuse unless ``directory/rel`` is a directory reached without symbolic links."""
    path = Path(directory) / str(rel)
    parts = _components(rel, where or str(path))
    os.close(_walk(directory, parts + ["x"], where))


def _read_fd(fd, count, path):
    chunks, left = [], count
    while left > 0:
        try:
            b = os.read(fd, min(left, 1 << 24))
        except OSError as exc:
            raise RafError("%s: cannot read: %s" % (path, exc.strerror or exc)) from None
        if not b:
            break
        chunks.append(b)
        left -= len(b)
    return b"".join(chunks)


def read_bytes(directory, rel, where=None, limit=None, prefix=None):
    """The bytes of regular file ``directory/rel``: all of them (refused when larger than
    ``limit``), or only the first ``prefix``."""
    path = Path(directory) / str(rel)
    fd, n = open_fd(directory, rel, where)
    try:
        if prefix is not None:
            return _read_fd(fd, prefix, path)
        if limit is not None and n > limit:
            raise RafError("%s%s is %d bytes, more than the %d a store file of its kind may "
                           "hold" % (_prefix(where), path, n, limit))
        try:
            data = _read_fd(fd, n, path)
        except MemoryError:
            raise RafError("%s%s: not enough memory to read its %d bytes"
                           % (_prefix(where), path, n)) from None
        if len(data) != n:
            raise RafError("%s%s changed while it was read (%d of %d bytes)"
                           % (_prefix(where), path, len(data), n))
        return data
    finally:
        os.close(fd)


def png_header(directory, rel, where=None):
    """The (width, height, bit depth, colour type) of PNG file ``directory/rel`` from its first
    33 bytes; refused when the header claims more image data than the file can hold
    (``layout.PNG_MAX_RATIO``), so a decoder never allocates for a claim its bytes cannot back."""
    from . import layout
    from .png import _COLOR_TYPES, parse_png_header
    path = Path(directory) / str(rel)
    fd, n = open_fd(directory, rel, where)
    try:
        header = parse_png_header(_read_fd(fd, 33, path), str(path))
    finally:
        os.close(fd)
    width, height, depth, color_type = header
    raw = height * (1 + width * _COLOR_TYPES[color_type][0] * depth // 8)
    if raw > layout.PNG_MAX_RATIO * n:
        raise RafError("%s%s: corrupt PNG (its header claims %dx%d pixels, %d bytes of image "
                       "data, more than its %d bytes can hold)"
                       % (_prefix(where), path, width, height, raw, n))
    return header


def code_plane_header(directory, rel, where, width, height):
    """The header of a code plane of png-light / png-depth, ``directory/rel``: refused unless
    it is an 8-bit gray PNG ``width`` wide and ``height`` high, or ``2 * height`` when its codes
    need a second byte (the high bytes below the low ones)."""
    w, h, depth, color_type = png_header(directory, rel, where)
    if (color_type, depth, w) != (0, 8, width) or h not in (height, 2 * height):
        raise RafError("%s: %s must be an 8-bit gray PNG of %dx%d or %dx%d, it is %d-bit "
                       "of colour type %d, %dx%d" % (where, Path(directory) / str(rel), width,
                                                      height, width, 2 * height, depth,
                                                      color_type, w, h))
    return w, h, depth, color_type


def split(path):
    """``(directory, name)`` of a path given by the user: the directory is trusted as given,
    the name must be a plain file in it."""
    p = Path(path)
    return (p.parent if str(p.parent) else Path(".")), p.name
