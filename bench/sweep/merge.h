// Merging the results folders of one sweep's shards into one.
#pragma once

#include <string>
#include <vector>

namespace modalbench::sweep {

/// Copies every finished job of the shards `inputs` (results folders of one
/// sweep, each with its manifest.json) into `out`, then writes the merged
/// manifest.json and summaries. Throws InputError when an input has no
/// manifest, belongs to another sweep, or `out` holds results already.
void merge(const std::vector<std::string>& inputs, const std::string& out);

}  // namespace modalbench::sweep
