// Certificates and S/MIME signatures with libcrypto (OpenSSL 3). Written against the OpenSSL
// API by hand only where there is no one-call equivalent of the openssl commands of Cyclone's
// security manual (genpkey, req -x509, x509 -req, smime -sign/-verify).
#include "security/pki.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <memory>
#include <random>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

namespace rsoi::framework::security {

namespace fs = std::filesystem;

namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// OpenSSL's first queued error, or "" (and the queue cleared).
std::string SslReason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(": ") + buf;
}

Bio OpenRead(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) throw PkiError(what + " " + p.string() + ": no such file");
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) throw PkiError(what + " " + p.string() + ": cannot be read" + SslReason());
  return b;
}

Bio OpenWrite(const fs::path& p, bool secret = false) {
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  Bio b(BIO_new_file(p.c_str(), "w"));
  if (!b) throw PkiError(p.string() + ": cannot be written" + SslReason());
  if (secret) ::chmod(p.c_str(), 0600);
  return b;
}

Cert LoadCert(const fs::path& p, const std::string& what = "certificate") {
  Bio b = OpenRead(p, what);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) throw PkiError(what + " " + p.string() + ": not a PEM certificate" + SslReason());
  return c;
}

Key LoadKey(const fs::path& p) {
  Bio b = OpenRead(p, "private key");
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) throw PkiError("private key " + p.string() + ": not an unencrypted PEM private key" + SslReason());
  return k;
}

Key NewKey() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) throw PkiError("cannot generate an EC P-256 key" + SslReason());
  return k;
}

void WriteKey(const EVP_PKEY* key, const fs::path& p) {
  Bio b = OpenWrite(p, true);
  if (PEM_write_bio_PrivateKey(b.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1)
    throw PkiError(p.string() + ": cannot write the key" + SslReason());
}

void WriteCert(X509* c, const fs::path& p) {
  Bio b = OpenWrite(p);
  if (PEM_write_bio_X509(b.get(), c) != 1) throw PkiError(p.string() + ": cannot write the certificate" + SslReason());
}

std::string Name(const X509_NAME* name) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), name, 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

/// "2026-12-24 10:56:02 UTC" (human) or "2026-12-24T10:56:02" (permissions documents).
std::string Format(const ASN1_TIME* t, bool iso) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return "?";
  char buf[32];
  std::strftime(buf, sizeof buf, iso ? "%Y-%m-%dT%H:%M:%S" : "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) throw PkiError(std::string("cannot make the certificate extension ") + value + SslReason());
  X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
}

/// A v3 certificate for "CN=<cn>,O=RSOI" and `key`, signed by `issuer_key` (issuer: itself when
/// `issuer` is null).
Cert MakeCert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, const Validity& v, bool ca) {
  Cert c(X509_new());
  X509_set_version(c.get(), 2);
  std::random_device rd;
  const std::uint64_t serial = (std::uint64_t{rd()} << 31) ^ rd();
  ASN1_INTEGER_set_uint64(X509_get_serialNumber(c.get()), serial);
  const long start = -static_cast<long>(v.backdate_days) * 86400L;
  X509_gmtime_adj(X509_getm_notBefore(c.get()), start);
  X509_gmtime_adj(X509_getm_notAfter(c.get()), start + static_cast<long>(v.days) * 86400L);
  X509_NAME* name = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>("RSOI"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509_set_issuer_name(c.get(), issuer != nullptr ? X509_get_subject_name(issuer) : name);
  X509_set_pubkey(c.get(), key);
  X509* iss = issuer != nullptr ? issuer : c.get();
  AddExtension(c.get(), iss, NID_basic_constraints, ca ? "critical,CA:TRUE" : "CA:FALSE");
  AddExtension(c.get(), iss, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "digitalSignature");
  AddExtension(c.get(), iss, NID_subject_key_identifier, "hash");
  if (X509_sign(c.get(), issuer_key, EVP_sha256()) == 0) throw PkiError("cannot sign the certificate" + SslReason());
  return c;
}

}  // namespace

void CreateCa(const fs::path& cert, const fs::path& key, const std::string& common_name, const Validity& validity) {
  Key k = NewKey();
  Cert c = MakeCert(common_name, k.get(), nullptr, k.get(), validity, true);
  WriteKey(k.get(), key);
  WriteCert(c.get(), cert);
}

void IssueCertificate(const fs::path& ca_cert, const fs::path& ca_key, const std::string& common_name,
                      const Validity& validity, const fs::path& cert, const fs::path& key) {
  Cert ca = LoadCert(ca_cert, "CA certificate");
  Key ca_k = LoadKey(ca_key);
  if (X509_check_private_key(ca.get(), ca_k.get()) != 1)
    throw PkiError("private key " + ca_key.string() + " is not the key of CA certificate " + ca_cert.string());
  Key k = NewKey();
  Cert c = MakeCert(common_name, k.get(), ca.get(), ca_k.get(), validity, false);
  WriteKey(k.get(), key);
  WriteCert(c.get(), cert);
}

std::string SubjectName(const fs::path& cert) { return Name(X509_get_subject_name(LoadCert(cert).get())); }

Dates CertificateDates(const fs::path& cert) {
  Cert c = LoadCert(cert);
  return {Format(X509_get0_notBefore(c.get()), true), Format(X509_get0_notAfter(c.get()), true)};
}

void SignDocument(const fs::path& ca_cert, const fs::path& ca_key, const fs::path& document,
                  const fs::path& signed_file) {
  Cert ca = LoadCert(ca_cert, "CA certificate");
  Key k = LoadKey(ca_key);
  Bio in = OpenRead(document, "document");
  const int flags = PKCS7_DETACHED | PKCS7_STREAM | PKCS7_TEXT;
  Pkcs7 p7(PKCS7_sign(ca.get(), k.get(), nullptr, in.get(), flags));
  if (!p7) throw PkiError("cannot sign " + document.string() + SslReason());
  Bio out = OpenWrite(signed_file);
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1)
    throw PkiError(signed_file.string() + ": cannot write the signed document" + SslReason());
}

void CheckDates(const fs::path& cert, const std::string& what) {
  Cert c = LoadCert(cert, what);
  if (X509_cmp_current_time(X509_get0_notAfter(c.get())) <= 0)
    throw PkiError(what + " " + cert.string() + " expired on " + Format(X509_get0_notAfter(c.get()), false));
  if (X509_cmp_current_time(X509_get0_notBefore(c.get())) >= 0)
    throw PkiError(what + " " + cert.string() + " is not valid before " + Format(X509_get0_notBefore(c.get()), false));
}

void CheckIssued(const fs::path& ca, const fs::path& cert) {
  CheckDates(ca, "identity CA");
  CheckDates(cert, "identity certificate");
  Cert ca_c = LoadCert(ca, "identity CA");
  Cert c = LoadCert(cert, "identity certificate");
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca_c.get());
  StoreCtx ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), c.get(), nullptr);
  if (X509_verify_cert(ctx.get()) == 1) return;
  const int err = X509_STORE_CTX_get_error(ctx.get());
  if (err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || err == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT ||
      err == X509_V_ERR_CERT_SIGNATURE_FAILURE) {
    throw PkiError("identity certificate " + cert.string() + " was not issued by the identity CA " + ca.string() +
                   ": its issuer is '" + Name(X509_get_issuer_name(c.get())) + "', the CA is '" +
                   Name(X509_get_subject_name(ca_c.get())) + "'" +
                   (err == X509_V_ERR_CERT_SIGNATURE_FAILURE ? " (same name, another key)" : ""));
  }
  throw PkiError("identity certificate " + cert.string() + " does not verify against the identity CA " + ca.string() +
                 ": " + X509_verify_cert_error_string(err));
}

void CheckKey(const fs::path& cert, const fs::path& key) {
  Cert c = LoadCert(cert, "identity certificate");
  Key k = LoadKey(key);
  if (X509_check_private_key(c.get(), k.get()) != 1) {
    ERR_clear_error();
    throw PkiError("private key " + key.string() + " is not the key of identity certificate " + cert.string());
  }
}

std::string CheckSigned(const fs::path& ca, const fs::path& signed_file) {
  CheckDates(ca, "permissions CA");
  Cert ca_c = LoadCert(ca, "permissions CA");
  Bio in = OpenRead(signed_file, "signed document");
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) throw PkiError("signed document " + signed_file.string() + ": not an S/MIME signed document" + SslReason());
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca_c.get());
  Bio text(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, text.get(), PKCS7_TEXT) != 1) {
    const std::string why = SslReason();
    throw PkiError("signed document " + signed_file.string() + " is not signed by the permissions CA " + ca.string() +
                   " (edited after signing, or signed by another CA; re-sign with `rsoi security sign`)" + why);
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(text.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace rsoi::framework::security
