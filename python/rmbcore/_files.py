"""Writing files so that a failed write loses nothing (docs/design.md §8).

Every file rmbcore saves is written under a temporary name in the target's
folder and renamed over the target once it is complete: a full disk, a file
size limit or an interrupted write leaves the old file as it was (and no
empty or half-written file), because a rename within one file system
replaces the target whole or not at all.

>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> target = os.path.join(d, "a.txt")
>>> with replacing(target) as (tmp,):
...     _ = tmp.write_text("new")
>>> open(target).read(), sorted(os.listdir(d))
('new', ['a.txt'])
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path


def temporary_beside(target: str | os.PathLike[str]) -> Path:
    """A new, empty file in ``target``'s folder that keeps ``target``'s suffix (writers pick formats by it).

    The name starts with a dot and holds a random token; the file is created
    exclusively with the permissions a new file gets (the umask applies).
    """
    path = Path(target)
    for _ in range(100):
        candidate = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp{path.suffix}")
        try:
            fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return candidate
    raise FileExistsError(f"{path}: no free temporary name beside it")  # pragma: no cover


def _sync(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - not every platform opens files read-only for fsync
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover - file systems without fsync (some FUSE mounts)
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def replacing(*targets: str | os.PathLike[str]) -> Iterator[tuple[Path, ...]]:
    """Temporary paths, one beside each target, renamed over the targets when the block succeeds.

    Write the new contents to the yielded paths. When the block raises, every
    temporary file is removed and the targets are untouched; when it
    succeeds, each temporary file is flushed to disk and renamed over its
    target, in the order given (write a file that names another last).
    """
    temporaries: list[Path] = []
    try:
        for target in targets:
            temporaries.append(temporary_beside(target))
        yield tuple(temporaries)
        for tmp in temporaries:
            _sync(tmp)
        for tmp, target in zip(temporaries, targets):
            os.replace(tmp, target)
    except BaseException:
        for tmp in temporaries:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        raise
