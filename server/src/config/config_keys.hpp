// SPDX-License-Identifier: MIT
// The scalar keys of mocapd's configuration, one row each: its dotted name, the member it fills, its
// range, whether a SIGHUP applies it, and its line of documentation. The loader reads these keys from
// the rows, describe_config prints them from the rows, take_reloadable copies the reloadable ones, and a
// test holds config/README.md's key tables to the rows. Defaults stay the member initialisers of
// config.hpp: a row reads its default from a default-constructed struct.
#pragma once

#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "config/yaml_reader.hpp"
#include "mocap/filters/param_field.hpp"
#include "mocap/server/config.hpp"

namespace mocap::server {

/// Whether a SIGHUP applies a changed value to the running daemon (otherwise it needs a restart).
enum class Reload { kNo, kYes };

template <class S>
struct RealKey {
  double S::*member;
  Range range;
  /// Printed and documented for 0, which then means no limit (e.g. "infinite"); empty: 0 is a number.
  std::string_view zero_text = {};
};

template <class S>
struct IntegerKey {
  int S::*member;
  IntRange range;
};

template <class S>
struct FlagKey {
  bool S::*member;
};

/// Text that names something on the wire (YamlReader::name).
template <class S>
struct NameKey {
  std::string S::*member;
};

/// Text that is one of a fixed list of words.
template <class S>
struct WordKey {
  std::string S::*member;
  std::span<const Choice<std::string_view>> words;
};

template <class S>
struct ConfigKey {
  std::string_view name;  ///< the dotted path from the document's root, e.g. server.stale_after_s
  std::variant<RealKey<S>, IntegerKey<S>, FlagKey<S>, NameKey<S>, WordKey<S>> value;
  Reload reload;
  std::string_view doc;  ///< the meaning, as config/README.md's key table gives it
  /// The default as the documentation gives it when it is not the member's initial value (one that the
  /// loader derives from other keys); empty: the member's initial value.
  std::string_view default_doc = {};

  /// The key inside its mapping: stale_after_s of server.stale_after_s.
  [[nodiscard]] std::string_view leaf() const { return name.substr(name.rfind('.') + 1); }
};

/// server.* and the dds.* keys that are plain values; in the order they are read and printed.
std::span<const ConfigKey<ServerConfig>> server_keys();
std::span<const ConfigKey<IngestConfig>> ingest_keys();
/// The scalar keys of an actor's skeleton (the segments are a list).
std::span<const ConfigKey<SkeletonConfig>> skeleton_keys();
/// The scalar keys of an actor's calibration but file, whose default and path depend on the actor.
std::span<const ConfigKey<CalibrationConfig>> calibration_keys();

/// The row called `name` of `keys`; a name without a row is a bug and throws std::logic_error.
template <class S>
const ConfigKey<S>& config_key(std::span<const ConfigKey<S>> keys, std::string_view name) {
  for (const auto& key : keys) {
    if (key.name == name) return key;
  }
  throw std::logic_error("no configuration key " + std::string(name));
}

/// The keys of `keys` in the mapping `section` (e.g. "server"), as the mapping spells them, in order;
/// `before` and `after` are the section's other keys.
template <class S>
std::vector<std::string> section_keys(std::span<const ConfigKey<S>> keys, std::string_view section,
                                      std::initializer_list<const char*> before = {},
                                      std::initializer_list<const char*> after = {}) {
  std::vector<std::string> out(before.begin(), before.end());
  for (const auto& key : keys) {
    if (key.name.substr(0, key.name.rfind('.')) == section) out.emplace_back(key.leaf());
  }
  out.insert(out.end(), after.begin(), after.end());
  return out;
}

/// Reads `key` from `m` (the mapping of its section) into `out`; true when it set it.
template <class S>
bool read_key(const YamlMap& m, const ConfigKey<S>& key, S& out) {
  return std::visit(
      [&](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, RealKey<S>>) {
          return m.read(key.leaf(), out.*k.member, k.range);
        } else if constexpr (std::is_same_v<K, IntegerKey<S>>) {
          return m.read(key.leaf(), out.*k.member, k.range);
        } else if constexpr (std::is_same_v<K, FlagKey<S>>) {
          return m.read(key.leaf(), out.*k.member);
        } else if constexpr (std::is_same_v<K, NameKey<S>>) {
          return m.read_name(key.leaf(), out.*k.member);
        } else {
          std::string_view word = out.*k.member;
          if (!m.read(key.leaf(), word, k.words)) return false;
          out.*k.member = word;
          return true;
        }
      },
      key.value);
}

/// The value of `key` in `config`, as --check-config prints it.
template <class S>
std::string key_value_text(const ConfigKey<S>& key, const S& config) {
  return std::visit(
      [&](const auto& k) -> std::string {
        using K = std::decay_t<decltype(k)>;
        if constexpr (std::is_same_v<K, RealKey<S>>) {
          const double v = config.*k.member;
          return v == 0.0 && !k.zero_text.empty() ? std::string(k.zero_text) : filters::format_value(v);
        } else if constexpr (std::is_same_v<K, IntegerKey<S>>) {
          return std::to_string(config.*k.member);
        } else if constexpr (std::is_same_v<K, FlagKey<S>>) {
          return filters::format_value(config.*k.member);
        } else {
          return config.*k.member;
        }
      },
      key.value);
}

/// Copies every reloadable key of `keys` from `loaded` into `running`.
template <class S>
void copy_reloadable(std::span<const ConfigKey<S>> keys, S& running, const S& loaded) {
  for (const auto& key : keys) {
    if (key.reload != Reload::kYes) continue;
    std::visit([&](const auto& k) { running.*k.member = loaded.*k.member; }, key.value);
  }
}

/// A key's row as config/README.md writes it.
struct KeyDoc {
  std::string name;  ///< dotted, e.g. server.stale_after_s
  std::string default_text;
  std::string range_text;
  std::string reload_text;  ///< yes or no
  std::string doc;
};

/// Every row of every table, documented.
std::vector<KeyDoc> documented_keys();

}  // namespace mocap::server
