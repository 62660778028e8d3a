// SPDX-License-Identifier: MIT
// The DDS-Security tests' common ground: the test PKI that scripts/make-pki.sh made at build time
// (MOCAP_TEST_PKI_DIR: main/ with the identities mocapd, sensor, viewer, operator, bench; other/, a
// second CA's viewer), per-identity configurations, and their domains.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "mocap/server/security_files.hpp"
#include "mocap_test_domains.hpp"

namespace mocap::test {

/// The domain of security test `index` (0..3).
inline int security_domain(int index) { return kSecurityDomains.at(index); }

/// A PKI made by scripts/make-pki.sh: "main" or "other" (another CA, same names).
inline std::filesystem::path pki(const std::string& which = "main") {
  return std::filesystem::path(MOCAP_TEST_PKI_DIR) / which;
}

/// The file of `key` (a key of the security: section) for `identity` of a PKI.
inline std::filesystem::path pki_file(const std::filesystem::path& root, const std::string& identity,
                                      const std::string& key) {
  if (key == "identity_ca") return root / "identity_ca.pem";
  if (key == "permissions_ca") return root / "permissions_ca.pem";
  if (key == "governance") return root / "governance.p7s";
  if (key == "certificate") return root / identity / "cert.pem";
  if (key == "private_key") return root / identity / "key.pem";
  return root / identity / "permissions.p7s";
}

/// The `security:` section for `identity` of the PKI at `root`, paths relative to `dir` (where the
/// configuration will be), with the files of `replaced` keys replaced by the paths given.
inline std::string security_section(const std::filesystem::path& dir, const std::filesystem::path& root,
                                    const std::string& identity,
                                    const std::map<std::string, std::string>& replaced = {}) {
  std::ostringstream out;
  out << "security:\n";
  for (const auto& file : server::kSecurityFiles) {
    const auto it = replaced.find(file.key);
    out << "  " << file.key << ": "
        << (it != replaced.end()
                ? it->second
                : std::filesystem::relative(pki_file(root, identity, file.key), dir).string())
        << "\n";
  }
  return out.str();
}

/// The text of a file.
inline std::string text_of(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `yaml` + the security section of `identity` (none for an empty identity) to dir/NAME.yaml.
inline std::string write_config(const std::filesystem::path& dir, const std::string& name,
                                const std::string& yaml, const std::string& identity,
                                const std::filesystem::path& root = pki()) {
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << yaml << (identity.empty() ? "" : security_section(dir, root, identity));
  return path.string();
}

}  // namespace mocap::test
