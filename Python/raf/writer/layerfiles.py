"""Where the files of depth layers go inside an entry (``docs/format.md``, "Depth layers")."""


def layer_prefix(index):
    """The folder of depth layer ``index`` inside an entry (``docs/format.md``)."""
    return "layer_%02d/" % index


def prefixed(record, prefix):
    """A copy of an array record with every file name in it (``file``, ``files``, ``count``, and
    png-light's ``transmittance``, at any depth) under ``prefix``."""
    out = {}
    for key, value in record.items():
        if key in ("file", "count", "transmittance") and isinstance(value, str):
            out[key] = prefix + value
        elif key == "files" and isinstance(value, list):
            out[key] = [prefix + v for v in value]
        elif isinstance(value, dict):
            out[key] = prefixed(value, prefix)
        else:
            out[key] = value
    return out
