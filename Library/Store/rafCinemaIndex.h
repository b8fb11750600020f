/**
 * data.csv, the store as a Cinema spec D database (docs/format.md, "data.csv"), so that Cinema
 * tools can browse a store. It is derived from raf.json (the authority) and rewritten after it
 * on every write; RAF readers never read it.
 */
#ifndef rafCinemaIndex_h
#define rafCinemaIndex_h

#include "rafJson.h"

#include <string>

namespace raf
{
/// The text of data.csv for the raf.json `records` of the store at `storePath`: a header row
/// "time,time_step,view,FILE,FILE_meta", then one row per entry sorted by (time_step, view):
/// the time as Python's repr, the entry's ground_truth.png relative to the store (empty when the
/// file does not exist) and its meta.json. Byte for byte what the Python writer produces.
std::string cinemaCsv(const Json& records, const std::string& storePath);
}

#endif
