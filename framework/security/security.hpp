#pragma once
/// @file
/// DDS Security for a deployment (DESIGN §6): the files `rsoi security init` writes for a
/// manifest — a CA, an identity per process, the signed governance and per-process permissions
/// derived from the manifest's topics — and their resolution and checks before a secured run.
///
/// Layout of a security directory (every path is also a `security` field of the manifest):
///   identity_ca.cert.pem, permissions_ca.cert.pem   the two CA certificates (one CA here, RSOI's)
///   governance.xml, governance.p7s                  what the domain protects, and its signed form
///   PROCESS/cert.pem, PROCESS/key.pem               the process's identity
///   PROCESS/permissions.xml, .p7s                   what it may publish and subscribe
///   ca/ca.key.pem                                   the CA's key: keep it off the deployment's hosts

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "manifest/manifest.hpp"
#include "security/pki.hpp"
#include "transport/dds/security.hpp"

namespace rsoi::framework::security {

/// The identity of `process` ("" : "default", the process of instances without one).
std::string IdentityName(const std::string& process);
/// Every process of the manifest by identity name.
std::vector<std::string> Identities(const Manifest& m);

/// The DDS topics one process writes and reads: RSOI's in the deployment's partition (its dds
/// connections' topics and the runtime's mode topics), ROS 2's ("rt/...") in the default one.
struct Grants {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  std::vector<std::string> ros2_publish;
  std::vector<std::string> ros2_subscribe;
};
Grants GrantsOf(const ValidatedDeployment& v, const std::string& identity);

/// The governance of `domain_id`: no unauthenticated participants, join access control;
/// discovery, liveliness and every topic's data and metadata encrypted (RTPS messages as a whole
/// not: their submessages and payloads already are).
std::string GovernanceXml(int domain_id);
/// The permissions of `subject` (RFC 2253) on `domain_id`: exactly `grants`, RSOI's topics in
/// `partition`, valid over `dates`; everything else denied.
std::string PermissionsXml(const std::string& identity, const std::string& subject, const Dates& dates, int domain_id,
                           const std::string& partition, const Grants& grants);

/// `rsoi security init|issue|sign`.
struct InitOptions {
  std::filesystem::path out;
  std::optional<int> domain_id;          ///< default: the manifest's
  std::optional<std::string> partition;  ///< default: the manifest's
  Validity validity;                     ///< of the identity certificates (the CA: 10 years)
};
/// Everything a deployment needs, into options.out (refused when it holds a CA already).
void Init(const ValidatedDeployment& v, const InitOptions& options, std::ostream& log);
/// A new identity and permissions for one process, from the CA in options.out.
void Issue(const ValidatedDeployment& v, const std::string& identity, const InitOptions& options, std::ostream& log);
/// Re-signs governance.xml and every PROCESS/permissions.xml in `dir` with its CA.
void Sign(const std::filesystem::path& dir, std::ostream& log);

/// The files of `process` (relative paths against `dir`, else the data search path), checked
/// as Cyclone would check them — files present, certificates current and issued by the CA, key
/// matching, documents signed by the permissions CA, the run's `domain_id` in the governance and
/// the permissions, its `partition` in the permissions — so a bad file is named here with what is
/// wrong, not as a DDS return code. Throws SetupError with the manifest's file and the pointer of
/// the field (or of /security when it is the default).
ParticipantSecurity Resolve(const Manifest& m, const std::string& process, const std::string& dir, int domain_id,
                            const std::string& partition);

/// The identity `process` of the security directory `dir` (the layout above: DIR/PROCESS/, the
/// files `rsoi run --process PROCESS --security DIR` uses), for a participant that is no process
/// of a manifest (`rsoi topic --security DIR`): `process` "" is the only identity in `dir`. The
/// files are checked as Resolve checks them, on `domain_id` (no partition: such a participant
/// joins the partitions of the topics it finds). Throws PkiError, each message starting with
/// "--security DIR: " and naming the file and what was expected.
ParticipantSecurity ResolveDirectory(const std::string& dir, const std::string& process, int domain_id);

}  // namespace rsoi::framework::security
