#pragma once
/// @file
/// The certificates and signed documents of DDS Security, with OpenSSL's libcrypto: a
/// self-signed CA, identity certificates it issues (EC P-256 keys, which Cyclone's authentication
/// plugin accepts beside RSA-2048), S/MIME signatures of the governance and permissions XML (as
/// `openssl smime -sign -text` makes them), and the checks rsoi runs before it hands the files to
/// Cyclone. Every function throws PkiError naming the file and what is wrong with it.

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace rsoi::framework::security {

class PkiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Validity of a certificate: from `now - backdate_days` for `days` days.
struct Validity {
  int days = 3650;
  int backdate_days = 0;
};

/// A self-signed CA with subject "CN=<common_name>,O=RSOI": certificate and private key (PEM).
void CreateCa(const std::filesystem::path& cert, const std::filesystem::path& key, const std::string& common_name,
              const Validity& validity);

/// An identity certificate for subject "CN=<common_name>,O=RSOI" issued by the CA, and its new
/// private key (PEM, unencrypted, mode 0600).
void IssueCertificate(const std::filesystem::path& ca_cert, const std::filesystem::path& ca_key,
                      const std::string& common_name, const Validity& validity, const std::filesystem::path& cert,
                      const std::filesystem::path& key);

/// The certificate's subject in RFC 2253 form ("CN=robot,O=RSOI"), as permissions grants name it.
std::string SubjectName(const std::filesystem::path& cert);

/// Its validity as "YYYY-MM-DDTHH:MM:SS" (UTC), as permissions documents write it.
struct Dates {
  std::string not_before;
  std::string not_after;
};
Dates CertificateDates(const std::filesystem::path& cert);

/// `document` (XML) signed by the CA as S/MIME (detached, text) into `signed_file`.
void SignDocument(const std::filesystem::path& ca_cert, const std::filesystem::path& ca_key,
                  const std::filesystem::path& document, const std::filesystem::path& signed_file);

/// Throws unless `cert` is a certificate valid now ("expired on ...", "not valid before ...").
void CheckDates(const std::filesystem::path& cert, const std::string& what);
/// Throws unless `cert` is valid now and issued by `ca` (a foreign CA is named with its issuer).
void CheckIssued(const std::filesystem::path& ca, const std::filesystem::path& cert);
/// Throws unless `key` is the private key of `cert`.
void CheckKey(const std::filesystem::path& cert, const std::filesystem::path& key);
/// Throws unless `signed_file` is an S/MIME document signed by `ca`; returns the signed text.
std::string CheckSigned(const std::filesystem::path& ca, const std::filesystem::path& signed_file);

}  // namespace rsoi::framework::security
