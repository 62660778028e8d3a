// SPDX-License-Identifier: MIT
// The limits a YAML document must keep before yaml-cpp builds its tree: one document, bounded depth and
// size with aliases counted as what they stand for, and no structure that contains itself.
#pragma once

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mocap::server {

/// Nodes of one document, an alias counting as every node it stands for (so "billion laughs" stops here).
inline constexpr std::size_t kYamlMaxNodes = 100'000;
/// Nested lists and mappings.
inline constexpr int kYamlMaxDepth = 64;

/// Thrown by DocumentLimits to stop the parser at the first limit crossed.
struct LimitExceeded : std::runtime_error {
  LimitExceeded(const YAML::Mark& mark, const std::string& message)
      : std::runtime_error(message), line(mark.line + 1) {}
  int line;
};

/// Watches the parser's events before yaml-cpp builds the tree, which it would do however deep or
/// self-referring the document: one document, bounded depth, a bounded number of nodes with every alias
/// counted as the nodes it stands for (the tree shares them, but whoever walks it does not), and no alias
/// inside the node it names (a structure that contains itself never ends for a walker).
class DocumentLimits final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) throw LimitExceeded(mark, "a second YAML document: the file must hold one");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it != anchors_.end() && !it->second) {
      throw LimitExceeded(mark, "an alias inside the node it names: a structure that contains itself");
    }
    count(mark, it != anchors_.end() ? *it->second : 1);
  }
  void OnScalar(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                const std::string& /*value*/) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value /*style*/) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    std::size_t first_node;
  };

  void count(const YAML::Mark& mark, std::size_t nodes) {
    nodes_ += nodes;
    if (nodes_ > kYamlMaxNodes) {
      throw LimitExceeded(mark, "more than " + std::to_string(kYamlMaxNodes) +
                                    " nodes, counting each alias as the nodes it stands for");
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    count(mark, 1);
    if (anchor != YAML::NullAnchor) anchors_[anchor] = 1;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (open_.size() >= static_cast<std::size_t>(kYamlMaxDepth)) {
      throw LimitExceeded(
          mark, "lists and mappings nested deeper than " + std::to_string(kYamlMaxDepth) + " levels");
    }
    count(mark, 1);
    open_.push_back({anchor, nodes_ - 1});
    if (anchor != YAML::NullAnchor) anchors_[anchor] = std::nullopt;  // open: an alias now is recursion
  }
  void close() {
    const Open done = open_.back();
    open_.pop_back();
    if (done.anchor != YAML::NullAnchor) anchors_[done.anchor] = nodes_ - done.first_node;
  }

  int documents_ = 0;
  std::size_t nodes_ = 0;
  std::vector<Open> open_;
  std::map<YAML::anchor_t, std::optional<std::size_t>> anchors_;  ///< nodes each anchor stands for
};

}  // namespace mocap::server
