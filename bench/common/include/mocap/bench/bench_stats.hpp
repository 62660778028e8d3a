// SPDX-License-Identifier: MIT
// The statistics every lab instrument reports its rounds with.
#pragma once

#include <vector>

namespace mocap::bench {

/// The median of `values` (the mean of the middle two for an even count), 0 for none.
[[nodiscard]] double median(std::vector<double> values);

/// User and system CPU seconds this process has used so far (getrusage).
[[nodiscard]] double own_cpu_seconds();

}  // namespace mocap::bench
