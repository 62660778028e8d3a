// SPDX-License-Identifier: MIT
// The DDS-Security files of a configuration (the `security:` section), checked with OpenSSL the way
// Fast DDS's builtin plugins will read them, so that a wrong file is a FILE:LINE: KEY error when the
// configuration is loaded instead of a Fast DDS log line when the participant is made.
#pragma once

#include <string>
#include <vector>

#include "mocap/dds/qos_spec.hpp"

namespace mocap::server {

/// A key of the `security:` section and the SecuritySpec field it sets.
struct SecurityFile {
  const char* key;
  std::string dds::SecuritySpec::*field;
};

/// Every key of the `security:` section, in the order they are checked and printed.
inline constexpr SecurityFile kSecurityFiles[] = {
    {"identity_ca", &dds::SecuritySpec::identity_ca}, {"certificate", &dds::SecuritySpec::certificate},
    {"private_key", &dds::SecuritySpec::private_key}, {"permissions_ca", &dds::SecuritySpec::permissions_ca},
    {"governance", &dds::SecuritySpec::governance},   {"permissions", &dds::SecuritySpec::permissions}};

/// What is wrong with the file of `key`.
struct SecurityFileProblem {
  std::string key;
  std::string message;
};

/// Every problem of the files `spec` names, at most one per file: each must be a readable regular file of
/// at most 1 MiB; identity_ca and permissions_ca a PEM certificate; the certificate a PEM certificate
/// that chains to identity_ca and is valid now; the private key an unencrypted PEM key of that
/// certificate; the governance and the permissions S/MIME documents signed by permissions_ca. Whether the
/// permissions grant this certificate's subject is left to Fast DDS (it compares distinguished names).
[[nodiscard]] std::vector<SecurityFileProblem> check_security_files(const dds::SecuritySpec& spec);

}  // namespace mocap::server
