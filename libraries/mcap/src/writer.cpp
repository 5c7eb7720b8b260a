#include <fcntl.h>
#include <lz4frame.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "format.hpp"
#include "rsoi/mcap/mcap.hpp"

namespace rsoi::mcap {

using namespace detail;

Compression ParseCompression(std::string_view name) {
  if (name == "none") return Compression::kNone;
  if (name == "lz4") return Compression::kLz4;
  if (name == "zstd") return Compression::kZstd;
  throw Error("unknown MCAP compression \"" + std::string(name) + "\" (valid: none, lz4, zstd)");
}

std::string_view ToString(Compression compression) {
  switch (compression) {
    case Compression::kNone:
      return "none";
    case Compression::kLz4:
      return "lz4";
    case Compression::kZstd:
      return "zstd";
  }
  return "none";
}

namespace {

std::string_view WireName(Compression c) { return c == Compression::kNone ? std::string_view{} : ToString(c); }

struct SchemaRec {
  std::uint16_t id;
  std::string name, encoding, data;
  bool written = false;  // in a chunk already
};
struct ChannelRec {
  std::uint16_t id, schema_id;
  std::string topic, encoding;
  std::map<std::string, std::string> metadata;
  bool written = false;
  std::uint64_t count = 0;
  // This chunk's message index entries (log_time, offset into the uncompressed records).
  std::vector<std::pair<std::uint64_t, std::uint64_t>> index;
};
struct ChunkIndexRec {
  std::uint64_t start, end, offset, length;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
  std::uint64_t message_index_length;
  Compression compression;
  std::uint64_t compressed_size, uncompressed_size;
};
struct MetadataIndexRec {
  std::uint64_t offset, length;
  std::string name;
};

}  // namespace

struct Writer::Impl {
  std::string path;
  WriterOptions options;
  int fd = -1;
  bool failed = false;
  std::string failure;
  std::uint64_t offset = 0;  // bytes in the file
  bool in_data = true;       // bytes still count for the data section CRC
  std::uint32_t data_crc = 0;

  std::vector<SchemaRec> schemas;    // id = index + 1
  std::vector<ChannelRec> channels;  // id = index + 1
  std::vector<ChunkIndexRec> chunk_indexes;
  std::vector<MetadataIndexRec> metadata_indexes;
  std::uint64_t message_count = 0, start = std::numeric_limits<std::uint64_t>::max(), end = 0;

  // The open chunk.
  std::vector<std::uint8_t> chunk;            // uncompressed records
  std::vector<std::uint16_t> chunk_channels;  // channels with messages in it, first-use order
  std::uint64_t chunk_start = std::numeric_limits<std::uint64_t>::max(), chunk_end = 0;
  std::vector<std::uint8_t> compressed, head, indexes, record;
  ZSTD_CCtx* zstd = nullptr;
  LZ4F_cctx* lz4 = nullptr;

  ~Impl() {
    if (fd >= 0) ::close(fd);
    ZSTD_freeCCtx(zstd);
    LZ4F_freeCompressionContext(lz4);
  }

  [[noreturn]] void Fail(const std::string& what) {
    failed = true;
    failure = path + ": " + what;
    if (fd >= 0) ::close(fd);
    fd = -1;
    throw Error(failure);
  }

  void WriteRaw(const std::uint8_t* data, std::size_t size) {
    if (in_data && options.data_crc) data_crc = Crc32(data_crc, data, size);
    while (size > 0) {
      const ssize_t n = ::write(fd, data, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        const int e = errno;
        Fail("write failed at byte " + std::to_string(offset) + ": " + std::strerror(e));
      }
      data += n;
      size -= static_cast<std::size_t>(n);
      offset += static_cast<std::uint64_t>(n);
    }
  }
  void WriteRaw(const std::vector<std::uint8_t>& b) { WriteRaw(b.data(), b.size()); }

  void CheckOpen(const char* what) const {
    if (fd >= 0) return;
    if (failed)
      throw Error("rsoi::mcap::Writer::" + std::string(what) + ": the writer failed earlier (" + failure + ")");
    throw Error("rsoi::mcap::Writer::" + std::string(what) + ": no file open");
  }

  static void PutSchema(std::vector<std::uint8_t>& b, const SchemaRec& s) {
    const auto at = BeginRecord(b, kOpSchema);
    PutU16(b, s.id);
    PutString(b, s.name);
    PutString(b, s.encoding);
    PutString(b, s.data);
    EndRecord(b, at);
  }
  static void PutChannel(std::vector<std::uint8_t>& b, const ChannelRec& c) {
    const auto at = BeginRecord(b, kOpChannel);
    PutU16(b, c.id);
    PutU16(b, c.schema_id);
    PutString(b, c.topic);
    PutString(b, c.encoding);
    PutStringMap(b, c.metadata);
    EndRecord(b, at);
  }

  void FlushChunk() {
    if (chunk.empty()) return;
    const std::uint64_t uncompressed_size = chunk.size();
    const std::uint32_t crc = options.chunk_crc ? Crc32(0, chunk.data(), chunk.size()) : 0;
    const std::uint8_t* body = chunk.data();
    std::size_t body_size = chunk.size();
    if (options.compression == Compression::kZstd) {
      if (zstd == nullptr) zstd = ZSTD_createCCtx();
      if (zstd == nullptr) Fail("ZSTD_createCCtx failed");
      compressed.resize(ZSTD_compressBound(chunk.size()));
      const std::size_t n =
          ZSTD_compressCCtx(zstd, compressed.data(), compressed.size(), chunk.data(), chunk.size(), 3);
      if (ZSTD_isError(n)) Fail(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      body = compressed.data();
      body_size = n;
    } else if (options.compression == Compression::kLz4) {
      if (lz4 == nullptr && LZ4F_isError(LZ4F_createCompressionContext(&lz4, LZ4F_VERSION))) {
        Fail("LZ4F_createCompressionContext failed");
      }
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.frameInfo.contentSize = chunk.size();
      // One frame, through the reused context: begin, one update, end.
      compressed.resize(LZ4F_HEADER_SIZE_MAX + LZ4F_compressBound(chunk.size(), &prefs));
      std::size_t n = LZ4F_compressBegin(lz4, compressed.data(), compressed.size(), &prefs);
      if (!LZ4F_isError(n)) {
        const std::size_t k =
            LZ4F_compressUpdate(lz4, compressed.data() + n, compressed.size() - n, chunk.data(), chunk.size(), nullptr);
        n = LZ4F_isError(k) ? k : n + k;
      }
      if (!LZ4F_isError(n)) {
        const std::size_t k = LZ4F_compressEnd(lz4, compressed.data() + n, compressed.size() - n, nullptr);
        n = LZ4F_isError(k) ? k : n + k;
      }
      if (LZ4F_isError(n)) Fail(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      body = compressed.data();
      body_size = n;
    }
    const std::string_view compression = WireName(options.compression);
    const std::uint64_t chunk_offset = offset;
    head.clear();
    PutU8(head, kOpChunk);
    PutU64(head, 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + body_size);
    PutU64(head, chunk_start);
    PutU64(head, chunk_end);
    PutU64(head, uncompressed_size);
    PutU32(head, crc);
    PutString(head, compression);
    PutU64(head, body_size);
    const std::uint64_t chunk_length = head.size() + body_size;

    // One MessageIndex per channel in the chunk, entries in log_time order (ties by offset).
    ChunkIndexRec ci{chunk_start, chunk_end,           chunk_offset, chunk_length,     {},
                     0,           options.compression, body_size,    uncompressed_size};
    indexes.clear();
    for (const std::uint16_t id : chunk_channels) {
      auto& idx = channels[id - 1u].index;
      if (!std::is_sorted(idx.begin(), idx.end())) std::sort(idx.begin(), idx.end());
      ci.message_index_offsets.emplace_back(id, chunk_offset + chunk_length + indexes.size());
      PutU8(indexes, kOpMessageIndex);
      PutU64(indexes, 2 + 4 + 16 * idx.size());
      PutU16(indexes, id);
      PutU32(indexes, static_cast<std::uint32_t>(16 * idx.size()));
      for (const auto& [t, o] : idx) {
        PutU64(indexes, t);
        PutU64(indexes, o);
      }
      idx.clear();
    }
    ci.message_index_length = indexes.size();
    std::sort(ci.message_index_offsets.begin(), ci.message_index_offsets.end());

    WriteRaw(head);
    WriteRaw(body, body_size);
    WriteRaw(indexes);
    chunk_indexes.push_back(std::move(ci));
    chunk.clear();
    chunk_channels.clear();
    chunk_start = std::numeric_limits<std::uint64_t>::max();
    chunk_end = 0;
  }

  void Finish() {
    FlushChunk();
    // DataEnd: the CRC covers every byte before it.
    record.clear();
    PutU8(record, kOpDataEnd);
    PutU64(record, 4);
    PutU32(record, options.data_crc ? data_crc : 0);
    WriteRaw(record);
    in_data = false;

    const std::uint64_t summary_start = offset;
    std::vector<std::uint8_t> s;
    struct Group {
      std::uint8_t op;
      std::uint64_t start, length;
    };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t op, std::size_t from) {
      if (s.size() > from) groups.push_back({op, summary_start + from, s.size() - from});
    };
    std::size_t from = s.size();
    for (const auto& sc : schemas) PutSchema(s, sc);
    group(kOpSchema, from);
    from = s.size();
    for (const auto& ch : channels) PutChannel(s, ch);
    group(kOpChannel, from);

    from = s.size();
    {
      const auto at = BeginRecord(s, kOpStatistics);
      PutU64(s, message_count);
      PutU16(s, static_cast<std::uint16_t>(schemas.size()));
      PutU32(s, static_cast<std::uint32_t>(channels.size()));
      PutU32(s, 0);  // attachments
      PutU32(s, static_cast<std::uint32_t>(metadata_indexes.size()));
      PutU32(s, static_cast<std::uint32_t>(chunk_indexes.size()));
      PutU64(s, message_count > 0 ? start : 0);
      PutU64(s, message_count > 0 ? end : 0);
      PutU32(s, static_cast<std::uint32_t>(channels.size() * 10));
      for (const auto& ch : channels) {
        PutU16(s, ch.id);
        PutU64(s, ch.count);
      }
      EndRecord(s, at);
    }
    group(kOpStatistics, from);

    from = s.size();
    for (const auto& m : metadata_indexes) {
      const auto at = BeginRecord(s, kOpMetadataIndex);
      PutU64(s, m.offset);
      PutU64(s, m.length);
      PutString(s, m.name);
      EndRecord(s, at);
    }
    group(kOpMetadataIndex, from);

    from = s.size();
    for (const auto& c : chunk_indexes) {
      const auto at = BeginRecord(s, kOpChunkIndex);
      PutU64(s, c.start);
      PutU64(s, c.end);
      PutU64(s, c.offset);
      PutU64(s, c.length);
      PutU32(s, static_cast<std::uint32_t>(c.message_index_offsets.size() * 10));
      for (const auto& [id, o] : c.message_index_offsets) {
        PutU16(s, id);
        PutU64(s, o);
      }
      PutU64(s, c.message_index_length);
      PutString(s, WireName(c.compression));
      PutU64(s, c.compressed_size);
      PutU64(s, c.uncompressed_size);
      EndRecord(s, at);
    }
    group(kOpChunkIndex, from);

    const std::uint64_t summary_offset_start = summary_start + s.size();
    for (const auto& g : groups) {
      PutU8(s, kOpSummaryOffset);
      PutU64(s, 1 + 8 + 8);
      PutU8(s, g.op);
      PutU64(s, g.start);
      PutU64(s, g.length);
    }
    PutU8(s, kOpFooter);
    PutU64(s, kFooterContentSize);
    PutU64(s, summary_start);
    PutU64(s, summary_offset_start);
    PutU32(s, Crc32(0, s.data(), s.size()));  // through summary_offset_start, the footer's own opcode included
    PutBytes(s, kMagic, sizeof kMagic);
    WriteRaw(s);
  }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}

Writer::~Writer() {
  try {
    Close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw; Close() reports
  }
}

void Writer::Open(const std::string& path, WriterOptions options) {
  if (impl_->fd >= 0) throw Error(path + ": rsoi::mcap::Writer::Open: already open (" + impl_->path + ")");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->options = std::move(options);
  if (impl->options.library.empty()) impl->options.library = "rsoi_mcap";
  if (impl->options.chunk_size == 0) impl->options.chunk_size = 1;
  impl->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (impl->fd < 0) {
    const int e = errno;
    throw Error(path + ": cannot create: " + std::strerror(e));
  }
  impl_ = std::move(impl);
  std::vector<std::uint8_t>& b = impl_->record;
  b.clear();
  PutBytes(b, kMagic, sizeof kMagic);
  const auto at = BeginRecord(b, kOpHeader);
  PutString(b, impl_->options.profile);
  PutString(b, impl_->options.library);
  EndRecord(b, at);
  impl_->WriteRaw(b);
}

std::uint16_t Writer::AddSchema(std::string_view name, std::string_view encoding, std::string_view data) {
  impl_->CheckOpen("AddSchema");
  if (impl_->schemas.size() >= 0xFFFF) throw Error(impl_->path + ": too many schemas (65535)");
  const auto id = static_cast<std::uint16_t>(impl_->schemas.size() + 1);
  impl_->schemas.push_back({id, std::string(name), std::string(encoding), std::string(data)});
  return id;
}

std::uint16_t Writer::AddChannel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  impl_->CheckOpen("AddChannel");
  if (schema_id > impl_->schemas.size()) {
    throw Error(impl_->path + ": AddChannel(\"" + std::string(topic) + "\"): no schema with id " +
                std::to_string(schema_id));
  }
  if (impl_->channels.size() >= 0xFFFF) throw Error(impl_->path + ": too many channels (65535)");
  const auto id = static_cast<std::uint16_t>(impl_->channels.size() + 1);
  impl_->channels.push_back({id, schema_id, std::string(topic), std::string(message_encoding), metadata});
  return id;
}

void Writer::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size) {
  Impl& w = *impl_;
  w.CheckOpen("Write");
  if (channel_id == 0 || channel_id > w.channels.size()) {
    throw Error(w.path + ": Write: no channel with id " + std::to_string(channel_id));
  }
  ChannelRec& ch = w.channels[channel_id - 1u];
  if (!ch.written) {
    if (ch.schema_id != 0 && !w.schemas[ch.schema_id - 1u].written) {
      Impl::PutSchema(w.chunk, w.schemas[ch.schema_id - 1u]);
      w.schemas[ch.schema_id - 1u].written = true;
    }
    Impl::PutChannel(w.chunk, ch);
    ch.written = true;
  }
  if (ch.index.empty()) w.chunk_channels.push_back(channel_id);
  ch.index.emplace_back(log_time_ns, w.chunk.size());
  PutU8(w.chunk, kOpMessage);
  PutU64(w.chunk, kMessageFixedSize + size);
  PutU16(w.chunk, channel_id);
  PutU32(w.chunk, sequence);
  PutU64(w.chunk, log_time_ns);
  PutU64(w.chunk, publish_time_ns);
  if (size > 0) PutBytes(w.chunk, data, size);
  ++ch.count;
  ++w.message_count;
  w.chunk_start = std::min(w.chunk_start, log_time_ns);
  w.chunk_end = std::max(w.chunk_end, log_time_ns);
  w.start = std::min(w.start, log_time_ns);
  w.end = std::max(w.end, log_time_ns);
  if (w.chunk.size() >= w.options.chunk_size) w.FlushChunk();
}

void Writer::AddMetadata(std::string_view name, const std::map<std::string, std::string>& metadata) {
  Impl& w = *impl_;
  w.CheckOpen("AddMetadata");
  w.record.clear();
  const auto at = BeginRecord(w.record, kOpMetadata);
  PutString(w.record, name);
  PutStringMap(w.record, metadata);
  EndRecord(w.record, at);
  const std::uint64_t offset = w.offset;
  w.WriteRaw(w.record);
  w.metadata_indexes.push_back({offset, w.record.size(), std::string(name)});
}

void Writer::Close() {
  Impl& w = *impl_;
  if (w.fd < 0) return;
  w.Finish();  // throws (and closes) on a write error
  const int fd = w.fd;
  w.fd = -1;
  if (::close(fd) != 0) {
    const int e = errno;
    w.failed = true;
    w.failure = w.path + ": close failed: " + std::strerror(e);
    throw Error(w.failure);
  }
}

bool Writer::is_open() const { return impl_->fd >= 0; }
std::uint64_t Writer::bytes_written() const { return impl_->offset; }
std::uint64_t Writer::message_count() const { return impl_->message_count; }

}  // namespace rsoi::mcap
