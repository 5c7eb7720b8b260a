// Security files of a deployment: what each process may publish and subscribe, from the
// manifest; the governance and permissions documents; init, issue and sign; the checks of a
// secured run.
#include "security/security.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>

#include "common/diagnostic.hpp"
#include "common/text.hpp"
#include "loader/plugin_info.hpp"

namespace rsoi::framework::security {

namespace fs = std::filesystem;

namespace {

constexpr const char* kIdentityCa = "identity_ca.cert.pem";
constexpr const char* kPermissionsCa = "permissions_ca.cert.pem";
constexpr const char* kGovernance = "governance.p7s";
constexpr const char* kCaKey = "ca/ca.key.pem";
// The runtime's own topics, which every process of a split deployment reads and writes: the mode
// bus of framework/transport/dds (dds_transport.cpp) and the start barrier's announcements
// (framework/exec/peer_barrier.hpp).
constexpr const char* kModeTopics[] = {"rsoi/runtime/mode_request", "rsoi/runtime/mode_report", "rsoi/runtime/ready"};

std::string Xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void Add(std::vector<std::string>& v, const std::string& topic) {
  if (std::find(v.begin(), v.end(), topic) == v.end()) v.push_back(topic);
}

void WriteText(const fs::path& p, const std::string& text) {
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  std::ofstream out(p);
  out << text;
  if (!out) throw PkiError(p.string() + ": cannot be written");
}

void Block(std::ostringstream& x, const char* what, const std::vector<std::string>& topics,
           const std::string* partition) {
  if (topics.empty()) return;
  x << "        <" << what << ">\n          <topics>\n";
  for (const auto& t : topics) x << "            <topic>" << Xml(t) << "</topic>\n";
  x << "          </topics>\n";
  // Without <partitions> a grant covers the default partition only (ROS 2's).
  if (partition != nullptr)
    x << "          <partitions>\n            <partition>" << Xml(*partition)
      << "</partition>\n          </partitions>\n";
  x << "        </" << what << ">\n";
}

int Domain(const Manifest& m, const InitOptions& o) { return o.domain_id.value_or(m.domain_id); }
std::string Partition(const Manifest& m, const InitOptions& o) { return o.partition.value_or(m.partition); }

void WritePermissions(const ValidatedDeployment& v, const std::string& identity, const InitOptions& o,
                      std::ostream& log) {
  const fs::path dir = o.out / identity;
  const Manifest& m = v.manifest;
  const Dates dates = CertificateDates(dir / "cert.pem");
  const std::string xml = PermissionsXml(identity, SubjectName(dir / "cert.pem"), dates, Domain(m, o), Partition(m, o),
                                         GrantsOf(v, identity));
  WriteText(dir / "permissions.xml", xml);
  SignDocument(o.out / kPermissionsCa, o.out / kCaKey, dir / "permissions.xml", dir / "permissions.p7s");
  log << "  " << (dir / "cert.pem").string() << ", key.pem, permissions.xml, permissions.p7s\n";
}

void IssueOne(const ValidatedDeployment& v, const std::string& identity, const InitOptions& o, std::ostream& log) {
  const fs::path dir = o.out / identity;
  IssueCertificate(o.out / kIdentityCa, o.out / kCaKey, identity, o.validity, dir / "cert.pem", dir / "key.pem");
  WritePermissions(v, identity, o, log);
}

/// The texts of every <tag>...</tag> in `xml` (the documents are simple; no XML parser needed for
/// a plausibility check, Cyclone parses them properly afterwards).
std::vector<std::string> Elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + ">";
  const std::string close = "</" + tag + ">";
  for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const std::size_t begin = at + open.size();
    const std::size_t end = xml.find(close, begin);
    if (end == std::string::npos) break;
    std::string v = xml.substr(begin, end - begin);
    v.erase(0, v.find_first_not_of(" \t\r\n"));
    v.erase(v.find_last_not_of(" \t\r\n") + 1);
    out.push_back(v);
  }
  return out;
}

/// Whether a document's <domains> name `domain` (an <id>, or an <id_range> of <min> and <max>).
bool GrantsDomain(const std::string& xml, int domain) {
  const std::string d = std::to_string(domain);
  for (const auto& id : Elements(xml, "id")) {
    if (id == d) return true;
  }
  for (const auto& range : Elements(xml, "id_range")) {
    const auto lo = Elements(range, "min");
    const auto hi = Elements(range, "max");
    const long min = lo.empty() ? 0 : std::atol(lo.front().c_str());
    const long max = hi.empty() ? 232 : std::atol(hi.front().c_str());
    if (domain >= min && domain <= max) return true;
  }
  return false;
}

/// Whether a permissions document names `partition` (a <partition> pattern matching it).
bool GrantsPartition(const std::string& xml, const std::string& partition) {
  for (const auto& p : Elements(xml, "partition")) {
    if (fnmatch(p.c_str(), partition.c_str(), 0) == 0) return true;
  }
  return false;
}

}  // namespace

std::string IdentityName(const std::string& process) { return process.empty() ? "default" : process; }

std::vector<std::string> Identities(const Manifest& m) {
  std::vector<std::string> ids = m.Processes();
  if (ids.empty() ||
      std::any_of(m.instances.begin(), m.instances.end(), [](const InstanceDecl& i) { return i.process.empty(); }))
    ids.push_back("default");
  return ids;
}

Grants GrantsOf(const ValidatedDeployment& v, const std::string& identity) {
  const Manifest& m = v.manifest;
  Grants g;
  auto here = [&](const std::string& instance) { return IdentityName(m.ProcessOf(instance)) == identity; };
  for (const auto& c : m.connections) {
    if (c.topic.empty()) continue;  // not on DDS (a crossing connection needs a topic)
    if (here(c.from.instance)) Add(g.publish, c.topic);
    if (here(c.to.instance)) Add(g.subscribe, c.topic);
  }
  for (const char* t : kModeTopics) {
    Add(g.publish, t);
    Add(g.subscribe, t);
  }
  bool ros2 = false;
  for (const auto& e : m.ros2) {
    if (!here(e.port.instance)) continue;
    ros2 = true;
    const InstanceDecl* inst = m.FindInstance(e.port.instance);
    const PortInfo* port = inst != nullptr ? v.plugin_of[inst->index]->FindPort(e.port.port) : nullptr;
    if (port == nullptr) continue;  // validated: not reached
    Add(port->direction == PortDirection::kOutput ? g.ros2_publish : g.ros2_subscribe, "rt" + e.RosName());
  }
  if (ros2 && m.clock == ClockKind::kSim) Add(g.ros2_publish, "rt/clock");
  return g;
}

std::string GovernanceXml(int domain_id) {
  std::ostringstream x;
  x << R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by rsoi security init: sign it with `rsoi security sign DIR` after editing. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>)"
    << domain_id << R"(</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
  return x.str();
}

std::string PermissionsXml(const std::string& identity, const std::string& subject, const Dates& dates, int domain_id,
                           const std::string& partition, const Grants& grants) {
  std::ostringstream x;
  x << R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- Written by rsoi security init: sign it with `rsoi security sign DIR` after editing. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << Xml(identity) << R"(">
      <subject_name>)"
    << Xml(subject) << R"(</subject_name>
      <validity>
        <not_before>)"
    << dates.not_before << "</not_before>\n        <not_after>" << dates.not_after << R"(</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>)"
    << domain_id << "</id>\n        </domains>\n";
  Block(x, "publish", grants.publish, &partition);
  Block(x, "subscribe", grants.subscribe, &partition);
  Block(x, "publish", grants.ros2_publish, nullptr);
  Block(x, "subscribe", grants.ros2_subscribe, nullptr);
  x << R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return x.str();
}

void Init(const ValidatedDeployment& v, const InitOptions& o, std::ostream& log) {
  const Manifest& m = v.manifest;
  std::error_code ec;
  if (fs::exists(o.out / kCaKey, ec))
    throw PkiError((o.out / kCaKey).string() +
                   " exists: this directory has a CA already (rsoi security issue adds a process to it)");
  Validity ca_validity;
  ca_validity.days = std::max(3650, o.validity.days + o.validity.backdate_days);
  ca_validity.backdate_days = o.validity.backdate_days;
  CreateCa(o.out / kIdentityCa, o.out / kCaKey, "RSOI CA " + m.name, ca_validity);
  fs::copy_file(o.out / kIdentityCa, o.out / kPermissionsCa, fs::copy_options::overwrite_existing, ec);
  if (ec) throw PkiError((o.out / kPermissionsCa).string() + ": cannot be written: " + ec.message());
  log << "security for " << m.file << " (domain " << Domain(m, o) << ", partition " << Partition(m, o) << ") in "
      << o.out.string() << ":\n  " << (o.out / kIdentityCa).string() << ", " << kPermissionsCa << " (the CA), "
      << kCaKey << " (its key: keep it off the deployment's hosts)\n";
  WriteText(o.out / "governance.xml", GovernanceXml(Domain(m, o)));
  SignDocument(o.out / kPermissionsCa, o.out / kCaKey, o.out / "governance.xml", o.out / kGovernance);
  log << "  " << (o.out / "governance.xml").string() << ", governance.p7s\n";
  for (const auto& id : Identities(m)) IssueOne(v, id, o, log);
}

void Issue(const ValidatedDeployment& v, const std::string& identity, const InitOptions& o, std::ostream& log) {
  const Manifest& m = v.manifest;
  const auto ids = Identities(m);
  if (std::find(ids.begin(), ids.end(), identity) == ids.end())
    throw PkiError("unknown process " + Quote(identity) + DidYouMean(identity, ids) +
                   "; processes: " + QuotedList(ids));
  log << "new identity for process " << Quote(identity) << " from the CA in " << o.out.string() << ":\n";
  IssueOne(v, identity, o, log);
}

void Sign(const fs::path& dir, std::ostream& log) {
  std::error_code ec;
  std::vector<fs::path> docs;
  if (fs::exists(dir / "governance.xml", ec)) docs.push_back(dir / "governance.xml");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "permissions.xml", ec)) docs.push_back(e.path() / "permissions.xml");
  }
  if (docs.empty()) throw PkiError(dir.string() + ": no governance.xml or PROCESS/permissions.xml to sign");
  std::sort(docs.begin(), docs.end());
  for (const auto& d : docs) {
    fs::path signed_file = d;
    signed_file.replace_extension(".p7s");
    SignDocument(dir / kPermissionsCa, dir / kCaKey, d, signed_file);
    log << "signed " << signed_file.string() << "\n";
  }
}

ParticipantSecurity Resolve(const Manifest& m, const std::string& process, const std::string& dir, int domain_id,
                            const std::string& partition) {
  const std::string id = IdentityName(process);
  const SecurityDecl& s = m.security;
  const auto it = s.processes.find(id);
  const SecurityProcessDecl none;
  const SecurityProcessDecl& p = it != s.processes.end() ? it->second : none;
  const std::string pp = "/security/processes/" + id;
  const std::vector<std::string> search = DataSearchPath(m.path.parent_path());
  const std::string how = dir.empty() ? "" : " (--security " + dir + ")";
  struct File {
    std::string* into;
    std::string value;
    std::string fallback;
    std::string pointer;
    std::string what;
  };
  ParticipantSecurity out;
  std::vector<File> files = {
      {&out.identity_ca, s.identity_ca, kIdentityCa, "/security/identity_ca", "the identity CA's certificate"},
      {&out.certificate, p.certificate, id + "/cert.pem", pp + "/certificate",
       "the identity certificate of process " + Quote(id)},
      {&out.private_key, p.private_key, id + "/key.pem", pp + "/private_key",
       "the private key of process " + Quote(id)},
      {&out.permissions_ca, s.permissions_ca, kPermissionsCa, "/security/permissions_ca",
       "the permissions CA's certificate"},
      {&out.governance, s.governance, kGovernance, "/security/governance", "the signed governance"},
      {&out.permissions, p.permissions, id + "/permissions.p7s", pp + "/permissions",
       "the signed permissions of process " + Quote(id)},
  };
  std::map<std::string*, std::string> pointer_of;
  for (auto& f : files) {
    const bool given = !f.value.empty();
    const fs::path rel = given ? f.value : f.fallback;
    const std::string pointer = given ? f.pointer : (s.present ? "/security" : "");
    pointer_of[f.into] = pointer;
    std::error_code ec;
    fs::path found;
    if (rel.is_absolute()) {
      found = rel;
    } else if (!dir.empty()) {
      found = fs::path(dir) / rel;
    } else {
      for (const auto& d : search) {
        if (fs::is_regular_file(fs::path(d) / rel, ec)) {
          found = fs::path(d) / rel;
          break;
        }
      }
      if (found.empty()) found = m.path.parent_path() / rel;
    }
    if (!fs::is_regular_file(found, ec)) {
      throw SetupError(Error(m.file, pointer,
                             f.what + ": no such file: " + found.string() + how +
                                 (given ? "" : " (the default; `rsoi security init MANIFEST --out DIR` writes it)")));
    }
    *f.into = fs::absolute(found, ec).lexically_normal().string();
  }
  auto check = [&](std::string* which, auto&& fn) {
    try {
      fn();
    } catch (const PkiError& e) {
      throw SetupError(Error(m.file, pointer_of[which], e.what()));
    }
  };
  check(&out.certificate, [&] { CheckIssued(out.identity_ca, out.certificate); });
  check(&out.private_key, [&] { CheckKey(out.certificate, out.private_key); });
  const std::string hint =
      " (the run's: --domain-id/--partition, else the manifest's; `rsoi security init` with "
      "--domain-id/--partition writes documents for them)";
  check(&out.governance, [&] {
    const std::string text = CheckSigned(out.permissions_ca, out.governance);
    if (!GrantsDomain(text, domain_id))
      throw PkiError("the signed governance " + out.governance + " has no rule for domain " +
                     std::to_string(domain_id) + hint);
  });
  check(&out.permissions, [&] {
    const std::string text = CheckSigned(out.permissions_ca, out.permissions);
    if (!GrantsDomain(text, domain_id))
      throw PkiError("the signed permissions " + out.permissions + " grant nothing on domain " +
                     std::to_string(domain_id) + hint);
    // (A document without partitions grants the default partition only: Cyclone refuses RSOI's
    // endpoints then, and the wiring says which.)
    if (!Elements(text, "partition").empty() && !GrantsPartition(text, partition))
      throw PkiError("the signed permissions " + out.permissions + " grant nothing in partition " + Quote(partition) +
                     hint);
  });
  return out;
}

ParticipantSecurity ResolveDirectory(const std::string& dir, const std::string& process, int domain_id) {
  const std::string where = "--security " + dir + ": ";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw PkiError(where + "no such directory (expected the directory `rsoi security init MANIFEST --out DIR` writes)");
  // The identities: the subdirectories holding a certificate (ca/ holds the CA's key only).
  std::vector<std::string> ids;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory(ec) && fs::is_regular_file(e.path() / "cert.pem", ec)) ids.push_back(e.path().filename());
  }
  std::sort(ids.begin(), ids.end());
  std::string id = process;
  if (id.empty()) {
    if (ids.empty())
      throw PkiError(where +
                     "no identity in it (expected PROCESS/cert.pem, key.pem and permissions.p7s, as "
                     "`rsoi security init MANIFEST --out DIR` writes them)");
    if (ids.size() > 1)
      throw PkiError(where + "it holds the identities " + QuotedList(ids) + ": choose one with --process");
    id = ids.front();
  }
  const fs::path d = fs::absolute(dir, ec).lexically_normal();
  ParticipantSecurity out;
  const std::string of = " of process " + Quote(id);
  struct File {
    std::string* into;
    fs::path path;
    std::string what;
  };
  const File files[] = {
      {&out.identity_ca, d / kIdentityCa, "the identity CA's certificate"},
      {&out.certificate, d / id / "cert.pem", "the identity certificate" + of},
      {&out.private_key, d / id / "key.pem", "the private key" + of},
      {&out.permissions_ca, d / kPermissionsCa, "the permissions CA's certificate"},
      {&out.governance, d / kGovernance, "the signed governance"},
      {&out.permissions, d / id / "permissions.p7s", "the signed permissions" + of},
  };
  for (const auto& f : files) {
    if (!fs::is_regular_file(f.path, ec)) {
      std::string message = where;
      message += f.what + ": no such file: " + f.path.string();
      if (f.into == &out.certificate && !ids.empty()) message += " (the identities here: " + QuotedList(ids) + ")";
      throw PkiError(message);
    }
    *f.into = f.path.string();
  }
  const std::string hint = " (the --domain-id given; `rsoi security init --domain-id` writes documents for one)";
  try {
    CheckIssued(out.identity_ca, out.certificate);
    CheckKey(out.certificate, out.private_key);
    if (!GrantsDomain(CheckSigned(out.permissions_ca, out.governance), domain_id))
      throw PkiError("the signed governance " + out.governance + " has no rule for domain " +
                     std::to_string(domain_id) + hint);
    if (!GrantsDomain(CheckSigned(out.permissions_ca, out.permissions), domain_id))
      throw PkiError("the signed permissions " + out.permissions + " grant nothing on domain " +
                     std::to_string(domain_id) + hint);
  } catch (const PkiError& e) {
    throw PkiError(where + e.what());
  }
  return out;
}

}  // namespace rsoi::framework::security
