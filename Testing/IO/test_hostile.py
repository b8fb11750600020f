"""One reader contract for the three readers (docs/format.md, "Reading hostile stores").

The corpus of Testing/data/hostile/make_hostile.py (oversized claims, deep or non-strict JSON,
odd names, links out of and inside the store, FIFOs, /dev/zero, damaged payloads) goes through

- the Python reader, in process (``raf.open`` and every array decoded) and as the CLI
  (``python -m raf info --check``),
- the C++ reader (``rafStoreTool check``, Library/Store),
- the ParaView reader (vtkRAFStoreReader in pvpython, hostile_paraview.py),

and every reader must take the case's decision: accept (every array decodes) or refuse with one
line that names the file and holds the case's keyword (the message class), exit status 2 from
the CLIs, never a traceback, another exception type, a signal or a hang.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "Testing" / "data" / "hostile"))
sys.path.insert(0, str(ROOT / "Python"))

import make_hostile  # noqa: E402

import raf  # noqa: E402

TOOL = os.environ.get("RAF_STORE_TOOL")
PVPYTHON = os.environ.get("RAF_PVPYTHON")
TIMEOUT = 60


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    root = tmp_path_factory.mktemp("hostile") / "corpus"
    cases = make_hostile.make(root)
    return root, cases


def _ids(cases):
    return [c["name"] for c in cases]


def _check_refusal(case, message, reader):
    assert message.count("\n") == 0, "%s: %s: not one line: %r" % (reader, case["name"], message)
    assert "Traceback" not in message
    assert case["keyword"] in message, "%s: %s: %r lacks %r" % (reader, case["name"], message,
                                                                case["keyword"])
    assert case["names"] in message, "%s: %s: %r does not name %r" % (reader, case["name"],
                                                                      message, case["names"])


def _python_in_process(path):
    store = raf.open(path)
    for e in (store.entries if isinstance(store, raf.Store) else [store]):
        for name in ("attenuation", "transmittance", "depth_moment", "optical_depth"):
            getattr(e, name)
        if e.ground_truth is not None:
            e.ground_truth.rgb, e.ground_truth.transmittance  # noqa: B018


def _run(cmd):
    p = subprocess.run(cmd, capture_output=True, timeout=TIMEOUT,
                       env=dict(os.environ, PYTHONPATH=str(ROOT / "Python")))
    assert p.returncode in (0, 2), "%s ended with status %d (a signal?): %s" % (
        cmd, p.returncode, p.stderr[-500:])
    return p.returncode, p.stderr.decode("utf-8", "replace").rstrip("\n")


def test_corpus_decisions_python_and_cxx(corpus):
    root, cases = corpus
    counts = {"cases": 0, "refusals": 0}
    for case in cases:
        path = str(root / case["path"])
        try:
            _python_in_process(path)
            decision, message = "accept", ""
        except raf.RafError as exc:
            decision, message = "refuse", str(exc)
        assert decision == case["decision"], "python: %s: %s %s" % (case["name"], decision,
                                                                      message)
        if decision == "refuse":
            _check_refusal(case, message, "python")
        status, err = _run([sys.executable, "-m", "raf", "info", "--check", path])
        assert status == (0 if case["decision"] == "accept" else 2), (case["name"], err)
        if status:
            _check_refusal(case, err, "python -m raf")
        if TOOL:
            status, err = _run([TOOL, "check", path])
            assert status == (0 if case["decision"] == "accept" else 2), (case["name"], err)
            if status:
                _check_refusal(case, err, "C++")
        counts["cases"] += 1
        counts["refusals"] += case["decision"] == "refuse"
    assert counts["cases"] >= 40 and counts["refusals"] >= 35, counts
    if not TOOL:
        pytest.skip("RAF_STORE_TOOL is not set: the C++ reader was not run (CTest sets it)")


def test_corpus_decisions_paraview(corpus, tmp_path):
    if not PVPYTHON or not os.environ.get("RAF_PLUGIN"):
        pytest.skip("RAF_PVPYTHON / RAF_PLUGIN not set: the ParaView reader was not run")
    root, cases = corpus
    out = tmp_path / "paraview.json"
    p = subprocess.run([PVPYTHON, str(HERE / "hostile_paraview.py"), str(root), str(out)],
                       capture_output=True, timeout=600, env=dict(os.environ))
    assert p.returncode == 0, "pvpython ended with status %d: %s" % (
        p.returncode, p.stderr.decode("utf-8", "replace")[-2000:])
    results = json.loads(out.read_text())
    for case in cases:
        got = results[case["name"]]
        assert got["decision"] == case["decision"], (case["name"], got)
        for message in got["messages"]:
            _check_refusal(case, message, "ParaView")
