#include "dds_security/pki.h"

#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/ec.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

namespace exo::security::pki {

void KeyFree::operator()(EVP_PKEY* key) const noexcept { EVP_PKEY_free(key); }
void CertificateFree::operator()(X509* certificate) const noexcept { X509_free(certificate); }

namespace {

struct BioFree {
  void operator()(BIO* bio) const noexcept { BIO_free_all(bio); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
struct Pkcs7Free {
  void operator()(PKCS7* p7) const noexcept { PKCS7_free(p7); }
};
struct StoreFree {
  void operator()(X509_STORE* store) const noexcept { X509_STORE_free(store); }
};
struct StoreContextFree {
  void operator()(X509_STORE_CTX* context) const noexcept { X509_STORE_CTX_free(context); }
};

/// OpenSSL's queued reasons, oldest first, and the queue emptied.
std::string openssl_reason() {
  std::string text;
  while (const unsigned long code = ERR_get_error()) {
    std::array<char, 256> buffer{};
    ERR_error_string_n(code, buffer.data(), buffer.size());
    if (!text.empty()) text += "; ";
    text += buffer.data();
  }
  return text.empty() ? "no reason given" : text;
}

[[noreturn]] void fail(const std::string& what) { throw SecurityError(what + " (" + openssl_reason() + ")"); }

Bio open_for_reading(const std::filesystem::path& file) {
  std::error_code error;
  if (!std::filesystem::exists(file, error)) throw SecurityError(file.string() + ": missing");
  Bio bio{BIO_new_file(file.c_str(), "r")};
  if (!bio) {
    ERR_clear_error();
    throw SecurityError(file.string() + ": cannot be read (" + std::strerror(errno) + ")");
  }
  return bio;
}

/// Writes through a temporary file in the same folder, then renames it over `file`.
template <class Write>
void write_atomically(const std::filesystem::path& file, mode_t mode, Write write) {
  const std::filesystem::path temporary = file.string() + ".new";
  const mode_t old_mask = ::umask(0077);
  Bio bio{BIO_new_file(temporary.c_str(), "w")};
  ::umask(old_mask);
  if (!bio) fail(temporary.string() + ": cannot be written");
  if (!write(bio.get()) || BIO_flush(bio.get()) != 1) {
    bio.reset();
    std::filesystem::remove(temporary);
    fail(file.string() + ": writing failed");
  }
  bio.reset();
  if (::chmod(temporary.c_str(), mode) != 0) {
    throw SecurityError(temporary.string() + ": chmod failed (" + std::strerror(errno) + ")");
  }
  std::error_code error;
  std::filesystem::rename(temporary, file, error);
  if (error) throw SecurityError(file.string() + ": cannot be replaced (" + error.message() + ")");
}

void set_time(ASN1_TIME* field, Clock::time_point time) {
  if (ASN1_TIME_set(field, Clock::to_time_t(time)) == nullptr) fail("certificate time");
}

Clock::time_point to_time_point(const ASN1_TIME* time) {
  std::tm parts{};
  if (ASN1_TIME_to_tm(time, &parts) != 1) fail("certificate time unreadable");
  return Clock::from_time_t(::timegm(&parts));
}

void add_extension(X509* certificate, X509* issuer, int nid, const char* value) {
  X509V3_CTX context;
  X509V3_set_ctx_nodb(&context);
  X509V3_set_ctx(&context, issuer, certificate, nullptr, nullptr, 0);
  X509_EXTENSION* extension = X509V3_EXT_conf_nid(nullptr, &context, nid, value);
  if (extension == nullptr) fail(std::string{"certificate extension "} + value);
  const int added = X509_add_ext(certificate, extension, -1);
  X509_EXTENSION_free(extension);
  if (added != 1) fail(std::string{"certificate extension "} + value);
}

}  // namespace

Key make_key() {
  Key key{EVP_EC_gen("P-256")};
  if (!key) fail("EC P-256 key generation");
  return key;
}

Certificate make_certificate(const CertificateRequest& request, EVP_PKEY* subject_key, X509* issuer,
                             EVP_PKEY* issuer_key) {
  Certificate certificate{X509_new()};
  if (!certificate) fail("certificate allocation");
  X509* x = certificate.get();
  std::array<unsigned char, 8> serial{};
  if (RAND_bytes(serial.data(), static_cast<int>(serial.size())) != 1) fail("certificate serial");
  serial[0] &= 0x7f;  // positive, as RFC 5280 asks
  std::uint64_t serial_value = 0;
  for (const unsigned char byte : serial) serial_value = (serial_value << 8) | byte;
  X509_NAME* name = X509_get_subject_name(x);
  if (X509_set_version(x, 2) != 1 || ASN1_INTEGER_set_uint64(X509_get_serialNumber(x), serial_value) != 1 ||
      X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(request.organization.c_str()), -1, -1, 0) != 1 ||
      X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(request.common_name.c_str()), -1, -1, 0) != 1 ||
      X509_set_pubkey(x, subject_key) != 1) {
    fail("certificate for " + request.common_name);
  }
  set_time(X509_getm_notBefore(x), request.not_before);
  set_time(X509_getm_notAfter(x), request.not_after);
  X509* signer = issuer != nullptr ? issuer : x;
  if (X509_set_issuer_name(x, X509_get_subject_name(signer)) != 1) fail("certificate issuer");
  if (request.is_ca) {
    add_extension(x, signer, NID_basic_constraints, "critical,CA:TRUE");
    // digitalSignature too: the permissions CA signs the S/MIME documents itself.
    add_extension(x, signer, NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    add_extension(x, signer, NID_basic_constraints, "critical,CA:FALSE");
    add_extension(x, signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  add_extension(x, signer, NID_subject_key_identifier, "hash");
  add_extension(x, signer, NID_authority_key_identifier, "keyid:always");
  if (X509_sign(x, issuer_key, EVP_sha256()) <= 0) fail("signing the certificate of " + request.common_name);
  return certificate;
}

void write_key(const std::filesystem::path& file, EVP_PKEY* key) {
  write_atomically(file, 0600, [key](BIO* bio) {
    return PEM_write_bio_PrivateKey(bio, key, nullptr, nullptr, 0, nullptr, nullptr) == 1;
  });
}

void write_certificate(const std::filesystem::path& file, X509* certificate) {
  write_atomically(file, 0644, [certificate](BIO* bio) { return PEM_write_bio_X509(bio, certificate) == 1; });
}

void write_text(const std::filesystem::path& file, std::string_view text) {
  write_atomically(file, 0644, [text](BIO* bio) {
    return BIO_write(bio, text.data(), static_cast<int>(text.size())) == static_cast<int>(text.size());
  });
}

void write_signed(const std::filesystem::path& file, std::string_view document, X509* signer, EVP_PKEY* signer_key) {
  // As `openssl smime -sign -text` writes it: detached, text, streamed; what Fast DDS reads with
  // SMIME_read_PKCS7 and verifies with PKCS7_TEXT.
  constexpr int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio content{BIO_new_mem_buf(document.data(), static_cast<int>(document.size()))};
  if (!content) fail(file.string() + ": signing");
  std::unique_ptr<PKCS7, Pkcs7Free> signature{PKCS7_sign(signer, signer_key, nullptr, content.get(), flags)};
  if (!signature) fail(file.string() + ": signing");
  write_atomically(file, 0644, [&](BIO* bio) {
    return SMIME_write_PKCS7(bio, signature.get(), content.get(), flags) == 1;
  });
}

Key read_key(const std::filesystem::path& file) {
  Bio bio = open_for_reading(file);
  Key key{PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr)};
  if (!key) fail(file.string() + ": not a PEM private key");
  return key;
}

Certificate read_certificate(const std::filesystem::path& file) {
  Bio bio = open_for_reading(file);
  Certificate certificate{PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)};
  if (!certificate) fail(file.string() + ": not a PEM certificate");
  return certificate;
}

std::string read_signed(const std::filesystem::path& file, X509* ca) {
  Bio bio = open_for_reading(file);
  BIO* detached = nullptr;
  std::unique_ptr<PKCS7, Pkcs7Free> signature{SMIME_read_PKCS7(bio.get(), &detached)};
  Bio content{detached};
  if (!signature) fail(file.string() + ": not an S/MIME signed document");
  std::unique_ptr<X509_STORE, StoreFree> store{X509_STORE_new()};
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) fail("certificate store");
  Bio out{BIO_new(BIO_s_mem())};
  if (PKCS7_verify(signature.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    fail(file.string() + ": its signature does not verify against the permissions CA");
  }
  char* data = nullptr;
  const long size = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

std::string subject(X509* certificate) {
  Bio bio{BIO_new(BIO_s_mem())};
  // The flags Fast DDS's PKI-DH prints the subject with, which the permissions are compared to.
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(certificate), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(size));
}

std::string common_name(X509* certificate) {
  std::array<char, 256> buffer{};
  const int size = X509_NAME_get_text_by_NID(X509_get_subject_name(certificate), NID_commonName, buffer.data(),
                                             static_cast<int>(buffer.size()));
  return size < 0 ? std::string{} : std::string(buffer.data(), static_cast<std::size_t>(size));
}

Clock::time_point not_before(X509* certificate) { return to_time_point(X509_get0_notBefore(certificate)); }
Clock::time_point not_after(X509* certificate) { return to_time_point(X509_get0_notAfter(certificate)); }

std::string issued_by(X509* certificate, X509* ca) {
  std::unique_ptr<X509_STORE, StoreFree> store{X509_STORE_new()};
  std::unique_ptr<X509_STORE_CTX, StoreContextFree> context{X509_STORE_CTX_new()};
  if (!store || !context || X509_STORE_add_cert(store.get(), ca) != 1 ||
      X509_STORE_CTX_init(context.get(), store.get(), certificate, nullptr) != 1) {
    fail("certificate store");
  }
  // Times are judged by the caller, with dates in its message.
  X509_STORE_CTX_set_flags(context.get(), X509_V_FLAG_NO_CHECK_TIME);
  if (X509_verify_cert(context.get()) == 1) return "";
  const std::string reason = X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get()));
  ERR_clear_error();
  return reason;
}

bool key_matches(X509* certificate, EVP_PKEY* key) {
  const bool matches = X509_check_private_key(certificate, key) == 1;
  ERR_clear_error();
  return matches;
}

}  // namespace exo::security::pki
