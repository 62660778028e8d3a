// SPDX-License-Identifier: MIT
// mocap-bench-zero-copy's reader (the process started with --role reader): takes either variant and counts
// what arrived of the measured window.
#pragma once

#include <string>

#include "plain_batch.hpp"

namespace mocap::bench::zero_copy {

/// Takes until every hub's last measured batch arrived or a stop signal (the writer's SIGTERM after its
/// drain); writes the counts to `result_file`.
int run_reader(const Load& load, Variant variant, const std::string& result_file);

}  // namespace mocap::bench::zero_copy
