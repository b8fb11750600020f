"""The hostile-store corpus through the ParaView reader (vtkRAFStoreReader, the plugin's
RAFStoreReader proxy), in one pvpython process:

    pvpython Testing/IO/hostile_paraview.py CORPUS RESULTS.json

For every case of CORPUS/manifest.json the reader opens the case as a user would (its FileName)
and updates; RESULTS.json records, per case, "accept" (an image with the entry's arrays and no
error) or "refuse" with the reader's error messages (their last line, the reader's own words).
test_hostile.py compares them with the case's expectation. A crash or hang of this process is
itself a failure of that test.
"""

import json
import sys

from paraview import simple

sys.path.insert(0, __file__.rsplit("/", 3)[0] + "/Python")
from raf import pvsupport  # noqa: E402

simple.LoadPlugin(pvsupport.plugin_path(), ns=globals())
corpus, results_path = sys.argv[1], sys.argv[2]
results = {}
for case in json.load(open(corpus + "/manifest.json")):
    reader = RAFStoreReader(  # noqa: F821 - defined by LoadPlugin
        FileName=corpus + "/" + case["path"], ReadGroundTruth=1)
    errors = pvsupport.VtkErrors(reader)
    messages = []
    try:
        reader.UpdatePipeline()
        image = reader.GetClientSideObject().GetOutputDataObject(0)
        errors.check("RAFStoreReader")
        if image is None or image.GetPointData().GetArray("attenuation") is None:
            messages.append("no attenuation image (and no error)")
    except Exception as exc:  # noqa: BLE001 - the reader's errors, collected as they come
        messages.append(str(exc))
    finally:
        errors.close()
    results[case["name"]] = {"decision": "refuse" if messages else "accept",
                             "messages": messages}
    simple.Delete(reader)
json.dump(results, open(results_path, "w"), indent=1)
print("hostile_paraview: %d cases" % len(results))
