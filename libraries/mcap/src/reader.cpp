#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <limits>
#include <queue>

#include "format.hpp"
#include "rsoi/mcap/mcap.hpp"

namespace rsoi::mcap {

namespace detail {
const char* OpName(std::uint8_t op) {
  switch (op) {
    case kOpHeader:
      return "Header";
    case kOpFooter:
      return "Footer";
    case kOpSchema:
      return "Schema";
    case kOpChannel:
      return "Channel";
    case kOpMessage:
      return "Message";
    case kOpChunk:
      return "Chunk";
    case kOpMessageIndex:
      return "MessageIndex";
    case kOpChunkIndex:
      return "ChunkIndex";
    case kOpAttachment:
      return "Attachment";
    case kOpAttachmentIndex:
      return "AttachmentIndex";
    case kOpStatistics:
      return "Statistics";
    case kOpMetadata:
      return "Metadata";
    case kOpMetadataIndex:
      return "MetadataIndex";
    case kOpSummaryOffset:
      return "SummaryOffset";
    case kOpDataEnd:
      return "DataEnd";
    default:
      return "unknown";
  }
}
}  // namespace detail

using namespace detail;

namespace {

constexpr std::uint64_t kNoChunk = std::numeric_limits<std::uint64_t>::max();

std::string Hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08" PRIx32, v);
  return b;
}

// The file, mapped read-only.
class FileMap {
 public:
  explicit FileMap(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      const int e = errno;
      throw Error(path + ": cannot open: " + std::strerror(e));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw Error(path + ": not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        const int e = errno;
        ::close(fd);
        throw Error(path + ": cannot map: " + std::strerror(e));
      }
      data_ = static_cast<const std::uint8_t*>(p);
    }
    ::close(fd);
  }
  ~FileMap() {
    if (data_ != nullptr) ::munmap(const_cast<std::uint8_t*>(data_), size_);
  }
  FileMap(const FileMap&) = delete;
  FileMap& operator=(const FileMap&) = delete;
  const std::uint8_t* data() const { return data_; }
  std::uint64_t size() const { return size_; }

 private:
  const std::uint8_t* data_ = nullptr;
  std::uint64_t size_ = 0;
};

// Reads the fields of one record's content; every read is checked against the content's length.
// Errors name the file, the record and its offset (and the chunk it is in).
struct Cursor {
  const std::string* path;
  std::uint8_t op;
  std::uint64_t at;        // the record's offset (in the file, or in the chunk's records)
  std::uint64_t chunk_at;  // the chunk's offset in the file, or kNoChunk
  const std::uint8_t* p;
  std::uint64_t n;
  std::uint64_t pos = 0;

  [[noreturn]] void Bad(const std::string& what) const {
    std::string where = *path + ": " + OpName(op) + " record at byte " + std::to_string(at);
    if (chunk_at != kNoChunk) where += " of the chunk at byte " + std::to_string(chunk_at);
    throw Error(where + ": " + what);
  }
  void Need(std::uint64_t k, const char* field) const {
    if (n - pos < k) {
      Bad(std::string(field) + " needs " + std::to_string(k) + " bytes at offset " + std::to_string(pos) + " of its " +
          std::to_string(n) + "-byte content");
    }
  }
  std::uint8_t U8(const char* f) {
    Need(1, f);
    return p[pos++];
  }
  std::uint16_t U16(const char* f) {
    Need(2, f);
    pos += 2;
    return GetU16(p + pos - 2);
  }
  std::uint32_t U32(const char* f) {
    Need(4, f);
    pos += 4;
    return GetU32(p + pos - 4);
  }
  std::uint64_t U64(const char* f) {
    Need(8, f);
    pos += 8;
    return GetU64(p + pos - 8);
  }
  std::string_view Bytes(std::uint64_t k, const char* f) {
    Need(k, f);
    pos += k;
    return {reinterpret_cast<const char*>(p + pos - k), static_cast<std::size_t>(k)};
  }
  std::string Str(const char* f) {
    const std::uint32_t k = U32(f);
    return std::string(Bytes(k, f));
  }
  Cursor Sub(std::uint64_t k, const char* f) {
    Need(k, f);
    Cursor c = *this;
    c.p = p + pos;
    c.n = k;
    c.pos = 0;
    pos += k;
    return c;
  }
  std::map<std::string, std::string> StrMap(const char* f) {
    Cursor m = Sub(U32(f), f);
    std::map<std::string, std::string> out;
    while (m.pos < m.n) {
      std::string k = m.Str(f);
      out[std::move(k)] = m.Str(f);
    }
    return out;
  }
};

struct SchemaRec {
  std::string name, encoding, data;
};

struct ChunkRec {
  std::uint64_t start, end, uncompressed_size;
  std::uint32_t crc;
  std::string compression;
  const std::uint8_t* records;
  std::uint64_t records_size;
};

ChunkRec ParseChunk(Cursor c) {
  ChunkRec r{};
  r.start = c.U64("message_start_time");
  r.end = c.U64("message_end_time");
  r.uncompressed_size = c.U64("uncompressed_size");
  r.crc = c.U32("uncompressed_crc");
  r.compression = c.Str("compression");
  r.records_size = c.U64("records length");
  c.Need(r.records_size, "records");
  r.records = c.p + c.pos;
  return r;
}

// A chunk's uncompressed records: in the file itself when uncompressed, else in `buf`. Checks the
// size limit, the decompressed size and the CRC.
const std::uint8_t* Decompress(const std::string& path, std::uint64_t chunk_at, const ChunkRec& c,
                               std::vector<std::uint8_t>& buf) {
  const std::string where = path + ": chunk at byte " + std::to_string(chunk_at);
  if (c.uncompressed_size > kMaxChunkUncompressedSize) {
    throw Error(where + ": uncompressed_size " + std::to_string(c.uncompressed_size) +
                " exceeds the reader's limit of 1 GiB (" + std::to_string(kMaxChunkUncompressedSize) + " bytes)");
  }
  const auto usize = static_cast<std::size_t>(c.uncompressed_size);
  const std::uint8_t* out = nullptr;
  if (c.compression.empty()) {
    if (c.records_size != c.uncompressed_size) {
      throw Error(where + ": uncompressed chunk holds " + std::to_string(c.records_size) +
                  " bytes but its uncompressed_size says " + std::to_string(c.uncompressed_size));
    }
    out = c.records;
  } else if (c.compression == "zstd") {
    // The frame says how much it holds (every writer but a streaming one): a small chunk claiming
    // a large uncompressed_size is refused before that much is allocated and zeroed.
    const unsigned long long framed = ZSTD_getFrameContentSize(c.records, static_cast<std::size_t>(c.records_size));
    if (framed == ZSTD_CONTENTSIZE_ERROR) throw Error(where + ": zstd decompression failed: not a zstd frame");
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != c.uncompressed_size) {
      throw Error(where + ": zstd data decompresses to " + std::to_string(framed) + " bytes, uncompressed_size says " +
                  std::to_string(usize));
    }
    // Without it, zstd's largest expansion bounds the claim: a 3-byte RLE block header stands for
    // at most one 128 KiB block.
    if (framed == ZSTD_CONTENTSIZE_UNKNOWN && c.uncompressed_size / (128 * 1024) > c.records_size / 3 + 1) {
      throw Error(where + ": uncompressed_size " + std::to_string(usize) + " is more than zstd data of " +
                  std::to_string(c.records_size) + " bytes can hold");
    }
    buf.resize(std::max<std::size_t>(usize, 1));
    const std::size_t n = ZSTD_decompress(buf.data(), usize, c.records, static_cast<std::size_t>(c.records_size));
    if (ZSTD_isError(n)) throw Error(where + ": zstd decompression failed: " + ZSTD_getErrorName(n));
    if (n != usize) {
      throw Error(where + ": zstd data decompresses to " + std::to_string(n) + " bytes, uncompressed_size says " +
                  std::to_string(usize));
    }
    out = buf.data();
  } else if (c.compression == "lz4") {
    // LZ4 expands at most 255-fold (a length byte stands for 255 more): beyond that the
    // uncompressed_size is a lie, refused before it is allocated.
    if (c.uncompressed_size / 255 > c.records_size + 64) {
      throw Error(where + ": uncompressed_size " + std::to_string(usize) + " is more than lz4 data of " +
                  std::to_string(c.records_size) + " bytes can hold");
    }
    buf.resize(std::max<std::size_t>(usize, 1));
    LZ4F_dctx* dctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) {
      throw Error(where + ": LZ4F_createDecompressionContext failed");
    }
    std::size_t src_pos = 0, dst_pos = 0, ret = 1;
    const auto src_size = static_cast<std::size_t>(c.records_size);
    std::string failure;
    while (src_pos < src_size) {
      std::size_t dst_n = usize - dst_pos, src_n = src_size - src_pos;
      ret = LZ4F_decompress(dctx, buf.data() + dst_pos, &dst_n, c.records + src_pos, &src_n, nullptr);
      if (LZ4F_isError(ret)) {
        failure = std::string("lz4 decompression failed: ") + LZ4F_getErrorName(ret);
        break;
      }
      dst_pos += dst_n;
      src_pos += src_n;
      if (dst_n == 0 && src_n == 0) {
        failure = "lz4 data decompresses to more than uncompressed_size (" + std::to_string(usize) + " bytes)";
        break;
      }
    }
    LZ4F_freeDecompressionContext(dctx);
    if (failure.empty() && ret != 0) failure = "lz4 frame is incomplete";
    if (failure.empty() && dst_pos != usize) {
      failure = "lz4 data decompresses to " + std::to_string(dst_pos) + " bytes, uncompressed_size says " +
                std::to_string(usize);
    }
    if (!failure.empty()) throw Error(where + ": " + failure);
    out = buf.data();
  } else {
    throw Error(where + ": unsupported compression \"" + c.compression + "\" (supported: none, lz4, zstd)");
  }
  if (c.crc != 0) {
    const std::uint32_t crc = Crc32(0, out, usize);
    if (crc != c.crc) {
      throw Error(where + ": CRC mismatch: uncompressed_crc is " + Hex32(c.crc) + ", the records' CRC is " +
                  Hex32(crc));
    }
  }
  return out;
}

struct MessageRef {
  std::uint64_t log_time, publish_time;
  std::uint32_t sequence;
  std::uint16_t channel_id;
  const std::uint8_t* data;
  std::size_t size;
};

MessageRef ParseMessage(Cursor c) {
  MessageRef m{};
  m.channel_id = c.U16("channel_id");
  m.sequence = c.U32("sequence");
  m.log_time = c.U64("log_time");
  m.publish_time = c.U64("publish_time");
  m.data = c.p + c.pos;
  m.size = static_cast<std::size_t>(c.n - c.pos);
  return m;
}

// A run of records that holds messages: a chunk, or consecutive messages outside chunks.
struct Block {
  std::uint64_t start, end;
  std::uint64_t offset;    // of the chunk record, or of the first loose message record
  std::uint64_t span_end;  // loose messages: the end of the last one; chunks: 0
  bool chunk;
};

// What the reader has learnt of a file: its info and where its messages are.
struct Catalog {
  FileInfo info;
  std::map<std::uint16_t, SchemaRec> schemas;
  std::map<std::uint16_t, ChannelInfo> channels;
  std::vector<Block> blocks;
};

class Parser {
 public:
  Parser(const std::string& path, const FileMap& file) : path_(path), file_(file) {}

  Catalog Read() {
    Catalog cat;
    cat.info.file_size = file_.size();
    const std::uint64_t size = file_.size();
    const std::uint8_t* d = file_.data();
    const std::size_t magic_n = static_cast<std::size_t>(std::min<std::uint64_t>(size, sizeof kMagic));
    if (magic_n > 0 && std::memcmp(d, kMagic, magic_n) != 0) {
      throw Error(path_ + ": not an MCAP file (no MCAP magic at byte 0)");
    }
    if (size < sizeof kMagic) {
      cat.info.truncated = true;
      cat.info.truncation_note = path_ + ": the file ends after " + std::to_string(size) + " of the magic's 8 bytes";
      return cat;
    }
    // A valid footer: Footer record then Magic at the very end.
    const std::uint64_t tail = kFooterRecordSize + sizeof kMagic;
    if (size >= sizeof kMagic + tail && std::memcmp(d + size - 8, kMagic, 8) == 0 && d[size - tail] == kOpFooter &&
        GetU64(d + size - tail + 1) == kFooterContentSize) {
      const std::uint64_t footer_at = size - tail;
      const std::uint64_t summary_start = GetU64(d + footer_at + 9);
      const std::uint64_t summary_offset_start = GetU64(d + footer_at + 17);
      const std::uint32_t summary_crc = GetU32(d + footer_at + 25);
      if (summary_start != 0) {
        ReadSummary(cat, footer_at, summary_start, summary_offset_start, summary_crc);
        if (cat.info.summary) return cat;
        cat = Catalog{};
        cat.info.file_size = size;
      }
      Scan(cat, summary_start != 0 ? summary_start : footer_at, false);
      return cat;
    }
    Scan(cat, size, true);
    return cat;
  }

  // Decodes one block's messages into `out` (in file order); `buf` keeps decompressed records.
  void LoadBlock(const Block& b, std::vector<std::uint8_t>& buf, std::vector<MessageRef>& out) const {
    if (b.chunk) {
      Cursor c = RecordAt(b.offset, file_.size(), kOpChunk);
      const ChunkRec chunk = ParseChunk(c);
      const std::uint8_t* records = Decompress(path_, b.offset, chunk, buf);
      ForEachRecord(records, chunk.uncompressed_size, b.offset, [&](Cursor r) {
        if (r.op == kOpMessage) out.push_back(ParseMessage(r));
      });
    } else {
      std::uint64_t pos = b.offset;
      while (pos < b.span_end) {
        Cursor r = RecordAt(pos, b.span_end, 0);
        if (r.op == kOpMessage) out.push_back(ParseMessage(r));
        pos += kRecordHeaderSize + r.n;
      }
    }
  }

 private:
  // The record at `pos` of the file, which must end by `limit`; op 0 accepts any opcode.
  Cursor RecordAt(std::uint64_t pos, std::uint64_t limit, std::uint8_t op) const {
    const std::uint8_t* d = file_.data();
    if (pos > limit || limit - pos < kRecordHeaderSize) {
      throw Error(path_ + ": record at byte " + std::to_string(pos) + " lies past the end of its section (byte " +
                  std::to_string(limit) + ")");
    }
    const std::uint8_t got = d[pos];
    if (op != 0 && got != op) {
      throw Error(path_ + ": expected a " + OpName(op) + " record at byte " + std::to_string(pos) + ", found opcode " +
                  std::to_string(got) + " (" + OpName(got) + ")");
    }
    const std::uint64_t len = GetU64(d + pos + 1);
    if (len > limit - pos - kRecordHeaderSize) {
      throw Error(path_ + ": " + OpName(got) + " record at byte " + std::to_string(pos) + " claims " +
                  std::to_string(len) + " bytes, past the end of " +
                  (limit == file_.size() ? "the file (" + std::to_string(limit) + " bytes)"
                                         : "its section (byte " + std::to_string(limit) + ")"));
    }
    return Cursor{&path_, got, pos, kNoChunk, d + pos + kRecordHeaderSize, len};
  }

  template <class F>
  void ForEachRecord(const std::uint8_t* records, std::uint64_t size, std::uint64_t chunk_at, F&& f) const {
    std::uint64_t pos = 0;
    while (pos < size) {
      if (size - pos < kRecordHeaderSize) {
        throw Error(path_ + ": chunk at byte " + std::to_string(chunk_at) + ": its records end inside a record header" +
                    " at byte " + std::to_string(pos));
      }
      const std::uint64_t len = GetU64(records + pos + 1);
      if (len > size - pos - kRecordHeaderSize) {
        throw Error(path_ + ": chunk at byte " + std::to_string(chunk_at) + ": record at byte " + std::to_string(pos) +
                    " of its records claims " + std::to_string(len) + " bytes, past the end of the chunk (" +
                    std::to_string(size) + " bytes)");
      }
      f(Cursor{&path_, records[pos], pos, chunk_at, records + pos + kRecordHeaderSize, len});
      pos += kRecordHeaderSize + len;
    }
  }

  static void AddSchema(Catalog& cat, Cursor c) {
    const std::uint16_t id = c.U16("id");
    SchemaRec s;
    s.name = c.Str("name");
    s.encoding = c.Str("encoding");
    s.data = c.Str("data");
    if (id != 0) cat.schemas[id] = std::move(s);
  }
  static void AddChannel(Catalog& cat, Cursor c) {
    ChannelInfo ch;
    ch.id = c.U16("id");
    ch.schema_id = c.U16("schema_id");
    ch.topic = c.Str("topic");
    ch.message_encoding = c.Str("message_encoding");
    ch.metadata = c.StrMap("metadata");
    const auto it = cat.channels.find(ch.id);
    const std::uint64_t count = it == cat.channels.end() ? 0 : it->second.message_count;
    ch.message_count = count;
    cat.channels[ch.id] = std::move(ch);
  }
  static void AddMetadata(Catalog& cat, Cursor c) {
    std::string name = c.Str("name");
    cat.info.metadata.emplace_back(std::move(name), c.StrMap("metadata"));
  }
  void ReadHeader(Catalog& cat, Cursor c) const {
    cat.info.profile = c.Str("profile");
    cat.info.library = c.Str("library");
  }
  static void CountMessage(Catalog& cat, const MessageRef& m, bool& any) {
    ChannelInfo& ch = cat.channels[m.channel_id];  // a message before (or without) its Channel record
    ch.id = m.channel_id;
    ch.message_count++;
    cat.info.message_count++;
    cat.info.start_time = any ? std::min(cat.info.start_time, m.log_time) : m.log_time;
    cat.info.end_time = any ? std::max(cat.info.end_time, m.log_time) : m.log_time;
    any = true;
  }

  void ReadSummary(Catalog& cat, std::uint64_t footer_at, std::uint64_t summary_start,
                   std::uint64_t summary_offset_start, std::uint32_t summary_crc) {
    const std::uint8_t* d = file_.data();
    if (summary_start < sizeof kMagic || summary_start > footer_at) {
      throw Error(path_ + ": the footer's summary_start " + std::to_string(summary_start) +
                  " is outside the file's records (8 to " + std::to_string(footer_at) + ")");
    }
    if (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_at)) {
      throw Error(path_ + ": the footer's summary_offset_start " + std::to_string(summary_offset_start) +
                  " is outside the summary (" + std::to_string(summary_start) + " to " + std::to_string(footer_at) +
                  ")");
    }
    if (summary_crc != 0) {
      const std::uint32_t crc = Crc32(0, d + summary_start, footer_at + 9 + 16 - summary_start);
      if (crc != summary_crc) {
        throw Error(path_ + ": summary CRC mismatch: the footer says " + Hex32(summary_crc) + ", the summary's is " +
                    Hex32(crc));
      }
    }
    ReadHeader(cat, RecordAt(sizeof kMagic, summary_start, kOpHeader));
    bool have_stats = false;
    std::map<std::uint16_t, std::uint64_t> counts;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_at;
    std::uint64_t pos = summary_start;
    while (pos < footer_at) {
      Cursor c = RecordAt(pos, footer_at, 0);
      switch (c.op) {
        case kOpSchema:
          AddSchema(cat, c);
          break;
        case kOpChannel:
          AddChannel(cat, c);
          break;
        case kOpStatistics: {
          have_stats = true;
          cat.info.message_count = c.U64("message_count");
          c.U16("schema_count");
          c.U32("channel_count");
          c.U32("attachment_count");
          c.U32("metadata_count");
          cat.info.chunk_count = c.U32("chunk_count");
          cat.info.start_time = c.U64("message_start_time");
          cat.info.end_time = c.U64("message_end_time");
          Cursor m = c.Sub(c.U32("channel_message_counts"), "channel_message_counts");
          while (m.pos < m.n) {
            const std::uint16_t id = m.U16("channel_message_counts");
            counts[id] = m.U64("channel_message_counts");
          }
          break;
        }
        case kOpChunkIndex: {
          Block b{};
          b.chunk = true;
          b.start = c.U64("message_start_time");
          b.end = c.U64("message_end_time");
          b.offset = c.U64("chunk_start_offset");
          c.U64("chunk_length");
          c.Sub(c.U32("message_index_offsets"), "message_index_offsets");
          c.U64("message_index_length");
          const std::string compression = c.Str("compression");
          cat.info.compressions.insert(compression.empty() ? "none" : compression);
          if (b.offset >= summary_start)
            c.Bad("chunk_start_offset " + std::to_string(b.offset) + " is not in the data section");
          cat.blocks.push_back(b);
          break;
        }
        case kOpMetadataIndex: {
          const std::uint64_t at = c.U64("offset");
          const std::uint64_t len = c.U64("length");
          metadata_at.emplace_back(at, len);
          break;
        }
        default:
          break;  // SummaryOffset, AttachmentIndex, unknown: skipped
      }
      pos += kRecordHeaderSize + c.n;
    }
    if (!have_stats || (cat.info.message_count > 0 && cat.blocks.empty())) return;  // scan instead
    if (!have_stats || cat.info.chunk_count == 0) cat.info.chunk_count = cat.blocks.size();
    for (auto& [id, ch] : cat.channels) {
      const auto it = counts.find(id);
      ch.message_count = it == counts.end() ? 0 : it->second;
    }
    for (const auto& [at, len] : metadata_at) {
      (void)len;
      AddMetadata(cat, RecordAt(at, summary_start, kOpMetadata));
    }
    cat.info.summary = true;
    Finish(cat);
  }

  // Reads the records from byte 8 up to `limit`. truncated: the file has no valid footer, and the
  // scan stops (without an error) at the first record that does not fit.
  void Scan(Catalog& cat, std::uint64_t limit, bool truncated) {
    const std::uint8_t* d = file_.data();
    const std::uint64_t size = file_.size();
    cat.info.truncated = truncated;
    std::vector<std::uint8_t> buf;
    bool any = false, first = true;
    Block* loose = nullptr;
    std::uint64_t pos = sizeof kMagic;
    std::string note;
    while (true) {
      if (pos >= limit) {
        if (truncated) note = path_ + ": the file ends at byte " + std::to_string(pos) + ", after a complete record";
        break;
      }
      if (limit - pos < kRecordHeaderSize) {
        if (!truncated)
          throw Error(path_ + ": the data section ends inside a record header at byte " + std::to_string(pos));
        note = path_ + ": the file ends " + std::to_string(limit - pos) +
               " bytes into the header of the record at byte " + std::to_string(pos);
        break;
      }
      const std::uint8_t op = d[pos];
      const std::uint64_t len = GetU64(d + pos + 1);
      if (len > limit - pos - kRecordHeaderSize) {
        std::string what = path_ + ": " + OpName(op) + " record at byte " + std::to_string(pos) + " claims " +
                           std::to_string(len) + " bytes, past the end of the " +
                           (truncated ? "file (" + std::to_string(size) + " bytes)"
                                      : "data section (byte " + std::to_string(limit) + ")");
        if (!truncated) throw Error(what);
        note = std::move(what);
        break;
      }
      Cursor c{&path_, op, pos, kNoChunk, d + pos + kRecordHeaderSize, len};
      if (first && op != kOpHeader) {
        throw Error(path_ + ": the first record (at byte 8) is " + OpName(op) + ", not a Header");
      }
      first = false;
      if (op != kOpMessage && op != kOpSchema && op != kOpChannel) loose = nullptr;
      bool done = false;
      switch (op) {
        case kOpHeader:
          ReadHeader(cat, c);
          break;
        case kOpSchema:
          AddSchema(cat, c);
          break;
        case kOpChannel:
          AddChannel(cat, c);
          break;
        case kOpMessage: {
          const MessageRef m = ParseMessage(c);
          CountMessage(cat, m, any);
          if (loose == nullptr) {
            cat.blocks.push_back({m.log_time, m.log_time, pos, 0, false});
            loose = &cat.blocks.back();
          }
          loose->start = std::min(loose->start, m.log_time);
          loose->end = std::max(loose->end, m.log_time);
          loose->span_end = pos + kRecordHeaderSize + len;
          break;
        }
        case kOpChunk: {
          const ChunkRec chunk = ParseChunk(c);
          const std::uint8_t* records = Decompress(path_, pos, chunk, buf);
          bool chunk_any = false;
          Block b{0, 0, pos, 0, true};
          ForEachRecord(records, chunk.uncompressed_size, pos, [&](Cursor r) {
            if (r.op == kOpSchema) AddSchema(cat, r);
            if (r.op == kOpChannel) AddChannel(cat, r);
            if (r.op == kOpMessage) {
              const MessageRef m = ParseMessage(r);
              CountMessage(cat, m, any);
              b.start = chunk_any ? std::min(b.start, m.log_time) : m.log_time;
              b.end = chunk_any ? std::max(b.end, m.log_time) : m.log_time;
              chunk_any = true;
            }
          });
          cat.info.chunk_count++;
          cat.info.compressions.insert(chunk.compression.empty() ? "none" : chunk.compression);
          if (chunk_any) cat.blocks.push_back(b);
          break;
        }
        case kOpMetadata:
          AddMetadata(cat, c);
          break;
        case kOpDataEnd:
        case kOpFooter:
          done = true;
          if (truncated) {
            note = path_ + ": no valid footer; the data section is complete (" + OpName(op) + " at byte " +
                   std::to_string(pos) + ")";
          }
          break;
        default:
          break;  // indexes, attachments, unknown opcodes: skipped
      }
      if (done) break;
      pos += kRecordHeaderSize + len;
    }
    if (truncated) cat.info.truncation_note = note;
    Finish(cat);
  }

  void Finish(Catalog& cat) const {
    for (auto& [id, ch] : cat.channels) {
      const auto it = cat.schemas.find(ch.schema_id);
      if (it != cat.schemas.end()) {
        ch.schema_name = it->second.name;
        ch.schema_encoding = it->second.encoding;
        ch.schema_data = it->second.data;
      }
      cat.info.channels.push_back(ch);
    }
  }

  const std::string& path_;
  const FileMap& file_;
};

}  // namespace

FileInfo ReadInfo(const std::string& path) {
  const FileMap file(path);
  return Parser(path, file).Read().info;
}

struct MessageReader::Impl {
  std::string path;
  FileMap file;
  Parser parser;
  Catalog cat;
  std::size_t next_block = 0;

  struct Loaded {
    std::uint64_t order;  // the block's offset in the file: ties in log_time go by file order
    std::vector<std::uint8_t> buf;
    std::vector<MessageRef> messages;  // sorted by log_time, stable
    std::size_t next = 0;
  };
  std::vector<std::unique_ptr<Loaded>> loaded;
  struct Later {
    bool operator()(const Loaded* a, const Loaded* b) const {
      const std::uint64_t ta = a->messages[a->next].log_time, tb = b->messages[b->next].log_time;
      if (ta != tb) return ta > tb;
      return a->order > b->order;
    }
  };
  std::priority_queue<Loaded*, std::vector<Loaded*>, Later> heap;

  explicit Impl(const std::string& p) : path(p), file(path), parser(path, file), cat(parser.Read()) {
    std::stable_sort(cat.blocks.begin(), cat.blocks.end(), [](const Block& a, const Block& b) {
      return a.start != b.start ? a.start < b.start : a.offset < b.offset;
    });
  }

  void Load(const Block& b) {
    auto l = std::make_unique<Loaded>();
    l->order = b.offset;
    parser.LoadBlock(b, l->buf, l->messages);
    if (l->messages.empty()) return;
    std::stable_sort(l->messages.begin(), l->messages.end(),
                     [](const MessageRef& x, const MessageRef& y) { return x.log_time < y.log_time; });
    heap.push(l.get());
    loaded.push_back(std::move(l));
  }
};

MessageReader::MessageReader(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}
MessageReader::~MessageReader() = default;

const FileInfo& MessageReader::info() const { return impl_->cat.info; }

bool MessageReader::Next(Message& out) {
  Impl& r = *impl_;
  // Load every block that may hold a message earlier than the earliest loaded one.
  while (r.next_block < r.cat.blocks.size() &&
         (r.heap.empty() || r.cat.blocks[r.next_block].start <= r.heap.top()->messages[r.heap.top()->next].log_time)) {
    r.Load(r.cat.blocks[r.next_block++]);
  }
  if (r.heap.empty()) return false;
  Impl::Loaded* l = r.heap.top();
  r.heap.pop();
  const MessageRef& m = l->messages[l->next++];
  out.channel_id = m.channel_id;
  out.sequence = m.sequence;
  out.log_time = m.log_time;
  out.publish_time = m.publish_time;
  out.data.assign(m.data, m.data + m.size);
  if (l->next < l->messages.size()) {
    r.heap.push(l);
  } else {
    // Exhausted: free its buffers.
    const auto it = std::find_if(r.loaded.begin(), r.loaded.end(), [l](const auto& p) { return p.get() == l; });
    if (it != r.loaded.end()) r.loaded.erase(it);
  }
  return true;
}

}  // namespace rsoi::mcap
