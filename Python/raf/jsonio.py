"""JSON in and out, with errors that name the file.

Metadata written by the package may hold numpy scalars and arrays (a range computed with
``np.min``, a camera position as an array); :func:`to_json` turns them into plain JSON and
refuses NaN and infinity, which strict JSON readers (the web viewer, ``jq``) reject.
"""

import json
import math
import re
from pathlib import Path

from . import options
from .errors import RafError


#: The largest JSON file a store may hold (meta.json with 256-point colour maps is ~30 KB), and
#: the deepest nesting of its lists and objects (the format needs 4): the options table.
MAX_JSON_BYTES = options.LIMITS["json_bytes"]["max"]
MAX_JSON_DEPTH = options.LIMITS["json_depth"]["max"]


_STRINGS = re.compile(r'"(?:[^"\\]|\\.)*"')
_BRACKETS = {ord(c): c for c in "[]{}"}


def json_depth(text):
    """The deepest nesting of ``[`` and ``{`` in JSON ``text`` (strings skipped), found without
    recursion so that a hostile file cannot exhaust the stack of the parser that follows."""
    brackets = _STRINGS.sub("", text).translate(_Keep())
    depth = deepest = 0
    for c in brackets:
        if c in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
        else:
            depth -= 1
    return deepest


class _Keep(dict):
    """str.translate table keeping only the four bracket characters."""

    def __missing__(self, key):
        return _BRACKETS.get(key)


def _refuse_constant(name):
    raise ValueError("%s is not a JSON number (strict JSON has no NaN or infinity)" % name)


def parse_store_json(data, where):
    """Parse the bytes of a store's JSON file under the reader contract (``docs/format.md``):
    UTF-8 (a leading byte-order mark is ignored), nested at most ``MAX_JSON_DEPTH`` deep, strict
    JSON (no NaN, Infinity), an object at the top level. Failures are :class:`RafError`."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RafError("%s: not valid JSON: not UTF-8 text (%s)" % (where, exc)) from None
    depth = json_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise RafError("%s: not valid JSON for a store: nested %d levels deep, more than %d"
                       % (where, depth, MAX_JSON_DEPTH))
    try:
        doc = json.loads(text, parse_constant=_refuse_constant)
    except (ValueError, RecursionError) as exc:
        raise RafError("%s: not valid JSON: %s" % (where, exc)) from None
    if not isinstance(doc, dict):
        raise RafError("%s: must hold a JSON object, got a %s" % (where, type(doc).__name__))
    return doc


def read_store_json(directory, name, where=None):
    """The JSON object of file ``name`` inside trusted ``directory`` of a store: a regular file
    reached without symbolic links (:mod:`raf.storefiles`), at most ``MAX_JSON_BYTES`` long,
    parsed by :func:`parse_store_json`."""
    from . import storefiles
    path = Path(directory) / name
    data = storefiles.read_bytes(directory, name, where, limit=MAX_JSON_BYTES)
    return parse_store_json(data, str(path))


def read_json(path):
    """Parse the JSON file at ``path``; any failure is a :class:`RafError` naming it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise RafError("%s: file not found" % path) from None
    except UnicodeDecodeError as exc:
        raise RafError("%s: not UTF-8 text (%s)" % (path, exc)) from None
    except (OSError, ValueError) as exc:
        raise RafError("%s: cannot read: %s" % (path, getattr(exc, "strerror", None) or exc)) \
            from None
    except MemoryError:
        raise RafError("%s: too large to read" % path) from None
    if json_depth(text) > MAX_JSON_DEPTH:
        raise RafError("%s: not valid JSON: nested more than %d levels deep"
                       % (path, MAX_JSON_DEPTH))
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise RafError("%s: not valid JSON: %s" % (path, exc)) from None


def read_json_object(path):
    """Like :func:`read_json`, for files whose top level must be an object."""
    doc = read_json(path)
    if not isinstance(doc, dict):
        raise RafError("%s: must hold a JSON object, got a %s" % (path, type(doc).__name__))
    return doc


def _plain(value):
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return value.tolist()
    raise TypeError("%r (type %s) is not JSON serialisable" % (value, type(value).__name__))


def _is_flat(value):
    """A list of scalars, printed on one line: a 256-point colour map stays 256 lines long."""
    return isinstance(value, list) and not any(isinstance(v, (list, dict)) for v in value)


def _format(value, indent):
    """JSON text of plain ``value``: objects and lists of lists one item per line, indented by
    two spaces per level, lists of scalars on one line."""
    pad, inner = "  " * indent, "  " * (indent + 1)
    if isinstance(value, dict) and value:
        items = ["%s%s: %s" % (inner, json.dumps(k), _format(v, indent + 1))
                 for k, v in value.items()]
        return "{\n%s\n%s}" % (",\n".join(items), pad)
    if isinstance(value, list) and value and not _is_flat(value):
        items = [inner + _format(v, indent + 1) for v in value]
        return "[\n%s\n%s]" % (",\n".join(items), pad)
    return json.dumps(value, allow_nan=False, separators=(", ", ": "))


def to_json(doc, what):
    """Serialise ``doc`` (numpy values allowed) as indented JSON text; ``what`` names it in errors.

    NaN and infinity are refused (strict JSON readers such as browsers reject them).
    """
    return _format(to_plain(doc, what), 0) + "\n"


def _nonfinite_key(value, path):
    """The path (``camera.position[2]``) of the first NaN or infinity in plain ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        return path or "the value"
    items = (value.items() if isinstance(value, dict)
             else enumerate(value) if isinstance(value, list) else ())
    for k, v in items:
        found = _nonfinite_key(v, "%s[%d]" % (path, k) if isinstance(k, int)
                               else ("%s.%s" % (path, k) if path else str(k)))
        if found:
            return found
    return None


def to_plain(doc, what):
    """Return ``doc`` as plain JSON values (lists, floats, ...), as a reader would see it.

    numpy scalars and arrays become numbers and lists; anything else that JSON cannot hold,
    NaN and infinity included, is a :class:`RafError` naming ``what`` and the offending key.
    """
    try:
        plain = json.loads(json.dumps(doc, default=_plain))
    except (TypeError, ValueError) as exc:
        raise RafError("%s: cannot be written as JSON: %s" % (what, exc)) from None
    bad = _nonfinite_key(plain, "")
    if bad:
        raise RafError("%s: %s is NaN or infinite; JSON metadata must be finite" % (what, bad))
    return plain
