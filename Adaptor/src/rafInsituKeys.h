// The keys of the in-situ configuration as the project's options table states them
// (Python/raf/options.json, embedded at build time): type, range, allowed values, default, and
// the one wording of an error about a value, word for word that of Python's raf.options.check.
#ifndef rafInsituKeys_h
#define rafInsituKeys_h

#include "rafInsituInternal.h"

#include <string>
#include <vector>

namespace raf
{
namespace insitu
{
/// The table's in-situ keys ("insitu": true), in the table's order.
const std::vector<std::string>& configKeys();

/// What a value of `key` must be, in words (the table's types rendered as raf.options.wanted).
std::string wanted(const std::string& key);

/// `value` of `key` checked against the table and in its one form (a channel list with its
/// aliases resolved); null gives the default, or stays null where the key allows it. Throws
/// Error(RAF_INSITU_ERROR_CONFIG): "WHERE: 'KEY' must be WANTED, got VALUE".
Json checkKey(const std::string& key, const Json& value, const std::string& where);
}
}

#endif
