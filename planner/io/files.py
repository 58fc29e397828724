"""Writing a file so that a reader never sees it half-written."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def atomic_write(path: Path, content: bytes | str) -> Path:
    """Write ``content`` (text as UTF-8) to ``path`` through a temporary file in the same
    folder, flushed to disk and moved into place: ``path`` holds either its earlier
    content or all of the new, never part of it, and the temporary file is gone on any
    failure. The file is readable by everyone (mode 0644), as an ordinary file.

    Raises:
        OSError: the folder cannot be written (the caller words it for the user).
    """
    path = Path(path)
    data = content.encode("utf-8") if isinstance(content, str) else content
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


__all__ = ["atomic_write"]
