#include "rdv/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>

#include "rdv/common/identifier.hpp"
#include "rdv/dds/settings.hpp"

namespace rdv::dds {

namespace {

namespace fs = std::filesystem;

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  ERR_clear_error();
  throw DdsError("security: " + file + ": " + what);
}

Bio open(const std::string& file) {
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) fail(file, "cannot be read");
  return bio;
}

X509Ptr read_certificate(const std::string& file) {
  X509Ptr cert(PEM_read_bio_X509(open(file).get(), nullptr, nullptr, nullptr));
  if (!cert) fail(file, "is not a PEM certificate");
  return cert;
}

Store store_of(const std::string& ca_file) {
  X509Ptr ca = read_certificate(ca_file);
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) fail(ca_file, "cannot be used as a CA");
  return store;
}

// The signed document's text after checking its signature chains to the CA in `store`.
std::string verified_document(const std::string& file, X509_STORE* store, const std::string& ca_file) {
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(open(file).get(), &content));
  Bio content_owner(content);
  if (!p7) fail(file, "is not an S/MIME signed document");
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, content, out.get(), PKCS7_TEXT) != 1) {
    fail(file, "is not signed by the permissions CA " + ca_file);
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n > 0 ? n : 0));
}

// "2026-12-15T08:00:00" (UTC) -> seconds since the epoch; -1 if malformed.
std::time_t utc_seconds(const std::string& text) {
  std::tm tm{};
  if (::strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &tm) == nullptr) return -1;
  return ::timegm(&tm);
}

}  // namespace

SecurityFiles security_files(const std::string& dir, const std::string& identity) {
  const fs::path d = fs::absolute(dir);
  return {(d / "identity_ca.pem").string(),         (d / (identity + ".cert.pem")).string(),
          (d / (identity + ".key.pem")).string(),   (d / "permissions_ca.pem").string(),
          (d / "governance.p7s").string(),          (d / (identity + ".permissions.p7s")).string()};
}

void check_credentials(const SecurityFiles& f) {
  for (const std::string* file : {&f.identity_ca, &f.certificate, &f.private_key, &f.permissions_ca, &f.governance,
                                  &f.permissions}) {
    if (!fs::is_regular_file(*file)) fail(*file, "missing (make credentials with launch_scripts/make_credentials.sh)");
  }

  // Identity: chains to the identity CA, valid now.
  X509Ptr cert = read_certificate(f.certificate);
  Store identity_store = store_of(f.identity_ca);
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), identity_store.get(), cert.get(), nullptr) != 1) {
    fail(f.certificate, "cannot be checked");
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    std::string why = X509_verify_cert_error_string(err);
    if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT ||
        err == X509_V_ERR_CERT_SIGNATURE_FAILURE || err == X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT) {
      why += " (not issued by the identity CA " + f.identity_ca + ")";
    }
    fail(f.certificate, "rejected: " + why);
  }
  Key key(PEM_read_bio_PrivateKey(open(f.private_key).get(), nullptr, nullptr, nullptr));
  if (!key) fail(f.private_key, "is not a PEM private key");
  if (X509_check_private_key(cert.get(), key.get()) != 1) fail(f.private_key, "does not belong to " + f.certificate);

  // Governance and permissions: signed by the permissions CA; the grant valid now.
  Store permissions_store = store_of(f.permissions_ca);
  X509_STORE_set_purpose(permissions_store.get(), X509_PURPOSE_ANY);
  verified_document(f.governance, permissions_store.get(), f.permissions_ca);
  const std::string permissions = verified_document(f.permissions, permissions_store.get(), f.permissions_ca);
  std::smatch m;
  static const std::regex kValidity(
      R"(<not_before>\s*([0-9T:-]+)\s*</not_before>\s*<not_after>\s*([0-9T:-]+)\s*</not_after>)");
  if (!std::regex_search(permissions, m, kValidity)) fail(f.permissions, "has no validity (not_before, not_after)");
  const std::time_t now = std::time(nullptr);
  const std::time_t from = utc_seconds(m[1].str());
  const std::time_t to = utc_seconds(m[2].str());
  if (from < 0 || to < 0) fail(f.permissions, "has a malformed validity " + m[1].str() + " .. " + m[2].str());
  if (now < from || now > to) {
    fail(f.permissions, "grant is valid " + m[1].str() + " .. " + m[2].str() + " UTC, not now");
  }
}

IdentityKey identity_key(const std::string& cert_file) {
  X509Ptr cert = read_certificate(cert_file);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(X509_get_subject_name(cert.get()), EVP_sha256(), md, &length) != 1 || length < 6)
    fail(cert_file, "cannot hash the certificate's subject name");
  // The GUID prefix of a participant of this certificate: 1, then the hash's first 47 bits.
  IdentityKey key{};
  key[0] = static_cast<std::uint8_t>(0x80 | (md[0] >> 1));
  for (std::size_t i = 1; i < key.size(); ++i)
    key[i] = static_cast<std::uint8_t>((md[i - 1] << 7) | (md[i] >> 1));
  return key;
}

std::map<std::string, IdentityKey> role_identity_keys(const std::string& dir) {
  // Every identity of the folder: the roles (planner, uav, ugv, view) and, for a fleet, one per
  // vehicle (uav2.cert.pem: role "uav2", docs/security.md).
  std::map<std::string, IdentityKey> keys;
  const std::string suffix = ".cert.pem";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string role = name.substr(0, name.size() - suffix.size());
    if (!common::identifier_problem(role).empty()) continue;
    keys[role] = identity_key(security_files(dir, role).certificate);
  }
  return keys;
}

}  // namespace rdv::dds
