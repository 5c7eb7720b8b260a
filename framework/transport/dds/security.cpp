// The participant properties of DDS Security (named in Cyclone's dds_security_api_defs.h;
// dds_create_participant refuses a QoS that sets some dds.sec.* properties but not all the
// required ones, the three plugin libraries included).
#include "transport/dds/security.hpp"

#include <dds/dds.h>
#include <dds/security/dds_security_api_defs.h>

namespace rsoi::framework::dds {

namespace {
std::string FileUri(const std::string& path) { return "file:" + path; }
}  // namespace

void ApplySecurity(const ParticipantSecurity& s, dds_qos* qos) {
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_PATH, "dds_security_auth");
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication");
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication");
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, "dds_security_crypto");
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto");
  dds_qset_prop(qos, DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_PATH, "dds_security_ac");
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control");
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control");
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CA, FileUri(s.identity_ca).c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_IDENTITY_CERT, FileUri(s.certificate).c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_AUTH_PRIV_KEY, FileUri(s.private_key).c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, FileUri(s.permissions_ca).c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_GOVERNANCE, FileUri(s.governance).c_str());
  dds_qset_prop(qos, DDS_SEC_PROP_ACCESS_PERMISSIONS, FileUri(s.permissions).c_str());
}

std::int32_t CreateParticipant(int domain_id, const ParticipantSecurity* security) {
  const auto domain = static_cast<dds_domainid_t>(domain_id);
  if (security == nullptr) return dds_create_participant(domain, nullptr, nullptr);
  dds_qos_t* qos = dds_create_qos();
  ApplySecurity(*security, qos);
  const dds_entity_t p = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  return p;
}

std::string ParticipantHint(const ParticipantSecurity* security) {
  if (security == nullptr) return " (check CYCLONEDDS_URI)";
  return " (check CYCLONEDDS_URI; DDS Security refused the identity " + security->certificate +
         " or its documents: is the domain id one that " + security->governance + " and " + security->permissions +
         " grant? `rsoi security init --domain-id` writes them for one)";
}

}  // namespace rsoi::framework::dds
