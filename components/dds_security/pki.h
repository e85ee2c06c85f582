#pragma once
/// The few OpenSSL operations a keystore needs, behind RAII handles: EC P-256 keys, X.509
/// certificates signed by a CA, S/MIME signed documents (as DDS Security asks for governance and
/// permissions). Errors throw SecurityError with OpenSSL's reason appended.

#include <memory>
#include <filesystem>
#include <string>
#include <string_view>

#include "dds_security/keystore.h"

using EVP_PKEY = struct evp_pkey_st;
using X509 = struct x509_st;

namespace exo::security::pki {

struct KeyFree {
  void operator()(EVP_PKEY* key) const noexcept;
};
struct CertificateFree {
  void operator()(X509* certificate) const noexcept;
};
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
using Certificate = std::unique_ptr<X509, CertificateFree>;

[[nodiscard]] Key make_key();

struct CertificateRequest {
  std::string common_name;
  std::string organization;
  Clock::time_point not_before;
  Clock::time_point not_after;
  bool is_ca = false;
};
/// Signed by `issuer` with `issuer_key`; self-signed when `issuer` is null (`issuer_key` is then
/// `subject_key`'s own).
[[nodiscard]] Certificate make_certificate(const CertificateRequest& request, EVP_PKEY* subject_key,
                                           X509* issuer, EVP_PKEY* issuer_key);

/// Written with mode 0600 (keys) or 0644; replaced atomically (a rename), so a failure leaves the
/// old file.
void write_key(const std::filesystem::path& file, EVP_PKEY* key);
void write_certificate(const std::filesystem::path& file, X509* certificate);
void write_text(const std::filesystem::path& file, std::string_view text);
/// `document` signed by `signer` as S/MIME (multipart/signed, text, detached).
void write_signed(const std::filesystem::path& file, std::string_view document, X509* signer, EVP_PKEY* signer_key);

[[nodiscard]] Key read_key(const std::filesystem::path& file);
[[nodiscard]] Certificate read_certificate(const std::filesystem::path& file);
/// The document inside `file` if its signature verifies against `ca`; else throws naming `file`.
[[nodiscard]] std::string read_signed(const std::filesystem::path& file, X509* ca);

/// The certificate's subject as DDS Security compares it (RFC 2253: "CN=exo-plant,O=exo").
[[nodiscard]] std::string subject(X509* certificate);
[[nodiscard]] std::string common_name(X509* certificate);
[[nodiscard]] Clock::time_point not_before(X509* certificate);
[[nodiscard]] Clock::time_point not_after(X509* certificate);
/// "" if `certificate` was issued by `ca` (signature and chain; times not checked), else why not.
[[nodiscard]] std::string issued_by(X509* certificate, X509* ca);
[[nodiscard]] bool key_matches(X509* certificate, EVP_PKEY* key);

}  // namespace exo::security::pki
