// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy's measurement: rounds of one pass per variant, alternating, and their medians.
#pragma once

#include <string>

#include "plain_batch.hpp"

namespace mocap::bench::zero_copy {

/// The command line's choices for the measuring process.
struct Options {
  Load load;
  int repeat = 3;
  double timeout_s = 10.0;
  double drain_s = 2.0;
  std::string log_dir;
};

/// Runs o.repeat rounds of both variants (a reader process each), prints every pass, the medians and one
/// JSON line per variant; returns the exit code. Makes o.log_dir when it is empty.
int run_rounds(Options& o);

}  // namespace mocap::bench::zero_copy
