"""The project's table of limits, encodings and option keys (``options.json`` beside this file),
the one place they are written: the C++ libraries are generated from the same file at build time
(the in-situ config reader loops over the same keys), and so is the web viewer's ``options.ts``.

``LIMITS[name]`` is a dict with ``min``/``max`` (where they apply) and ``doc``; ``ENCODINGS`` the
encoding names in their documented order, ``DEFAULT_ENCODING`` the one writers use unless told.

``KEYS[name]`` is one generator / filter / in-situ key (docs/options.md renders them all): its
``type``, range (``min``/``max``, ``exclusive_min``), ``choices``, ``default`` and ``doc``, with
``insitu`` (a key of the in-situ and Catalyst configuration), ``generate`` (an option of
raf_generate.py, with what differs there) and ``filter`` (the ParaView property it sets).
:func:`check` is the one check of a value, with the one wording of its error, that the C++ reader
(Adaptor/src/rafInsituKeys.cxx) repeats word for word.

    /usr/bin/python3 -m raf.options markdown     # docs/options.md
    /usr/bin/python3 -m raf.options typescript   # Web/src/options.ts
"""

import copy
import json
import math
import sys
from pathlib import Path

from .errors import RafError

TABLE = json.loads((Path(__file__).resolve().parent / "options.json").read_text())
LIMITS = TABLE["limits"]
ENCODINGS = tuple(TABLE["encodings"]["names"])
DEFAULT_ENCODING = TABLE["encodings"]["default"]

MAX_BINS = LIMITS["bins"]["max"]
MAX_IMAGE_SIDE = LIMITS["image_side"]["max"]
MAX_OUTPUT_BYTES = LIMITS["output_bytes"]["max"]


def _resolve(spec):
    """A key's entry with its references filled in: ``limit`` (min/max of LIMITS) and
    ``choices_from: encodings`` (the encoding names and the default encoding)."""
    spec = copy.deepcopy(spec)
    if "limit" in spec:
        for bound in ("min", "max"):
            if bound in LIMITS[spec["limit"]]:
                spec.setdefault(bound, LIMITS[spec["limit"]][bound])
    if spec.get("choices_from") == "encodings":
        spec["choices"] = list(ENCODINGS)
        spec.setdefault("default", DEFAULT_ENCODING)
    return spec


KEYS = {name: _resolve(spec) for name, spec in TABLE["keys"].items()}
INSITU_KEYS = tuple(n for n, s in KEYS.items() if s.get("insitu"))
GENERATE_KEYS = tuple(n for n, s in KEYS.items() if "generate" in s)
LIST_TYPES = ("ints", "numbers")


def default(name):
    """The key's default (a fresh copy: lists may be changed by the caller)."""
    return copy.deepcopy(KEYS[name].get("default"))


def insitu_defaults():
    """Every in-situ / Catalyst configuration key with its default."""
    return {name: default(name) for name in INSITU_KEYS}


def _g(x):
    """A number as the table and the messages write it: 1 not 1.0, 1e+06 as 1000000."""
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def _bounds(spec, noun):
    lo, hi = spec.get("min"), spec.get("max")
    if lo is not None and hi is not None:
        return "%s in %s..%s" % (noun, _g(lo), _g(hi))
    if lo is not None:
        return "%s %s %s" % (noun, ">" if spec.get("exclusive_min") else ">=", _g(lo))
    if hi is not None:
        return "%s <= %s" % (noun, _g(hi))
    return None


def _scalar_wanted(spec):
    t = spec["type"]
    if t == "int":
        text = _bounds(spec, "an integer") or "an integer"
        for v in spec.get("also", ()):
            text += " or '%s'" % v
        return text
    if t == "number":
        return _bounds(spec, "a number") or "a finite number"
    raise KeyError(t)


#: What a value of each type whose wording does not depend on the key must be.
_FIXED_WANTED = {
    "bool": "true or false",
    "string": "a non-empty string",
    "path": "a path",
    "object": "an object",
    "key_value": "KEY=VALUE",
    "cameras": "a non-empty list of camera objects",
    "opacity": "a ParaView preset file or a list of [v, a] points",
}


def wanted(name, cli=False):
    """What the key's value must be, in words (the second half of every error about it); on
    the command line (``cli``) without what a null value means, which it cannot give."""
    spec = KEYS[name]
    t = spec["type"]
    if t in ("int", "number"):
        text = _scalar_wanted(spec)
    elif t in LIST_TYPES:
        elem = _scalar_wanted(dict(spec, type="int" if t == "ints" else "number"))
        if spec.get("increasing"):
            text = "[%s] of finite numbers with %s" % (", ".join(spec["names"]),
                                                      " < ".join(spec["names"]))
        elif "names" in spec:
            text = "[%s], each %s" % (", ".join(spec["names"]), elem)
        elif elem in ("an integer", "a finite number"):
            text = "%d %ss" % (spec["length"], elem.split(" ", 1)[1])
        else:
            text = "%d %ss, each %s" % (spec["length"], elem.split(" ")[1],
                                        elem.split(" ", 2)[2])
    elif t in _FIXED_WANTED:
        text = _FIXED_WANTED[t]
    elif t == "choice":
        quoted = ["'%s'" % c for c in spec["choices"]]
        text = " or ".join(quoted) if len(quoted) == 2 else "one of " + ", ".join(quoted)
    elif t == "choice_list":
        text = "a list of " + ", ".join("'%s'" % c for c in spec["choices"])
        if spec.get("aliases"):
            text += " (or %s)" % ", ".join(spec["aliases"])
    else:
        raise KeyError("options.json: key %r has the unknown type %r" % (name, t))
    extras = [spec[k] for k in ("unit", "note") if k in spec]
    if spec.get("nullable") and "null_means" in spec and not cli:
        extras.append("or null: " + spec["null_means"])
    return text + (" (%s)" % "; ".join(extras) if extras else "")


def _is_int(v):
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _in_bounds(spec, v):
    lo, hi = spec.get("min"), spec.get("max")
    if lo is not None and (v <= lo if spec.get("exclusive_min") else v < lo):
        return False
    return hi is None or v <= hi


def _scalar_ok(spec, t, v):
    if t == "int":
        return _is_int(v) and _in_bounds(spec, v)
    return _is_number(v) and _in_bounds(spec, v)


def normalize(name, value):
    """The value in its one form (a channel list with its aliases resolved, a list for a
    tuple), or None when it is not a value of the key. ``cameras`` and ``opacity`` are
    checked by their own code (their files and fields), here only passed on."""
    spec = KEYS[name]
    t = spec["type"]
    if value is None:
        return None
    if t in ("int", "number"):
        if value in spec.get("also", ()) or _scalar_ok(spec, t, value):
            return value
        return None
    if t in LIST_TYPES:
        elem = "int" if t == "ints" else "number"
        if (not isinstance(value, (list, tuple)) or len(value) != spec["length"]
                or not all(_scalar_ok(spec, elem, v) for v in value)):
            return None
        if spec.get("increasing") and not all(a < b for a, b in zip(value, value[1:])):
            return None
        return list(value)
    if t == "bool":
        return value if isinstance(value, bool) else None
    if t in ("string", "path"):
        return value if isinstance(value, str) and value else None
    if t == "choice":
        return value if isinstance(value, str) and value in spec["choices"] else None
    if t == "choice_list":
        if isinstance(value, str):
            value = [s.strip() for s in value.split(",") if s.strip()]
        if not isinstance(value, (list, tuple)) or not all(isinstance(s, str) for s in value):
            return None
        aliases = spec.get("aliases", {})
        out = [aliases.get(s, s) for s in value]
        if not all(s in spec["choices"] for s in out):
            return None
        return list(dict.fromkeys(out))
    if t == "object":
        return value if isinstance(value, dict) else None
    return value


def _shown(value, cli):
    if cli and isinstance(value, (list, tuple)):
        return " ".join(map(str, value))
    return str(value) if cli else repr(value)


def check(name, value, where=None, label=None):
    """``value`` of key ``name``, checked and in its one form (see :func:`normalize`). A null
    value is the default (or stays null where the key allows it). Raises :class:`RafError`:
    ``WHERE: 'KEY' must be WANTED, got VALUE``; ``label`` names a command-line option instead
    (``--bins must be an integer in 1..256, got 0``)."""
    spec = KEYS[name]
    if value is None:
        return None if spec.get("nullable") else default(name)
    got = normalize(name, value)
    if got is None:
        head = ("%s: " % where if where else "") + (label or "'%s'" % name)
        raise RafError("%s must be %s, got %s" % (head, wanted(name, cli=bool(label)),
                                                   _shown(value, bool(label))))
    return got


def flags(name):
    """raf_generate.py's option strings of a key."""
    return KEYS[name]["generate"].get("flags") or ["--" + name.replace("_", "-")]


def add_argument(parser, name):
    """Adds key ``name`` to an argparse parser or group: its flags, type, number of values,
    choices, default, metavar and help, all from the table (the ``generate`` entry says what
    differs on the command line)."""
    spec = dict(KEYS[name], **KEYS[name]["generate"])
    t = spec["type"]
    kw = dict(dest=name, help=spec.get("help", spec["doc"]))
    if t == "bool":
        assert spec.get("default") is False, name
        kw["action"] = "store_true"
    elif t == "key_value":
        kw.update(action="append", default=[])
    else:
        kw["default"] = copy.deepcopy(spec.get("default"))
        if t in ("int", "number"):
            kw["type"] = int if t == "int" and not spec.get("also") else (
                float if t == "number" else str)
        elif t in LIST_TYPES:
            kw.update(type=int if t == "ints" else float, nargs=spec["length"])
            if "names" in spec:
                kw["metavar"] = tuple(spec["names"])
        elif t == "choice":
            kw["choices"] = spec["choices"]
    for k in ("metavar", "required"):
        if k in spec:
            kw[k] = tuple(spec[k]) if isinstance(spec[k], list) else spec[k]
    return parser.add_argument(*flags(name), **kw)


# --- renderings of the table: docs/options.md and the web build's Web/src/options.ts ---

def _value(v):
    return "null" if v is None else json.dumps(v)


def render_markdown():
    """docs/options.md: the table as a person reads it."""
    out = ["# Options, limits and encodings", "",
           "Generated from `Python/raf/options.json` by `/usr/bin/python3 -m raf.options "
           "markdown` (run in `Python/`); do not edit: change the table, regenerate, and "
           "`Testing/python/test_options.py` checks that this file is current.", "",
           "One table holds every key of the generator (`raf_generate.py`), of the ParaView "
           "filter (`Plugin/RayAttenuation.xml`, checked against the table because XML cannot "
           "read it) and of the in-situ / Catalyst configuration (`docs/insitu.md`). The C++ "
           "in-situ reader and the Python Catalyst reader loop over it, `raf_generate.py` builds "
           "its options from it, so a value is refused with the same message everywhere: "
           "`WHERE: 'KEY' must be WANTED, got VALUE` (`--KEY must be WANTED, got VALUE` on the "
           "command line).", "", "## Keys", "",
           "| key | must be | default | in situ | generator | filter property | meaning |",
           "|---|---|---|---|---|---|---|"]
    for name, spec in KEYS.items():
        gen = ", ".join("`%s`" % f for f in flags(name)) if "generate" in spec else ""
        if "generate" in spec and "default" in spec["generate"]:
            gen += " (default `%s`)" % spec["generate"]["default"]
        flt = ""
        if "filter" in spec and "per_choice" in spec["filter"]:
            flt = ", ".join("`%s` (%s)" % (prop, choice)
                            for choice, prop in spec["filter"]["per_choice"].items())
        elif "filter" in spec:
            flt = "`%s`" % spec["filter"]["property"]
            extra = [k for k in ("default", "min") if k in spec["filter"]]
            if extra:
                flt += " (%s: %s)" % (", ".join("%s %s" % (k, _value(spec["filter"][k]))
                                                for k in extra), spec["filter"]["why"])
        out.append("| `%s` | %s | `%s` | %s | %s | %s | %s |" % (
            name, wanted(name).replace("|", "\\|"), _value(spec.get("default")),
            "yes" if spec.get("insitu") else "", gen, flt, spec["doc"].replace("|", "\\|")))
    out += ["", "## Limits", "", "| limit | min | max | meaning |", "|---|---|---|---|"]
    for name, lim in LIMITS.items():
        out.append("| `%s` | %s | %s | %s |" % (name, lim.get("min", ""), lim["max"], lim["doc"]))
    out += ["", "## Encodings", "",
            "%s; the default is `%s`. %s." % (", ".join("`%s`" % e for e in ENCODINGS),
                                               DEFAULT_ENCODING, TABLE["encodings"]["doc"]), ""]
    return "\n".join(out)


def render_typescript():
    """Web/src/options.ts: the limits, encodings and key defaults the viewer uses."""
    keys = {n: {k: s[k] for k in ("type", "min", "max", "choices", "default") if k in s}
            for n, s in KEYS.items()}
    lines = ["// Generated from Python/raf/options.json by `/usr/bin/python3 -m raf.options "
             "typescript`", "// (run in Python/); do not edit: change the table. "
             "Testing/python/test_options.py checks it is current.", ""]
    for name, lim in LIMITS.items():
        const = name.upper()
        if "min" in lim:
            lines.append("export const MIN_%s = %s;" % (const, json.dumps(lim["min"])))
        lines.append("export const MAX_%s = %s;" % (const, json.dumps(lim["max"])))
    lines += ["export const ENCODINGS = %s as const;" % json.dumps(list(ENCODINGS)),
              "export type Encoding = (typeof ENCODINGS)[number];",
              "export const DEFAULT_ENCODING: Encoding = %s;" % json.dumps(DEFAULT_ENCODING),
              "export const KEYS = {"]
    lines += ["  %s: %s," % (json.dumps(n), json.dumps(k)) for n, k in keys.items()]
    lines += ["} as const;", ""]
    return "\n".join(lines)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    what = {"markdown": render_markdown, "typescript": render_typescript}
    if len(argv) != 1 or argv[0] not in what:
        sys.stderr.write("usage: python3 -m raf.options markdown|typescript\n")
        return 2
    sys.stdout.write(what[argv[0]]())
    return 0


if __name__ == "__main__":
    sys.exit(main())
