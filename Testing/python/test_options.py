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


def test_web_viewer_takes_limits_and_encodings_from_the_generated_module():
    """The viewer's limits and encodings come from Web/src/options.ts (rendered from the table,
    checked current below): no number or encoding list of the table is restated in Web/src."""
    for ts in sorted((ROOT / "Web" / "src").glob("*.ts")):
        if ts.name == "options.ts":
            continue
        text = ts.read_text()
        assert not re.search(r"bins [<>]=? ?\d", text), ts.name
        for lst in re.findall(r"\[([^\]]*\"float32\"[^\]]*)\]", text):
            names = re.findall(r'"([^"]+)"', lst)
            assert not set(names) - {"float32", "png16", "png8"} or names == list(
                options.ENCODINGS), (ts.name, names)
    store = (ROOT / "Web" / "src" / "store.ts").read_text()
    assert 'from "./options"' in store and "MAX_BINS" in store and "ENCODINGS" in store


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


# --- the option keys: every generator / filter / in-situ key, one entry each ---

from raf.errors import RafError  # noqa: E402

TYPES = {"bool", "int", "number", "ints", "numbers", "string", "path", "choice", "choice_list",
         "object", "key_value", "cameras", "opacity"}


@pytest.mark.parametrize("name", list(options.KEYS))
def test_every_key_is_complete_and_its_default_is_one_of_its_values(name):
    spec = options.KEYS[name]
    assert spec["type"] in TYPES and spec.get("doc"), name
    assert spec.get("insitu") or "generate" in spec or "filter" in spec, name
    assert "default" in spec, name
    if spec["default"] is None:
        assert spec.get("nullable"), name
    elif spec["type"] not in ("key_value", "cameras", "opacity"):
        assert options.check(name, spec["default"]) == spec["default"], name
    if "choices" in spec:
        assert len(set(spec["choices"])) == len(spec["choices"]), name
    if "min" in spec and "max" in spec:
        assert spec["min"] <= spec["max"], name
    options.wanted(name)


def test_keys_take_the_limits_and_encodings_from_the_table():
    assert (options.KEYS["bins"]["min"], options.KEYS["bins"]["max"]) == (
        TABLE["limits"]["bins"]["min"], TABLE["limits"]["bins"]["max"])
    assert options.KEYS["size"]["max"] == TABLE["limits"]["image_side"]["max"]
    assert options.KEYS["encoding"]["choices"] == TABLE["encodings"]["names"]
    assert options.KEYS["encoding"]["default"] == TABLE["encodings"]["default"]


@pytest.mark.parametrize("name,value,message", [
    ("bins", 0, "cfg: 'bins' must be an integer in 1..256, got 0"),
    ("bins", 16.0, "cfg: 'bins' must be an integer in 1..256, got 16.0"),
    ("bins", True, "cfg: 'bins' must be an integer in 1..256, got True"),
    ("size", [64], "cfg: 'size' must be [W, H], each an integer in 1..16384 (pixels), got [64]"),
    ("mode", "python", "cfg: 'mode' must be 'catalyst' or 'native', got 'python'"),
    ("zoom", 0, "cfg: 'zoom' must be a number > 0, got 0"),
    ("azimuth", float("nan"), "cfg: 'azimuth' must be a finite number (degrees), got nan"),
    ("range", [1, 1], "cfg: 'range' must be [s0, s1] of finite numbers with s0 < s1 (or null: "
                      "the global finite range of the array), got [1, 1]"),
    ("channels", "depth,x", "cfg: 'channels' must be a list of 'depth_moment', "
                            "'optical_depth', 'optical_depth_moments' (or depth, tau, moments), "
                            "got 'depth,x'"),
])
def test_one_wording_for_every_bad_value(name, value, message):
    with pytest.raises(RafError) as err:
        options.check(name, value, "cfg")
    assert str(err.value) == message


def test_values_in_their_one_form():
    assert options.check("channels", "depth, tau,depth") == ["depth_moment", "optical_depth"]
    assert options.check("channels", ["optical_depth"]) == ["optical_depth"]
    assert options.check("channels", "moments,tau") == ["optical_depth_moments", "optical_depth"]
    assert options.check("component", "magnitude") == "magnitude"
    assert options.check("size", (3, 4)) == [3, 4]
    assert options.check("range", None) is None
    assert options.check("bins", None) == 16
    with pytest.raises(RafError, match=r"^--bins must be an integer in 1..256, got 0$"):
        options.check("bins", 0, label="--bins")


def _generator():
    import importlib.util
    spec = importlib.util.spec_from_file_location("raf_generate", PYTHON_DIR / "raf_generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generator_options_are_the_table_keys():
    gen = _generator()
    listed = [k for _, keys in gen.OPTION_GROUPS for k in keys]
    assert sorted(listed) == sorted(options.GENERATE_KEYS)
    assert options.KEYS["dtype"]["choices"] == sorted(gen.RAW_TYPES)
    a = gen.parse_args(["in.vti", "-o", "out.raf"])
    assert sorted(vars(a)) == sorted(set(options.GENERATE_KEYS) | {"input"}), (
        "an option of raf_generate.py that is not a key of Python/raf/options.json")
    for key in options.GENERATE_KEYS:
        spec = dict(options.KEYS[key], **options.KEYS[key]["generate"])
        if key != "output":
            assert getattr(a, key) == spec["default"], key
    a = gen.parse_args(["in.vti", "-o", "o", "--size", "3", "4", "--channels", "tau",
                        "--range", "-1", "2", "--parallel"])
    assert (a.size, a.channels, a.range, a.parallel) == ([3, 4], "tau", [-1.0, 2.0], True)


def test_catalyst_config_reads_the_table(tmp_path):
    import sys
    sys.path.insert(0, str(PYTHON_DIR / "catalyst"))
    try:
        import raf_catalyst_support as support
    finally:
        sys.path.pop(0)
    c = support.Config({"output": str(tmp_path / "x.raf")}, "cfg")
    for key in options.INSITU_KEYS:
        if key not in ("output", "channels"):
            assert getattr(c, key) == options.default(key), key
    c = support.Config({"output": str(tmp_path / "x.raf"), "channels": "tau,depth"}, "cfg")
    assert c.channel_list == ("optical_depth", "depth_moment")
    for key in options.INSITU_KEYS:
        spec = options.KEYS[key]
        bad = "not-a-choice" if spec["type"] in ("choice", "choice_list") else {"x": 1}
        if spec["type"] in ("object", "cameras", "opacity"):
            continue
        with pytest.raises(RafError) as err:
            support.Config({"output": str(tmp_path / "x.raf"), key: bad}, "cfg")
        assert str(err.value).startswith("cfg: '%s' must be %s, got" % (key, options.wanted(key)))


def _xml_properties(name="RayAttenuation.xml"):
    import xml.etree.ElementTree as ET
    root = ET.parse(ROOT / "Plugin" / name).getroot()
    return {p.get("name"): p for p in root.iter() if p.get("name") and p.tag.endswith("Property")}


def _numbers(text):
    return [float(x) for x in text.split()]


@pytest.mark.parametrize("name", [n for n, s in options.KEYS.items() if "filter" in s])
def test_paraview_property_has_the_default_and_domain_of_its_key(name):
    """The server-manager XML cannot read the table: every property that sets a key has the
    key's default and domain (range, or enumeration entries in the order of the choices),
    unless the table says what differs and why."""
    spec = options.KEYS[name]
    flt = spec["filter"]
    if "per_choice" in flt:  # one boolean property per allowed value, off by default
        assert sorted(flt["per_choice"]) == sorted(spec["choices"]), name
        for prop_name in flt["per_choice"].values():
            prop = _xml_properties()[prop_name]
            assert prop.find("BooleanDomain") is not None and prop.get("default_values") == "0"
        return
    for xml in flt.get("files", ["RayAttenuation.xml"]):
        _check_property(name, spec, flt, _xml_properties(xml)[flt["property"]])


def _check_property(name, spec, flt, prop):
    default = flt.get("default", spec["default"])
    values = prop.get("default_values")
    if spec["type"] == "bool":
        assert prop.find("BooleanDomain") is not None, name
        assert int(values) == int(default), name
    elif spec["type"] == "choice":
        entries = [(int(e.get("value")), e.get("text").lower())
                   for e in prop.find("EnumerationDomain").iter("Entry")]
        labels = flt.get("labels", spec["choices"])
        assert entries == [(i, c.lower()) for i, c in enumerate(labels)], name
        assert int(values) == spec["choices"].index(default), name
    else:
        want = default if isinstance(default, list) else [default]
        assert _numbers(values) == [float(v) for v in want], name
        if "domain" in flt:  # a domain of its own (the array's components)
            assert prop.find(flt["domain"]) is not None, name
            return
        domain = prop.find("IntRangeDomain")
        if domain is None:
            domain = prop.find("DoubleRangeDomain")
        lo = flt.get("min", spec.get("min"))
        if lo is None:
            assert domain is None or domain.get("min") is None, name
        else:
            assert domain is not None and domain.get("min"), name
            assert set(_numbers(domain.get("min"))) == {float(lo)}, name
        if domain is not None and domain.get("max"):
            assert set(_numbers(domain.get("max"))) == {float(spec["max"])}, name


@pytest.mark.parametrize("path,what", [("docs/options.md", "markdown"),
                                       ("Web/src/options.ts", "typescript")])
def test_generated_files_are_current(path, what):
    rendered = options.render_markdown() if what == "markdown" else options.render_typescript()
    assert (ROOT / path).read_text() == rendered, (
        "%s is not current: run (in Python/) /usr/bin/python3 -m raf.options %s > ../%s"
        % (path, what, path))


def test_insitu_doc_lists_every_key_with_the_tables_default():
    """docs/insitu.md keeps its own table of the configuration (with more to say about each
    key than the options table): the same keys, and the same defaults where it writes them as
    JSON."""
    text = (ROOT / "docs" / "insitu.md").read_text()
    rows = [line for line in text.splitlines() if line.startswith("| `")]
    listed = []
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        names = re.findall(r"`(\w+)`", cells[0])
        if not all(n in options.KEYS for n in names):
            continue
        listed += names
        literals = re.findall(r"`([^`]+)`", cells[1])
        if len(literals) == 1 and len(names) > 1:
            literals = [s.strip() for s in literals[0].split(",")]
        for name, literal in zip(names, literals):
            try:
                value = json.loads(literal)
            except ValueError:
                continue
            assert value == options.KEYS[name]["default"], (name, literal)
    assert sorted(listed) == sorted(options.INSITU_KEYS)


def _header_defaults():
    """The filter's member initialisers (``int NumberOfBins = 16;``), which C++ users of the
    class get without the XML, and its clamps (``vtkSetClampMacro(DepthLayers, int, 1, 64)``)."""
    text = (ROOT / "Filters" / "vtkRayAttenuationFunction.h").read_text()
    inits = {}
    for _, name, value in re.findall(r"\b(int|double|bool)\s+(\w+)\s*=\s*([^;]+);", text):
        value = value.strip()
        if value in ("true", "false"):
            inits[name] = value == "true"
        elif re.fullmatch(r"[\d.e+\-* ]+", value):
            result = 1.0
            for factor in value.split("*"):
                result *= float(factor)
            inits[name] = result
        else:
            inits[name] = value  # an enumerator: RAF, DEFAULT_VIEW, ...
    clamps = {n: (float(lo), float(hi)) for n, lo, hi in re.findall(
        r"vtkSetClampMacro\((\w+),\s*int,\s*([\d.]+),\s*([\d.]+)\)", text)}
    return inits, clamps


@pytest.mark.parametrize("name", [n for n, s in options.KEYS.items()
                                  if "property" in s.get("filter", {})])
def test_filter_class_defaults_and_clamps_are_the_keys(name):
    inits, clamps = _header_defaults()
    spec = options.KEYS[name]
    prop = spec["filter"]["property"]
    default = spec["filter"].get("default", spec["default"])
    if prop in inits and not isinstance(inits[prop], str):
        if spec["type"] == "choice":
            default = spec["choices"].index(default)
        assert inits[prop] == default, (name, prop, inits[prop])
    if prop in clamps:
        assert clamps[prop] == (spec["min"], spec["max"]), (name, prop)


def test_filter_output_limit_is_the_tables():
    inits, _ = _header_defaults()
    assert inits["MaximumOutputBytes"] == options.MAX_OUTPUT_BYTES


def test_filter_settings_defaults_are_the_keys():
    """raf.pvsupport.FilterSettings (the generator's and the Catalyst script's settings of one
    filter run) restates the filter defaults as dataclass fields: each field named as a key
    has the key's default (a tuple for a list)."""
    import dataclasses
    from raf import pvsupport
    fields = {f.name: f.default for f in dataclasses.fields(pvsupport.FilterSettings)}
    compared = 0
    for name, value in fields.items():
        if name in options.KEYS and value is not dataclasses.MISSING:
            want = options.KEYS[name].get("filter", {}).get("default", options.default(name))
            got = list(value) if isinstance(value, tuple) else value
            assert got == want, (name, value, want)
            compared += 1
    assert compared >= 15
