#pragma once
/// @file The `rsoi` subcommands, callable from tests without a process.

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace rsoi::framework {
class ProgressLine;
}  // namespace rsoi::framework

namespace rsoi::framework::cli {

struct CommonOptions {
  std::vector<std::filesystem::path> plugin_path;
  bool json = false;
  bool default_plugin_path = true;  ///< false: search only --plugin-path and the manifest's plugin_path
};

struct RunArgs {
  std::string manifest;
  std::string out_dir;
  std::optional<double> duration_s;
  std::optional<std::string> mode;
  std::optional<std::string> process;
  std::optional<int> domain_id;
  std::optional<std::string> partition;
  double wait_peers_s = 60.0;
  std::optional<std::string> security;  ///< --security DIR (rsoi security init's files)
  std::optional<std::string> record;    ///< --record FILE.mcap
  std::optional<std::string> record_compression;
  std::optional<std::uint64_t> record_chunk_kib;
  bool record_critical = false;
  std::optional<std::string> serve;  ///< --serve [ADDR:]PORT ("" : 127.0.0.1:8765)
  std::optional<std::string> serve_token;
  std::optional<double> serve_rate_hz;
  std::optional<std::string> replay;  ///< rsoi replay FILE.mcap M: every mcap_player plays FILE
  bool quiet = false;
  ProgressLine* progress_line = nullptr;  ///< set: progress redrawn in place on it (a terminal)
};

/// A manifest argument as typed: an existing file, else a bare name ("palpation" or
/// "palpation.json", no directory) looked up as NAME.json in `dirs` (ManifestSearchPath() by
/// default), first match wins. When neither, returns nothing and writes to `err` the nearest
/// name and every name found. A path with a directory that does not exist is returned as it
/// is, for the manifest reader to report.
std::optional<std::string> ResolveManifest(const std::string& arg, const std::vector<std::filesystem::path>& dirs,
                                           std::ostream& err);
std::optional<std::string> ResolveManifest(const std::string& arg, std::ostream& err);

int Run(const RunArgs& args, const CommonOptions& common, std::ostream& out, std::ostream& err);
int Validate(const std::vector<std::string>& manifests, const CommonOptions& common, std::ostream& out,
             std::ostream& err);
int Plugins(const CommonOptions& common, std::ostream& out, std::ostream& err);
/// `rsoi bag info FILE.mcap`: channels, types, counts, duration, like `ros2 bag info`.
int BagInfo(const std::string& file, const CommonOptions& common, std::ostream& out, std::ostream& err);
/// `rsoi bag echo FILE.mcap TOPIC`: the topic's messages as JSON lines, decoded through the ROS 2
/// mapping and printed from the RSOI type's field list ({"log_time_ns", "sequence", "value"}).
int BagEcho(const std::string& file, const std::string& topic, std::uint64_t limit, std::ostream& out,
            std::ostream& err);
/// `rsoi topic list | echo | hz`: live topics on a DDS domain (topic_commands.cpp).
struct TopicArgs {
  std::string topic;             ///< echo, hz: ROS name or DDS topic
  std::optional<int> domain_id;  ///< else ROS_DOMAIN_ID, else 0
  double wait_s = 1.0;           ///< discovery time
  double timeout_s = 10.0;       ///< echo: give up after this long without a sample
  double duration_s = 0.0;       ///< hz: stop after this long (0: until interrupted)
  std::uint64_t limit = 0;       ///< echo: messages; hz: reports (0: no limit)
  std::size_t window = 10000;    ///< hz: inter-arrival times kept
  bool json = false;             ///< list
  std::string security;          ///< a security directory (DDS Security): join with one of its identities
  std::string process;           ///< that identity, DIR/PROCESS/ (default: the only one in DIR)
};
int TopicList(const TopicArgs& a, std::ostream& out, std::ostream& err);
int TopicEcho(const TopicArgs& a, std::ostream& out, std::ostream& err);
int TopicHz(const TopicArgs& a, std::ostream& out, std::ostream& err);
/// `rsoi security init | issue | sign` (security_commands.cpp): the DDS Security files of a
/// deployment (framework/security/security.hpp).
struct SecurityArgs {
  std::string manifest;
  std::string out;               ///< the security directory
  std::string process;           ///< issue: the process
  std::optional<int> domain_id;  ///< else the manifest's
  std::optional<std::string> partition;
  int days = 3650;  ///< identity certificates' validity
  int backdate_days = 0;
};
int SecurityInit(const SecurityArgs& a, const CommonOptions& common, std::ostream& out, std::ostream& err);
int SecurityIssue(const SecurityArgs& a, const CommonOptions& common, std::ostream& out, std::ostream& err);
int SecuritySign(const std::string& dir, std::ostream& out, std::ostream& err);
int Inspect(const std::string& plugin, bool load, const CommonOptions& common, std::ostream& out, std::ostream& err);
int Conformance(const std::vector<std::string>& plugins, int steps, const CommonOptions& common, std::ostream& out,
                std::ostream& err);
int Graph(const std::string& manifest, const std::string& svg_path, const CommonOptions& common, std::ostream& out,
          std::ostream& err);

}  // namespace rsoi::framework::cli
