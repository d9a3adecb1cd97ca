"""Files written atomically, and structured files read with a depth limit.

:func:`atomic_write` is the one writer of the package: every output (tables, figures, linear
models, result parts, the run records of a resumable run) goes through it.  A failure names the
path it was writing (a full disk, a folder that went away).

:func:`check_depth` refuses a TOML or JSON document nested deeper than :data:`MAX_DEPTH` levels
with :class:`~ghv_casadi.errors.GHVInputError` instead of Python's ``RecursionError`` (a document
under the size limit can still nest thousands of levels).
"""
import json
import os
import tempfile
from pathlib import Path

from ..errors import GHVInputError

#: the deepest nesting of tables and arrays a document read by the package may have
MAX_DEPTH = 64


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, writer, mode="wb"):
    """Write ``path`` by ``writer(file)`` via a temporary file in the same folder, renamed into place:
    no partial file is ever seen, and none is left when ``writer`` fails.  The file gets the mode a
    new file would get (0666 less the umask).  An ``OSError`` always names ``path``."""
    path = Path(path)
    if not path.parent.exists():
        raise GHVInputError(f"output: folder {str(path.parent)!r} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    try:
        with os.fdopen(fd, mode) as fh:
            writer(fh)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if exc.filename is None or str(exc.filename) == tmp:
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_json(obj, path):
    """``obj`` as indented JSON (``default=str``) at ``path``, atomically."""
    return atomic_write(path, lambda fh: fh.write(json.dumps(obj, indent=2, default=str) + "\n"), mode="w")


def depth(obj, limit=MAX_DEPTH):
    """The nesting depth of dicts and lists in ``obj`` (counted iteratively, stops past ``limit``)."""
    deepest, stack = 0, [(obj, 0)]
    while stack:
        node, d = stack.pop()
        if isinstance(node, dict):
            node = list(node.values())
        elif not isinstance(node, (list, tuple)):
            continue
        d += 1
        deepest = max(deepest, d)
        if deepest > limit:
            return deepest
        stack.extend((child, d) for child in node)
    return deepest


def check_depth(obj, where, limit=MAX_DEPTH):
    """``obj`` unchanged, or :class:`GHVInputError` naming ``where`` when it nests deeper than ``limit``."""
    if depth(obj, limit) > limit:
        raise GHVInputError(f"{where}: nested more than {limit} levels deep (tables or arrays)")
    return obj


def _bracket_depth(text):
    """An upper bound of the nesting of a JSON or TOML text: brackets and braces outside strings are
    counted roughly (string contents may overcount; only a deep text is refused on it)."""
    deepest = level = 0
    in_str = escape = False
    for ch in text:
        if in_str:
            if escape:
                escape = False
            elif ch == "\\":
                escape = True
            elif ch == '"':
                in_str = False
            continue
        if ch == '"':
            in_str = True
        elif ch in "[{":
            level += 1
            if level > deepest:
                deepest = level
        elif ch in "]}":
            level = max(0, level - 1)
    return deepest


def load_toml_text(text, where, limit=MAX_DEPTH):
    """``tomllib.loads(text)`` with the nesting limit (a deep inline array or table is refused before
    parsing: the parser recurses); other errors are the caller's."""
    import tomllib
    if _bracket_depth(text) > limit:
        raise GHVInputError(f"{where}: nested more than {limit} levels deep (tables or arrays)")
    try:
        doc = tomllib.loads(text)
    except RecursionError:
        raise GHVInputError(f"{where}: nested more than {limit} levels deep (tables or arrays)") from None
    return check_depth(doc, where, limit)
