"""Documentation that repeats what lives elsewhere says the same: the Makefile recipe of
docs/insitu.md is the one the pkg-config test builds with, the store reader's help names every
encoding, and the compression range quoted for the default encoding is the measured one."""

import json
import re
import xml.etree.ElementTree as ET

from raf import options
from conftest import PYTHON_DIR

ROOT = PYTHON_DIR.parent


def _fenced_block_after(text, marker, language):
    """The first ```language block after ``marker`` in ``text``."""
    start = text.index(marker)
    match = re.compile(r"```%s\n(.*?)```" % language, re.S).search(text, start)
    assert match, "no ```%s block after %r" % (language, marker)
    return match.group(1)


def test_insitu_makefile_recipe_is_the_tested_makefile():
    """docs/insitu.md shows the Makefile of Testing/insitu/makefile_consumer after its leading
    comment (which names the test), rule for rule."""
    shown = _fenced_block_after((ROOT / "docs" / "insitu.md").read_text(),
                                "**Makefile builds (pkg-config).**", "make")
    tested = (ROOT / "Testing" / "insitu" / "makefile_consumer" / "Makefile").read_text()
    assert tested.endswith(shown), "docs/insitu.md's Makefile differs from the tested one"
    head = tested[:len(tested) - len(shown)]
    assert all(line.startswith("#") for line in head.splitlines()), head
    assert "consumer:" in shown  # the target the test runs


def test_store_reader_help_names_every_encoding():
    root = ET.parse(ROOT / "Plugin" / "RAFStoreReader.xml").getroot()
    doc = next(p for p in root.iter("RAFStoreReaderProxy")).find("Documentation")
    listed = re.search(r"in any encoding \(([^)]*)\)", doc.get("long_help")).group(1)
    assert [e.strip() for e in listed.split(",")] == list(options.ENCODINGS)


def test_default_encodings_quoted_ratio_range_is_the_measured_one():
    """The range of 'smaller than float32' quoted for png-depth (options table, store reader
    and writer help, README) is the smallest and largest ratio of the level-6 measurement."""
    results = ROOT / "Benchmarks" / "exploration" / "results" / "compact_png_depth_level6.json"
    stores = json.loads(results.read_text())["stores"]
    ratios = [s["candidates"][0]["ratio_raf"] for s in stores.values()]
    want = "%.1fx-%.1fx" % (min(ratios), max(ratios))
    for path in ("Python/raf/options.json", "Plugin/RAFStoreReader.xml", "README.md",
                 "Filters/vtkRAFStoreWriter.h", "docs/options.md"):
        assert want in (ROOT / path).read_text(), (path, want)
