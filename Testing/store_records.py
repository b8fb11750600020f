"""What a store's JSON records name, read from the records themselves (not through the reader),
for tests that check where an encoding put its files."""


def record_files(record):
    """Every file name an array record names: plane sets (``files``), a model's count image
    (``count``), a float32 file (``file``), T's own file, also inside nested records."""
    out = []
    for key, value in record.items():
        if key in ("file", "count", "transmittance") and isinstance(value, str):
            out.append(value)
        elif key == "files":
            out.extend(value)
        elif isinstance(value, dict):
            out.extend(record_files(value))
    return out
