// SPDX-License-Identifier: MIT
#include "mocap/server/security_files.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <map>
#include <memory>
#include <optional>
#include <string_view>

#include "config/yaml_reader.hpp"

namespace mocap::server {

namespace {

struct OpenSslFree {
  void operator()(BIO* p) const { BIO_free(p); }
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
};
template <class T>
using Owned = std::unique_ptr<T, OpenSslFree>;

/// Why OpenSSL's last call failed, in its words; its error queue is left empty for the next check.
std::string openssl_reason() {
  const unsigned long code = ERR_peek_last_error();
  const char* reason = ERR_reason_error_string(code);
  ERR_clear_error();
  return reason != nullptr ? reason : "no reason given";
}

/// A check of one file: its problem, once one is found, prefixed with the file's path.
class FileCheck {
 public:
  explicit FileCheck(std::string path) : path_(std::move(path)) {}

  /// The file's bytes; empty after a problem.
  std::string read() {
    if (path_.empty()) return fail("no file given");
    FileBytes file = read_bounded_file(path_);
    if (!file.error.empty()) return fail(file.error);
    if (file.text.size() > kYamlMaxBytes) return fail("too big: more than 1 MiB");
    if (file.text.empty()) return fail("empty file");
    return std::move(file.text);
  }

  /// Records `message` as the problem (the first one stays); returns an empty text.
  std::string fail(const std::string& message) {
    if (!problem_) problem_ = path_ + ": " + message;
    return {};
  }
  [[nodiscard]] bool ok() const { return !problem_; }
  [[nodiscard]] const std::optional<std::string>& problem() const { return problem_; }

 private:
  std::string path_;
  std::optional<std::string> problem_;
};

Owned<BIO> memory(const std::string& bytes) {
  return Owned<BIO>(BIO_new_mem_buf(bytes.data(), static_cast<int>(bytes.size())));
}

Owned<X509> read_certificate(FileCheck& check) {
  const std::string bytes = check.read();
  if (!check.ok()) return nullptr;
  Owned<X509> cert(PEM_read_bio_X509(memory(bytes).get(), nullptr, nullptr, nullptr));
  if (!cert) check.fail("not a PEM certificate (" + openssl_reason() + ")");
  return cert;
}

/// A passphrase callback that has none: an encrypted key fails to load instead of prompting.
int no_passphrase(char* /*buffer*/, int /*size*/, int /*rwflag*/, void* /*user*/) { return -1; }

Owned<EVP_PKEY> read_private_key(FileCheck& check) {
  const std::string bytes = check.read();
  if (!check.ok()) return nullptr;
  Owned<EVP_PKEY> key(PEM_read_bio_PrivateKey(memory(bytes).get(), nullptr, no_passphrase, nullptr));
  if (key) return key;
  const std::string reason = openssl_reason();
  check.fail(bytes.find("ENCRYPTED") != std::string::npos
                 ? "an encrypted key: Fast DDS is given no passphrase; store the key unencrypted, readable "
                   "by this user only (chmod 600)"
                 : "not a PEM private key (" + reason + ")");
  return nullptr;
}

/// Why `cert` does not chain to `ca` now (OpenSSL's verification: signature, validity period), or nullopt.
std::optional<std::string> chain_problem(X509* cert, X509* ca) {
  Owned<X509_STORE> store(X509_STORE_new());
  Owned<X509_STORE_CTX> context(X509_STORE_CTX_new());
  if (!store || !context || X509_STORE_add_cert(store.get(), ca) != 1 ||
      X509_STORE_CTX_init(context.get(), store.get(), cert, nullptr) != 1) {
    return "cannot be verified (" + openssl_reason() + ")";
  }
  if (X509_verify_cert(context.get()) == 1) return std::nullopt;
  const int error = X509_STORE_CTX_get_error(context.get());
  ERR_clear_error();
  return X509_verify_cert_error_string(error);
}

/// Reads an S/MIME document and checks that it is signed by `ca` or by a certificate `ca` issued for
/// S/MIME signing (a text/plain content), as OpenSSL's verification in Access-Permissions demands.
void check_signed_by(FileCheck& check, X509* ca) {
  const std::string bytes = check.read();
  if (!check.ok()) return;
  BIO* content = nullptr;
  Owned<PKCS7> document(SMIME_read_PKCS7(memory(bytes).get(), &content));
  const Owned<BIO> content_owner(content);
  if (!document) {
    check.fail("not an S/MIME signed document (" + openssl_reason() +
               "); sign the XML with `openssl smime -sign -text` (scripts/make-pki.sh)");
    return;
  }
  if (ca == nullptr) return;  // permissions_ca has a problem of its own
  Owned<X509_STORE> store(X509_STORE_new());
  Owned<BIO> out(BIO_new(BIO_s_mem()));
  if (!store || !out || X509_STORE_add_cert(store.get(), ca) != 1 ||
      PKCS7_verify(document.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    check.fail("not signed by permissions_ca for S/MIME (" + openssl_reason() + ")");
  }
}

}  // namespace

std::vector<SecurityFileProblem> check_security_files(const dds::SecuritySpec& spec) {
  std::map<std::string_view, FileCheck> checks;
  for (const auto& file : kSecurityFiles) checks.emplace(file.key, FileCheck(spec.*file.field));
  FileCheck& certificate = checks.at("certificate");

  const Owned<X509> ca = read_certificate(checks.at("identity_ca"));
  const Owned<X509> cert = read_certificate(certificate);
  if (cert && ca) {
    if (const auto problem = chain_problem(cert.get(), ca.get())) {
      certificate.fail("does not chain to identity_ca " + spec.identity_ca + " (" + *problem + ")");
    }
  }
  FileCheck& private_key = checks.at("private_key");
  const Owned<EVP_PKEY> key = read_private_key(private_key);
  if (key && cert && X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    private_key.fail("not the key of the certificate " + spec.certificate);
  }
  const Owned<X509> signer = read_certificate(checks.at("permissions_ca"));
  check_signed_by(checks.at("governance"), signer.get());
  check_signed_by(checks.at("permissions"), signer.get());

  std::vector<SecurityFileProblem> problems;
  for (const auto& file : kSecurityFiles) {
    if (const auto& problem = checks.at(file.key).problem()) problems.push_back({file.key, *problem});
  }
  return problems;
}

}  // namespace mocap::server
