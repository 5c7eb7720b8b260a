#pragma once
/// @file
/// DDS Security for a participant (OMG DDS Security 1.1 as Cyclone DDS implements it): the files
/// of one process's identity and permissions, and the participant QoS properties that hand them
/// to Cyclone's authentication, access-control and cryptography plugins. Names no DDS type.

#include <cstdint>
#include <string>

struct dds_qos;  // Cyclone's dds_qos_t

namespace rsoi::framework {

/// Absolute paths of the PEM certificates and key and the S/MIME-signed XML documents of one
/// process (framework/security checks and resolves them; `rsoi security init` writes them).
struct ParticipantSecurity {
  std::string identity_ca;     ///< the CA that issued every identity certificate
  std::string certificate;     ///< this process's identity certificate
  std::string private_key;     ///< its private key (unencrypted PEM)
  std::string permissions_ca;  ///< the CA that signed the governance and permissions documents
  std::string governance;      ///< governance.p7s: what the domain protects
  std::string permissions;     ///< permissions.p7s: what this identity may publish and subscribe
};

namespace dds {

/// Sets the dds.sec.* properties of `security` on `qos` (a participant's), with Cyclone's three
/// plugins by their library names (Debian's loader finds them in libddsc0debian/).
void ApplySecurity(const ParticipantSecurity& security, dds_qos* qos);

/// dds_create_participant on `domain_id`, secured when `security` is set: the participant's
/// entity, or Cyclone's (negative) return code.
std::int32_t CreateParticipant(int domain_id, const ParticipantSecurity* security);

/// What to check when CreateParticipant failed, for the end of the error message.
std::string ParticipantHint(const ParticipantSecurity* security);

}  // namespace dds
}  // namespace rsoi::framework
