// rsoi_mcap: an MCAP (https://mcap.dev/spec) writer and reader in plain C++20, with LZ4 (frame
// format), zstd and zlib's CRC32. It knows nothing of the RSOI SDK: records are bytes, schemas
// and encodings are strings the caller chooses (for ROS 2: profile "ros2", schema encoding
// "ros2msg", message encoding "cdr").
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rsoi::mcap {

// Every failure: a bad file, a write error, a misuse. The message names the file and what was
// wrong, e.g. "run.mcap: record at byte 1234 claims 99999999999 bytes, past the end of the file
// (5000 bytes)".
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The largest chunk the reader decompresses (its uncompressed_size); larger ones are refused.
inline constexpr std::uint64_t kMaxChunkUncompressedSize = std::uint64_t{1} << 30;  // 1 GiB

// ---- writing -----------------------------------------------------------------------------------

enum class Compression { kNone, kLz4, kZstd };

// "none", "lz4" or "zstd"; anything else throws Error naming the valid choices.
Compression ParseCompression(std::string_view name);
// "none", "lz4" or "zstd".
std::string_view ToString(Compression compression);

struct WriterOptions {
  std::string profile = "ros2";
  std::string library;  // empty: "rsoi_mcap"
  Compression compression = Compression::kZstd;
  std::uint64_t chunk_size = 1 << 20;  // a chunk is closed once its uncompressed records reach this
  bool chunk_crc = true;               // Chunk.uncompressed_crc
  bool data_crc = true;                // DataEnd.data_section_crc
};

// Writes one MCAP file: Magic, Header, a data section of Chunks (each followed by one
// MessageIndex per channel it holds; a Schema or Channel record is written inside the chunk where
// it is first used, so a stream reader of a truncated file knows it), Metadata records, DataEnd,
// then the summary (Schemas, Channels, Statistics, MetadataIndexes, ChunkIndexes, their
// SummaryOffsets), Footer, Magic.
//
// A write error (ENOSPC, EIO, ...) throws Error with strerror; the file is then left as it is — a
// valid MCAP prefix, everything before the failed chunk intact, which the reader reads as a
// truncated file — the writer is closed, Close() does nothing more and Write() throws.
class Writer {
 public:
  Writer();
  ~Writer();  // Close(), errors swallowed
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Creates (truncates) `path` and writes Magic and Header. Throws Error if already open or the
  // file cannot be created or written.
  void Open(const std::string& path, WriterOptions options = {});
  // Ids start at 1 (schema id 0 means "no schema" in a Channel).
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding, std::string_view data);
  // schema_id is 0 or an id AddSchema returned. Channel ids start at 1.
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  // Times in ns; they may go backwards, across channels or within one. No allocation per message
  // once the chunk buffers have grown.
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
             const std::uint8_t* data, std::size_t size);
  // A Metadata record in the data section (written at once, outside any chunk).
  void AddMetadata(std::string_view name, const std::map<std::string, std::string>& metadata);
  // Writes the open chunk, DataEnd, the summary, Footer and Magic, then closes the file. Does
  // nothing when not open (never opened, closed, or failed earlier).
  void Close();

  bool is_open() const;
  // Bytes in the file so far (the open chunk is not counted until it is written); after Close(),
  // the file's size.
  std::uint64_t bytes_written() const;
  std::uint64_t message_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---- reading -----------------------------------------------------------------------------------

struct ChannelInfo {
  std::uint16_t id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
  std::uint16_t schema_id = 0;  // 0: no schema (the schema_* strings are empty)
  std::string schema_name, schema_encoding, schema_data;
  std::uint64_t message_count = 0;
};

struct FileInfo {
  std::string profile, library;
  std::vector<ChannelInfo> channels;  // by id
  std::uint64_t message_count = 0, chunk_count = 0;
  std::uint64_t start_time = 0, end_time = 0;  // ns, of the messages; 0, 0 when there are none
  std::set<std::string> compressions;          // of the chunks: "none", "lz4", "zstd"
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata;  // in file order
  bool summary = false;    // read from the summary section (otherwise by scanning the data section)
  bool truncated = false;  // no valid footer: scanned, stopped at the last complete, CRC-valid chunk
  std::uint64_t file_size = 0;
  std::string truncation_note;  // when truncated: where and why the scan stopped
};

// Reads the summary when the file has a valid footer and summary (fast: no chunk is decompressed,
// so chunk CRCs are not checked), otherwise scans the data section forward, decompressing and
// CRC-checking each chunk and stopping at the first incomplete record (truncated = true). Throws
// Error for what is not truncation: a bad magic, a CRC mismatch, a malformed record.
FileInfo ReadInfo(const std::string& path);

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::vector<std::uint8_t> data;
};

// Every message of a file in log_time order, equal times in file order. Reads one chunk at a
// time (through the chunk indexes, or the chunks a scan found in a truncated file) and merges the
// chunks whose time ranges overlap, so memory is about the overlapping chunks' decompressed size.
// Each chunk is CRC-checked when read. Throws Error as ReadInfo does.
class MessageReader {
 public:
  explicit MessageReader(const std::string& path);
  ~MessageReader();
  MessageReader(const MessageReader&) = delete;
  MessageReader& operator=(const MessageReader&) = delete;

  const FileInfo& info() const;
  // The next message into `out` (its data buffer reused); false at the end.
  bool Next(Message& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rsoi::mcap
