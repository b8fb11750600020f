"""The options table (Python/raf/options.json) is the one source of the limits and encodings.

Python and C++ read it (raf.options; rafOptions.h generated at build time). The few places that
cannot (ParaView's server-manager XML, the web viewer's TypeScript, the scripts and the in-situ
config that still restate a list) must agree with it: this test reads each of them as text and
fails on any disagreement, so a change to the table without its copies cannot land.
"""

import ast
import json
import re

import pytest

import raf
from raf import encodings, layout, options
from conftest import PYTHON_DIR

ROOT = PYTHON_DIR.parent
TABLE = json.loads((PYTHON_DIR / "raf" / "options.json").read_text())


def test_python_reads_the_table():
    assert layout.MAX_BINS == TABLE["limits"]["bins"]["max"] == options.MAX_BINS
    assert list(encodings.ENCODINGS) == TABLE["encodings"]["names"] == list(raf.ENCODINGS)
    assert options.DEFAULT_ENCODING in options.ENCODINGS
    for name, limit in TABLE["limits"].items():
        assert limit.get("doc"), name
        if "min" in limit:
            assert limit["min"] <= limit["max"], name


def test_generated_cxx_header_template_takes_every_value_from_the_table():
    cmake = (ROOT / "Library" / "Core" / "rafOptions.cmake").read_text()
    template = (ROOT / "Library" / "Core" / "rafOptions.h.in").read_text()
    for var in re.findall(r"@(\w+)@", template):
        assert re.search(r"(string\(JSON %s |set\(%s |string\(APPEND %s )" % (var, var, var)
                         + "|JSON raf_encoding_count", cmake), var
    for limit in TABLE["limits"]:
        assert re.search(r"limits %s (min|max)" % limit, cmake), limit


def test_paraview_xml_domains():
    xml = (ROOT / "Plugin" / "RayAttenuation.xml").read_text()
    bins = re.search(r'name="NumberOfBins".*?<IntRangeDomain[^>]*min="(\d+)" max="(\d+)"', xml,
                     re.S)
    assert bins and (int(bins[1]), int(bins[2])) == (TABLE["limits"]["bins"]["min"],
                                                     TABLE["limits"]["bins"]["max"])
    size = re.search(r'name="ImageSize".*?<IntRangeDomain[^>]*max="(\d+) (\d+)"', xml, re.S)
    side = TABLE["limits"]["image_side"]["max"]
    assert size and (int(size[1]), int(size[2])) == (side, side)


def test_web_viewer_bins_limit():
    ts = (ROOT / "Web" / "src" / "store.ts").read_text()
    found = re.findall(r"bins > (\d+)", ts)
    assert found and all(int(v) == TABLE["limits"]["bins"]["max"] for v in found), found


def _encoding_lists(text):
    """Every literal list or tuple of strings in ``text`` that holds "float32" and "png16"."""
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.List, ast.Tuple)) and node.elts and all(
                isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
            values = [e.value for e in node.elts]
            if "float32" in values and "png16" in values:
                out.append(values)
    return out


@pytest.mark.parametrize("script", ["Python/raf_generate.py",
                                    "Python/catalyst/raf_catalyst_support.py",
                                    "Python/raf/commands/encode.py"])
def test_scripts_restate_no_other_encoding_list(script):
    for values in _encoding_lists((ROOT / script).read_text()):
        assert values == TABLE["encodings"]["names"], (script, values)


def test_insitu_config_encodings():
    cxx = (ROOT / "Adaptor" / "src" / "rafInsituConfig.cxx").read_text()
    for literal in re.findall(r"\{\s*(\"float32\"[^}]*)\}", cxx):
        assert re.findall(r'"([^"]+)"', literal) == TABLE["encodings"]["names"], literal
