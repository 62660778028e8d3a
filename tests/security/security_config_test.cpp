// SPDX-License-Identifier: MIT
// The `security:` section: off by default, paths relative to the file, every wrong file a FILE:LINE: KEY
// error when the configuration is loaded (mocapd --check-config and every client), and the participant
// properties Fast DDS's plugins read.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <map>

#include "child_process.hpp"
#include "config_errors.hpp"
#include "mocap/dds/qos.hpp"
#include "mocap/server/config.hpp"
#include "scratch_directory.hpp"
#include "security_test_support.hpp"

namespace mocap::test {
namespace {

/// Three lines, so the security section starts at line 4 and its keys follow at 5..10 in the order of
/// server::kSecurityFiles.
const std::string kSkeleton = "skeleton:\n  segments:\n    - { name: s, sensor: imu-01 }\n";
constexpr int kSecurityLine = 4;

int line_of(const std::string& key) {
  int line = kSecurityLine + 1;
  for (const auto& file : server::kSecurityFiles) {
    if (key == file.key) return line;
    ++line;
  }
  return 0;
}

class SecurityConfig : public ScratchDirectoryTest {
 protected:
  /// A configuration of the viewer identity in dir_, with the files of `replaced` keys replaced.
  std::string config_with(const std::map<std::string, std::string>& replaced = {}) {
    const auto path = dir_ / "viewer.yaml";
    std::ofstream(path) << kSkeleton << security_section(dir_, pki(), "viewer", replaced);
    return path.string();
  }
  /// Expects loading with `key`'s file replaced (and `also` replaced) to fail with exactly one error, for
  /// `key`, at its line, containing `part`.
  void expect_only_error(const std::string& key, const std::string& replacement, const std::string& part,
                         std::map<std::string, std::string> also = {}) {
    also[key] = replacement;
    const std::string path = config_with(also);
    const auto errors = errors_of([&] { server::load_config(path); });
    EXPECT_TRUE(has_error(errors, path, line_of(key), "security." + key, part))
        << key << " = " << replacement;
    EXPECT_EQ(errors.size(), 1U) << key << " = " << replacement;
  }
};

TEST_F(SecurityConfig, OffByDefault) {
  const auto config = server::load_config_text(kSkeleton, "plain.yaml");
  EXPECT_FALSE(config.transport.security.enabled);
  const auto lines = server::describe_config(config);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "security = off"), lines.end());
  const auto qos = dds::participant_qos(config.transport, "plain");
  for (const auto& p : qos.properties().properties())
    EXPECT_FALSE(p.name().starts_with("dds.sec.")) << p.name();
}

// Relative to the configuration's folder, not to the working directory; printed absolute.
TEST_F(SecurityConfig, PathsAreRelativeToTheFileAndPrinted) {
  std::filesystem::create_directories(dir_ / "deeper");
  const auto path = dir_ / "deeper" / "viewer.yaml";
  std::ofstream(path) << kSkeleton << security_section(dir_ / "deeper", pki(), "viewer");
  const auto config = server::load_config(path);
  const auto& security = config.transport.security;
  ASSERT_TRUE(security.enabled);
  const auto lines = server::describe_config(config);
  for (const auto& file : server::kSecurityFiles) {
    const auto expected = std::filesystem::canonical(pki_file(pki(), "viewer", file.key)).string();
    EXPECT_EQ(security.*file.field, expected) << file.key;
    EXPECT_NE(std::find(lines.begin(), lines.end(), std::string("security.") + file.key + " = " + expected),
              lines.end())
        << file.key;
  }
}

// What Fast DDS's builtin plugins read: PKI-DH, Access-Permissions, AES-GCM-GMAC, the files as file:// URIs.
TEST_F(SecurityConfig, ParticipantPropertiesNameThePluginsAndFiles) {
  const auto config = server::load_config(config_with());
  std::map<std::string, std::string> properties;
  const auto qos = dds::participant_qos(config.transport, "viewer");
  for (const auto& p : qos.properties().properties()) properties[p.name()] = p.value();
  const auto& s = config.transport.security;
  const std::map<std::string, std::string> expected = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + s.identity_ca},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + s.certificate},
      {"dds.sec.auth.builtin.PKI-DH.private_key", "file://" + s.private_key},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + s.permissions_ca},
      {"dds.sec.access.builtin.Access-Permissions.governance", "file://" + s.governance},
      {"dds.sec.access.builtin.Access-Permissions.permissions", "file://" + s.permissions},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
  for (const auto& [name, value] : expected) EXPECT_EQ(properties[name], value) << name;
  EXPECT_TRUE(s.identity_ca.starts_with("/"));
}

TEST_F(SecurityConfig, EachMissingFileIsAnErrorAtItsLine) {
  for (const auto& file : server::kSecurityFiles) {
    expect_only_error(file.key, "nowhere/" + std::string(file.key) + ".pem", "No such file or directory");
  }
}

TEST_F(SecurityConfig, KeysAreAllOrNone) {
  const auto path = dir_ / "partial.yaml";
  std::ofstream(path) << kSkeleton
                      << "security:\n  identity_ca: a.pem\n  password: secret\n  governance: \"\"\n";
  const auto errors = errors_of([&] { server::load_config(path); });
  EXPECT_TRUE(has_error(errors, path.string(), kSecurityLine + 2, "security.password", "unknown key"));
  EXPECT_TRUE(
      has_error(errors, path.string(), kSecurityLine + 3, "security.governance", "expected the path"));
  for (const char* key : {"certificate", "private_key", "permissions_ca", "permissions"}) {
    EXPECT_TRUE(has_error(errors, path.string(), kSecurityLine + 1, std::string("security.") + key,
                          "missing: security needs all of identity_ca, certificate"));
  }
  // The files of an incomplete section are not looked at: a.pem does not exist and is not reported.
  EXPECT_EQ(errors.size(), 6U);
}

// Each file is read the way Fast DDS will: a wrong one is named with the reason, and only that one.
TEST_F(SecurityConfig, WrongFilesAreNamedWithTheReason) {
  const auto garbage = dir_ / "garbage.pem";
  std::ofstream(garbage)
      << "-----BEGIN CERTIFICATE-----\nbm90IGEgY2VydGlmaWNhdGU=\n-----END CERTIFICATE-----\n";
  const auto empty = dir_ / "empty.pem";
  std::ofstream{empty};
  const auto fifo = dir_ / "fifo.pem";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto other = pki("other");
  expect_only_error("certificate", dir_.string(), "is a directory");
  expect_only_error("certificate", garbage.string(), "not a PEM certificate");
  expect_only_error("certificate", fifo.string(), "empty file");  // opened without waiting for a writer
  expect_only_error("identity_ca", empty.string(), "empty file");
  expect_only_error("certificate", (other / "viewer" / "cert.pem").string(),
                    "does not chain to identity_ca " +
                        std::filesystem::canonical(pki() / "identity_ca.pem").string() +
                        " (unable to get local issuer certificate)",
                    {{"private_key", (other / "viewer" / "key.pem").string()}});
  expect_only_error("private_key", (pki() / "sensor" / "key.pem").string(), "not the key of the certificate");
  expect_only_error("private_key", (pki() / "viewer" / "key-encrypted.pem").string(), "an encrypted key");
  expect_only_error("private_key", (pki() / "viewer" / "cert.pem").string(), "not a PEM private key");
  expect_only_error("governance",
                    (std::filesystem::path(MOCAP_SECURITY_TEMPLATES) / "governance.xml").string(),
                    "not an S/MIME signed document");
  expect_only_error("permissions", (other / "viewer" / "permissions.p7s").string(),
                    "not signed by permissions_ca");
  expect_only_error("governance", (other / "governance.p7s").string(), "not signed by permissions_ca");
  // A broken permissions CA is its own error; the documents are then only checked to be S/MIME.
  expect_only_error("permissions_ca", garbage.string(), "not a PEM certificate");
}

// The same errors from mocapd --check-config (exit 2, nothing from Fast DDS) and from a client.
TEST_F(SecurityConfig, CheckConfigAndClientsReportFileLineKey) {
  const std::string good = config_with();
  ChildProcess ok({MOCAPD_EXE, "--config", good, "--check-config"}, dir_ / "ok.log");
  ASSERT_EQ(ok.wait(std::chrono::seconds(20)), 0) << ok.output();
  EXPECT_NE(ok.output().find("security.certificate = " +
                             std::filesystem::canonical(pki() / "viewer" / "cert.pem").string()),
            std::string::npos)
      << ok.output();

  const std::string bad = config_with({{"private_key", "missing-key.pem"}});
  const std::string line = bad + ":" + std::to_string(line_of("private_key")) +
                           ": security.private_key: " + (dir_ / "missing-key.pem").string() +
                           ": cannot open file: No such file or directory";
  for (const auto& argv : std::vector<std::vector<std::string>>{
           {MOCAPD_EXE, "--config", bad, "--check-config"},
           {MOCAP_ECHO_EXE, "--config", bad, "--topic", "status", "--count", "1", "--timeout", "1"}}) {
    ChildProcess check(argv, dir_ / "bad.log");
    EXPECT_EQ(check.wait(std::chrono::seconds(20)), 2) << argv[0] << "\n" << check.output();
    EXPECT_NE(check.output().find(line), std::string::npos) << argv[0] << "\n" << check.output();
    EXPECT_EQ(check.output().find("SECURITY"), std::string::npos) << argv[0] << "\n" << check.output();
  }
}

}  // namespace
}  // namespace mocap::test
