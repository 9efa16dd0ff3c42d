// modalbench merge: the results folders of a sweep's shards merged into one.
#include <fmt/format.h>

#include "bench/cli/commands.h"
#include "bench/sweep/merge.h"

namespace modalbench::cli {

int run_merge(const MergeOptions& o) {
  sweep::merge(o.inputs, o.out);
  fmt::print(stderr, "merge: {} folders into {}\n", o.inputs.size(), o.out);
  return 0;
}

}  // namespace modalbench::cli
