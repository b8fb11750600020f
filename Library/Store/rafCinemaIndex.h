/**
 * data.csv, the store as a Cinema spec D database (docs/format.md, "data.csv"), so that Cinema
 * tools can browse a store. It is derived from raf.json (the authority) and rewritten after it
 * on every write; RAF readers never read it.
 */
#ifndef rafCinemaIndex_h
#define rafCinemaIndex_h

#include "rafJson.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace raf
{
/// (phi, theta) in degrees of each meta.json camera (nullopt where one is missing or invalid),
/// relative to the first valid one: theta the elevation of the focal-point-to-camera direction
/// above the plane perpendicular to the first camera's up axis (its view-up made perpendicular
/// to its direction), phi the right-handed angle about that axis from the first direction, in
/// [0, 360). The same arithmetic, in the same order, as Python's raf.writer.cinema.
std::vector<std::optional<std::pair<double, double>>> viewAngles(const std::vector<Json>& cameras);

/// The text of data.csv for the raf.json `records` of the store at `storePath`: a header row
/// "time,time_step,view,phi,theta,FILE,FILE_meta", then one row per entry sorted by
/// (time_step, view): the time as Python's repr, the view angles of the entries' cameras (four
/// decimals; empty without a camera), the entry's ground_truth.png, else its preview.png,
/// relative to the store (empty when it has neither) and its meta.json. Byte for byte what the
/// Python writer produces.
std::string cinemaCsv(const Json& records, const std::string& storePath);
}

#endif
