// Where the tool finds its data (models/, scenarios/): the working directory, then
// BALEKA_DATA_DIR, then the source tree it was built from, then the install prefix.
#pragma once

#include <string>

namespace baleka {

// The first existing of the candidate locations of `relative` (e.g. "models/baleka.xml");
// `relative` itself if none exists.
std::string find_data_file(const std::string& relative);

// The version string of this build, e.g. "0.1.0".
const char* version();
// The version and a hash of the binary this code runs from: what a cache of results keys on,
// so a rebuilt program never replays results an older one computed.
const std::string& build_id();

}  // namespace baleka
