// A distributed RAF result as the field data of its image (rafOutputFields.h): the one
// description the VTK filter attaches to its output and the in-situ adaptor's native path
// turns into a store entry, so that both describe a result alike.
#ifndef rafResultFields_h
#define rafResultFields_h

#include "rafDistributedRaf.h"
#include "rafOutputFields.h"

namespace raf
{
/// The fields of `res`, computed for `request`; `totalSeconds` is the caller's whole time for
/// it (the filter's RequestData, the adaptor's computation).
OutputFields describeResult(const RafResult& res, const RafRequest& request, double totalSeconds);
}

#endif
