"""The in-situ keys are checked twice, by C++ (Adaptor/src/rafInsituKeys.cxx, the adaptor's
config reader) and by Python (raf.options, the Catalyst script's): both loop over the same table,
and this test runs both over every in-situ key with a spread of good and bad values and asks
for the same verdict, the same value in its one form and the same message, word for word."""

import json
import math
import os
import subprocess

import pytest

from raf import options
from raf.errors import RafError

PROBE = os.environ.get("RAF_OPTIONS_PROBE")
pytestmark = pytest.mark.skipif(not PROBE, reason="RAF_OPTIONS_PROBE (the C++ probe) not set")

VALUES = [None, True, False, 0, 1, -1, 2, 16, 255, 256, 257, 4096, 4097, 16384, 16385,
          100000, 100001, 2.5, 0.0, 1e-9, -0.5, 1e300, "", "x", "magnitude", "native",
          "catalyst", "float32", "png16-log", "jpeg", "2-3 swap", "gather", "off", "on",
          "automatic", "depth", "depth, tau", "optical_depth,depth_moment", "depth,x", [],
          [1], [1, 2], [2, 1], [0, 0], [512, 512], [0, 16384], [16384, 16385], [1.5, 2],
          [0, 0, 0], [4096, 1, 2], [4097, 0, 0], ["depth"], ["tau", "tau", "depth_moment"],
          ["x"], [1, "a"], {}, {"levels": 3}, [True, False]]


def python_answer(key, value):
    try:
        return "ok " + json.dumps(options.check(key, value, "probe"), separators=(",", ":"))
    except RafError as exc:
        return "error " + str(exc)


def cxx(lines):
    p = subprocess.run([PROBE], input="".join(l + "\n" for l in lines), text=True,
                       stdout=subprocess.PIPE, check=True)
    return p.stdout.splitlines()


def test_same_keys():
    assert json.loads(cxx(["keys"])[0]) == list(options.INSITU_KEYS)


def test_same_wording_of_what_a_key_must_be():
    got = cxx(["wanted\t" + k for k in options.INSITU_KEYS])
    assert got == [options.wanted(k) for k in options.INSITU_KEYS]


def _cxx_repr(value):
    """The C++ reader shows a value as JSON; Python as its repr: compare the verdicts on the
    JSON text by rewriting Python's message with the C++ spelling of the value."""
    return json.dumps(value, separators=(",", ":"))


@pytest.mark.parametrize("key", options.INSITU_KEYS)
def test_same_verdicts(key):
    values = VALUES + [options.default(key)]
    got = cxx(["%s\t%s" % (key, json.dumps(v)) for v in values])
    for value, answer in zip(values, got):
        want = python_answer(key, value)
        if want.startswith("error"):
            want = want[: -len(repr(value))] + _cxx_repr(value)
            assert answer.startswith("error"), (key, value, answer)
            assert answer == want, (key, value)
        else:
            assert answer.startswith("ok"), (key, value, answer)
            a, b = json.loads(answer[3:]), json.loads(want[3:])
            assert a == b or (isinstance(a, float) and math.isclose(a, b)), (key, value)
