// SPDX-License-Identifier: MIT
// --partition, which mocapd and every DDS client take alike (README, "Conventions"). Header only: the server
// core does not link CLI11, its two users do.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "mocap/text/names.hpp"

namespace mocap::server {

/// Adds --partition (overrides dds.partition) to `app`, checked as the configuration checks dds.partition.
inline void add_partition_option(CLI::App& app, std::optional<std::string>& partition) {
  app.add_option("--partition", partition,
                 "override dds.partition: the DDS partition of every reader and writer (a studio, an actor)")
      ->check(CLI::Validator(
          [](const std::string& name) { return text::partition_problem(name).value_or(std::string{}); },
          "NAME"));
}

}  // namespace mocap::server
