#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "rsoi/mcap/mcap.hpp"

namespace {

// Counts the operator new calls while counting is on (WriteAllocatesPerChunkNotPerMessage).
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};

}  // namespace

[[gnu::noinline]] void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// Not inlined: GCC would see free() of a new-ed pointer and warn (-Wmismatched-new-delete).
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's buffer), or they would pair the sanitizer's new with this delete.
[[gnu::noinline]] void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
[[gnu::noinline]] void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace {

namespace fs = std::filesystem;
using rsoi::mcap::Compression;
using rsoi::mcap::Error;
using rsoi::mcap::FileInfo;
using rsoi::mcap::Message;
using rsoi::mcap::MessageReader;
using rsoi::mcap::ReadInfo;
using rsoi::mcap::Writer;
using rsoi::mcap::WriterOptions;

// A directory of this test's own (pid and test name), removed afterwards.
class McapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(t->test_suite_name()) + "_" + t->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::temp_directory_path() / ("rsoi_mcap_test_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::vector<std::uint8_t> Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void Spit(const std::string& path, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}
std::uint64_t U64At(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}
void SetU64At(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
// Where the first Chunk record starts.
std::size_t FirstChunk(const std::vector<std::uint8_t>& b) {
  std::size_t at = 8;
  while (b.at(at) != 0x06) at += 9 + static_cast<std::size_t>(U64At(b, at + 1));
  return at;
}

struct Written {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time, publish_time;
  std::vector<std::uint8_t> data;
};

// Three channels (one without a schema), times out of order across and within channels, ties.
std::vector<Written> MakeMessages(int n) {
  std::vector<Written> out;
  for (int i = 0; i < n; ++i) {
    const auto ch = static_cast<std::uint16_t>(1 + i % 3);
    const std::uint64_t t =
        1'000'000'000ull + static_cast<std::uint64_t>((i * 7919) % 97) * 1000ull + (ch == 2 ? 0u : 500u);
    std::vector<std::uint8_t> data(static_cast<std::size_t>(5 + (i * 13) % 40));
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<std::uint8_t>(i + k);
    out.push_back({ch, static_cast<std::uint32_t>(i), t, t + 7, std::move(data)});
  }
  return out;
}

WriterOptions Options(Compression c, std::uint64_t chunk_size) {
  WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  o.library = "rsoi_mcap_test";
  return o;
}

void WriteFile(const std::string& path, const std::vector<Written>& messages, const WriterOptions& options) {
  Writer w;
  w.Open(path, options);
  const auto s1 = w.AddSchema("geometry_msgs/msg/WrenchStamped", "ros2msg", "std_msgs/Header header\n");
  const auto s2 = w.AddSchema("std_msgs/msg/String", "ros2msg", "string data\n");
  EXPECT_EQ(s1, 1);
  EXPECT_EQ(s2, 2);
  EXPECT_EQ(w.AddChannel(s1, "/PSM1/measured_cf", "cdr", {{"offered_qos_profiles", ""}}), 1);
  EXPECT_EQ(w.AddChannel(s2, "/chatter", "cdr", {}), 2);
  EXPECT_EQ(w.AddChannel(0, "/raw", "application/octet-stream", {{"a", "1"}, {"b", "2"}}), 3);
  w.AddMetadata("rosbag2", {{"serialized_metadata", "version: 5\n"}});
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto& m = messages[i];
    w.Write(m.channel, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
    if (i == messages.size() / 2) w.AddMetadata("halfway", {});
  }
  EXPECT_EQ(w.message_count(), messages.size());
  w.Close();
  EXPECT_FALSE(w.is_open());
  EXPECT_EQ(w.bytes_written(), fs::file_size(path));
}

// The messages a reader must return: by log_time, ties in write (= file) order.
std::vector<Written> Sorted(std::vector<Written> m) {
  std::stable_sort(m.begin(), m.end(), [](const Written& a, const Written& b) { return a.log_time < b.log_time; });
  return m;
}

std::vector<Message> ReadAll(const std::string& path, FileInfo* info = nullptr) {
  MessageReader r(path);
  if (info != nullptr) *info = r.info();
  std::vector<Message> out;
  Message m;
  while (r.Next(m)) out.push_back(m);
  return out;
}

void ExpectSame(const std::vector<Written>& want, const std::vector<Message>& got) {
  ASSERT_EQ(want.size(), got.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(want[i].channel, got[i].channel_id) << i;
    EXPECT_EQ(want[i].sequence, got[i].sequence) << i;
    EXPECT_EQ(want[i].log_time, got[i].log_time) << i;
    EXPECT_EQ(want[i].publish_time, got[i].publish_time) << i;
    EXPECT_EQ(want[i].data, got[i].data) << i;
  }
}

TEST(McapCompression, ParseAndToString) {
  EXPECT_EQ(rsoi::mcap::ParseCompression("none"), Compression::kNone);
  EXPECT_EQ(rsoi::mcap::ParseCompression("lz4"), Compression::kLz4);
  EXPECT_EQ(rsoi::mcap::ParseCompression("zstd"), Compression::kZstd);
  EXPECT_EQ(rsoi::mcap::ToString(Compression::kLz4), "lz4");
  try {
    rsoi::mcap::ParseCompression("gzip");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown MCAP compression \"gzip\" (valid: none, lz4, zstd)");
  }
}

class McapRoundTrip : public McapTest, public ::testing::WithParamInterface<Compression> {};

TEST_P(McapRoundTrip, SeveralChannelsChunkRolloverOutOfOrderMetadata) {
  const std::string path = Path("rt.mcap");
  const auto messages = MakeMessages(600);
  WriteFile(path, messages, Options(GetParam(), 2048));

  const FileInfo info = ReadInfo(path);
  EXPECT_TRUE(info.summary);
  EXPECT_FALSE(info.truncated);
  EXPECT_EQ(info.profile, "ros2");
  EXPECT_EQ(info.library, "rsoi_mcap_test");
  EXPECT_EQ(info.message_count, 600u);
  EXPECT_GT(info.chunk_count, 5u);
  EXPECT_EQ(info.file_size, fs::file_size(path));
  EXPECT_EQ(info.compressions, std::set<std::string>{std::string(rsoi::mcap::ToString(GetParam()))});
  EXPECT_EQ(info.start_time, 1'000'000'000ull);
  EXPECT_EQ(info.end_time, 1'000'000'000ull + 96'000 + 500);
  ASSERT_EQ(info.channels.size(), 3u);
  EXPECT_EQ(info.channels[0].topic, "/PSM1/measured_cf");
  EXPECT_EQ(info.channels[0].schema_name, "geometry_msgs/msg/WrenchStamped");
  EXPECT_EQ(info.channels[0].schema_encoding, "ros2msg");
  EXPECT_EQ(info.channels[0].schema_data, "std_msgs/Header header\n");
  EXPECT_EQ(info.channels[0].message_encoding, "cdr");
  EXPECT_EQ(info.channels[0].metadata, (std::map<std::string, std::string>{{"offered_qos_profiles", ""}}));
  EXPECT_EQ(info.channels[2].schema_id, 0);
  EXPECT_EQ(info.channels[2].schema_name, "");
  EXPECT_EQ(info.channels[2].metadata.size(), 2u);
  for (const auto& ch : info.channels) EXPECT_EQ(ch.message_count, 200u) << ch.topic;
  ASSERT_EQ(info.metadata.size(), 2u);
  EXPECT_EQ(info.metadata[0].first, "rosbag2");
  EXPECT_EQ(info.metadata[0].second.at("serialized_metadata"), "version: 5\n");
  EXPECT_EQ(info.metadata[1].first, "halfway");

  FileInfo reader_info;
  ExpectSame(Sorted(messages), ReadAll(path, &reader_info));
  EXPECT_TRUE(reader_info.summary);

  // The same file without its footer: scanned, same content.
  auto bytes = Slurp(path);
  const std::string cut = Path("cut.mcap");
  Spit(cut, bytes, bytes.size() - 1);
  const FileInfo scanned = ReadInfo(cut);
  EXPECT_FALSE(scanned.summary);
  EXPECT_TRUE(scanned.truncated);
  EXPECT_EQ(scanned.message_count, 600u);
  EXPECT_EQ(scanned.chunk_count, info.chunk_count);
  EXPECT_EQ(scanned.start_time, info.start_time);
  EXPECT_EQ(scanned.end_time, info.end_time);
  EXPECT_EQ(scanned.metadata, info.metadata);
  ASSERT_EQ(scanned.channels.size(), 3u);
  EXPECT_EQ(scanned.channels[1].schema_name, "std_msgs/msg/String");
  EXPECT_EQ(scanned.channels[1].message_count, 200u);
  EXPECT_NE(scanned.truncation_note.find("the data section is complete"), std::string::npos) << scanned.truncation_note;
  ExpectSame(Sorted(messages), ReadAll(cut));
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kLz4, Compression::kZstd),
                         [](const auto& p) { return std::string(rsoi::mcap::ToString(p.param)); });

TEST_F(McapTest, EmptyFile) {
  const std::string path = Path("empty.mcap");
  {
    Writer w;
    w.Open(path, {});
  }  // the destructor closes
  const FileInfo info = ReadInfo(path);
  EXPECT_TRUE(info.summary);
  EXPECT_EQ(info.message_count, 0u);
  EXPECT_EQ(info.library, "rsoi_mcap");
  EXPECT_TRUE(ReadAll(path).empty());
}

TEST_F(McapTest, EveryPrefixReadsAsTruncated) {
  const std::string path = Path("full.mcap");
  const auto messages = MakeMessages(120);
  WriteFile(path, messages, Options(Compression::kZstd, 600));
  const auto bytes = Slurp(path);
  const std::string cut = Path("cut.mcap");
  std::uint64_t last = messages.size();
  std::set<std::uint64_t> counts;
  Spit(cut, bytes, bytes.size());
  for (std::size_t n = bytes.size() - 1; n + 1 > 0; --n) {  // shortened in place, byte by byte: fast
    fs::resize_file(cut, n);
    FileInfo info;
    std::vector<Message> got;
    ASSERT_NO_THROW(got = ReadAll(cut, &info)) << n;
    ASSERT_TRUE(info.truncated) << n;
    EXPECT_FALSE(info.truncation_note.empty()) << n;
    EXPECT_EQ(info.file_size, n);
    ASSERT_EQ(got.size(), info.message_count) << n;
    ASSERT_LE(info.message_count, last) << n;
    last = info.message_count;
    counts.insert(last);
    // The complete chunks' messages are the first ones written.
    ExpectSame(Sorted({messages.begin(), messages.begin() + static_cast<std::ptrdiff_t>(last)}), got);
    ASSERT_NO_THROW(ReadInfo(cut)) << n;
  }
  EXPECT_EQ(last, 0u);
  EXPECT_EQ(*counts.rbegin(), messages.size());  // with the footer cut off, every message
  EXPECT_GT(counts.size(), 5u);                  // then fewer, chunk by chunk
}

// Found by the mcap fuzz target (tests/fuzz/corpus/mcap/regress_zstd_chunk_claims_1gib): a
// chunk of a few bytes claiming an uncompressed_size near the 1 GiB limit had that much allocated
// and zeroed before decompression failed (16 s under ASan). The size is checked against what the
// compressed data can hold first.
TEST_F(McapTest, AChunkClaimingMoreThanItsDataHoldsIsRefusedBeforeAllocating) {
  for (const auto compression : {Compression::kZstd, Compression::kLz4}) {
    const std::string path = Path("claims.mcap");
    WriteFile(path, MakeMessages(5), Options(compression, 1 << 20));
    auto bytes = Slurp(path);
    const std::size_t chunk = FirstChunk(bytes);
    const std::size_t usize_at = chunk + 1 + 8 + 8 + 8;  // opcode, length, start and end times
    const std::uint64_t real = U64At(bytes, usize_at);
    const std::uint64_t claim = std::uint64_t{1} << 29;
    for (std::size_t i = 0; i < 8; ++i) bytes[usize_at + i] = static_cast<std::uint8_t>((claim >> (8 * i)) & 0xff);
    Spit(path, bytes, bytes.size());
    const std::string where = path + ": chunk at byte " + std::to_string(chunk) + ": ";
    try {
      ReadAll(path);
      FAIL() << "no error";
    } catch (const Error& e) {
      if (compression == Compression::kZstd) {
        EXPECT_EQ(e.what(), where + "zstd data decompresses to " + std::to_string(real) +
                                " bytes, uncompressed_size says 536870912");
      } else {
        EXPECT_EQ(std::string(e.what()).substr(0, where.size() + 36), where + "uncompressed_size 536870912 is more ")
            << e.what();
      }
    }
  }
}

TEST_F(McapTest, FlippedByteInAChunkIsACrcError) {
  const std::string path = Path("crc.mcap");
  WriteFile(path, MakeMessages(50), Options(Compression::kNone, 1 << 20));
  auto bytes = Slurp(path);
  const std::size_t chunk = FirstChunk(bytes);
  const std::size_t chunk_end = chunk + 9 + static_cast<std::size_t>(U64At(bytes, chunk + 1));
  bytes[chunk_end - 3] ^= 0x40;  // in the last message's data
  Spit(path, bytes, bytes.size());
  const std::string want = path + ": chunk at byte " + std::to_string(chunk) + ": CRC mismatch";
  try {
    ReadAll(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, want.size()), want) << e.what();
  }
  // Scanned (no footer): ReadInfo checks it too.
  Spit(path, bytes, bytes.size() - 4);
  try {
    ReadInfo(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, want.size()), want) << e.what();
  }
}

TEST_F(McapTest, FlippedByteInACompressedChunkIsAnError) {
  for (const auto c : {Compression::kLz4, Compression::kZstd}) {
    const std::string path = Path("crc.mcap");
    const auto messages = MakeMessages(50);
    const auto want = Sorted(messages);
    WriteFile(path, messages, Options(c, 1 << 20));
    auto bytes = Slurp(path);
    const std::size_t chunk = FirstChunk(bytes);
    const std::size_t chunk_end = chunk + 9 + static_cast<std::size_t>(U64At(bytes, chunk + 1));
    int errors = 0, unchanged = 0;
    for (std::size_t at = chunk + 60; at < chunk_end; at += 17) {
      auto bad = bytes;
      bad[at] ^= 0x10;
      Spit(path, bad, bad.size());
      // An Error, or (a flip the decompressor does not see, e.g. in an unused bit) the same messages.
      try {
        const auto got = ReadAll(path);
        ExpectSame(want, got);
        ++unchanged;
      } catch (const Error&) {
        ++errors;
      }
    }
    EXPECT_GT(errors, 10 * unchanged) << rsoi::mcap::ToString(c);
  }
}

// Hostile input: every byte of a file flipped in turn (each bit pattern 0xFF), then read in full.
// Each read must succeed or throw rsoi::mcap::Error: nothing else (no bad_alloc, no crash).
TEST_F(McapTest, EveryFlippedByteReadsOrThrowsError) {
  for (const auto c : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    const std::string path = Path("good.mcap");
    WriteFile(path, MakeMessages(12), Options(c, 300));
    const auto bytes = Slurp(path);
    const std::string bad = Path("bad.mcap");
    Spit(bad, bytes, bytes.size());
    std::fstream patch(bad, std::ios::in | std::ios::out | std::ios::binary);  // patched in place: fast
    int errors = 0;
    for (std::size_t at = 0; at < bytes.size(); ++at) {
      const auto put = [&](std::size_t i, std::uint8_t v) {
        patch.seekp(static_cast<std::streamoff>(i));
        patch.put(static_cast<char>(v));
        patch.flush();
      };
      if (at > 0) put(at - 1, bytes[at - 1]);
      put(at, static_cast<std::uint8_t>(bytes[at] ^ 0xFF));
      try {
        ReadInfo(bad);
        ReadAll(bad);
      } catch (const Error&) {
        ++errors;
      } catch (const std::exception& e) {
        ADD_FAILURE() << rsoi::mcap::ToString(c) << " byte " << at << ": not an rsoi::mcap::Error: " << e.what();
      }
    }
    EXPECT_GT(errors, 0);
  }
}

TEST_F(McapTest, HugeRecordLengthIsRefused) {
  const std::string path = Path("huge.mcap");
  WriteFile(path, MakeMessages(10), Options(Compression::kZstd, 1 << 20));
  auto bytes = Slurp(path);
  const std::size_t chunk = FirstChunk(bytes);
  SetU64At(bytes, chunk + 1, std::uint64_t{1} << 63);
  Spit(path, bytes, bytes.size());
  const std::string want = path + ": Chunk record at byte " + std::to_string(chunk) +
                           " claims 9223372036854775808 bytes, past the end of the file (" +
                           std::to_string(bytes.size()) + " bytes)";
  try {
    ReadAll(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), want);
  }
  // Without a footer the same record ends the scan: reported as truncation.
  Spit(path, bytes, bytes.size() - 1);
  const FileInfo info = ReadInfo(path);
  EXPECT_TRUE(info.truncated);
  EXPECT_EQ(info.message_count, 0u);
  EXPECT_EQ(info.truncation_note, path + ": Chunk record at byte " + std::to_string(chunk) +
                                      " claims 9223372036854775808 bytes, past the end of the file (" +
                                      std::to_string(bytes.size() - 1) + " bytes)");
}

TEST_F(McapTest, HugeUncompressedSizeIsRefused) {
  const std::string path = Path("huge.mcap");
  WriteFile(path, MakeMessages(10), Options(Compression::kLz4, 1 << 20));
  auto bytes = Slurp(path);
  const std::size_t chunk = FirstChunk(bytes);
  SetU64At(bytes, chunk + 9 + 16, std::uint64_t{1} << 40);
  Spit(path, bytes, bytes.size());
  try {
    ReadAll(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), path + ": chunk at byte " + std::to_string(chunk) +
                            ": uncompressed_size 1099511627776 exceeds the reader's limit of 1 GiB (1073741824 bytes)");
  }
}

TEST_F(McapTest, UnknownOpcodesAreSkipped) {
  const std::string path = Path("unknown.mcap");
  const auto messages = MakeMessages(30);
  WriteFile(path, messages, Options(Compression::kZstd, 400));
  auto bytes = Slurp(path);
  const std::size_t at = FirstChunk(bytes);
  const std::vector<std::uint8_t> record = {0x80, 3, 0, 0, 0, 0, 0, 0, 0, 'a', 'b', 'c'};
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), record.begin(), record.end());
  Spit(path, bytes, bytes.size() - 8);  // the summary's offsets are off now: read by scanning
  FileInfo info;
  ExpectSame(Sorted(messages), ReadAll(path, &info));
  EXPECT_TRUE(info.truncated);
}

TEST_F(McapTest, NotAnMcapFile) {
  const std::string path = Path("text.mcap");
  Spit(path, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'}, 11);
  try {
    ReadInfo(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), path + ": not an MCAP file (no MCAP magic at byte 0)");
  }
  try {
    ReadInfo(Path("missing.mcap"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), Path("missing.mcap") + ": cannot open: No such file or directory");
  }
}

TEST_F(McapTest, UnwritablePathNamesThePath) {
  const std::string path = Path("no/such/dir/x.mcap");
  Writer w;
  try {
    w.Open(path, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.what(), path + ": cannot create: No such file or directory");
  }
  EXPECT_FALSE(w.is_open());
  EXPECT_NO_THROW(w.Close());
}

TEST(McapWriter, DevFullThrowsAndStaysSafe) {
  auto w = std::make_unique<Writer>();
  try {
    w->Open("/dev/full", {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "/dev/full: write failed at byte 0: No space left on device");
  }
  EXPECT_FALSE(w->is_open());
  EXPECT_NO_THROW(w->Close());
  EXPECT_THROW(w->AddChannel(0, "/x", "cdr", {}), Error);
  std::uint8_t b = 0;
  try {
    w->Write(1, 0, 0, 0, &b, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(
        e.what(),
        "rsoi::mcap::Writer::Write: the writer failed earlier (/dev/full: write failed at byte 0: No space left "
        "on device)");
  }
  w.reset();
}

// A write error in the middle (the file size limit: EFBIG) leaves a readable prefix.
TEST_F(McapTest, WriteErrorLeavesAValidPrefix) {
  const std::string path = Path("limited.mcap");
  const auto messages = MakeMessages(3000);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit lim = old;
  lim.rlim_cur = 20000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  std::size_t written = 0;
  std::string error;
  {
    Writer w;
    w.Open(path, Options(Compression::kNone, 1500));
    const auto ch = w.AddChannel(0, "/raw", "x", {});
    try {
      for (const auto& m : messages) {
        w.Write(ch, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
        ++written;
      }
      w.Close();
    } catch (const Error& e) {
      error = e.what();
    }
    EXPECT_FALSE(w.is_open());
    EXPECT_NO_THROW(w.Close());
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(error.rfind(path + ": write failed at byte ", 0), 0u) << error;
  EXPECT_NE(error.find("File too large"), std::string::npos) << error;
  EXPECT_LE(fs::file_size(path), 20000u);
  FileInfo info;
  const auto got = ReadAll(path, &info);
  EXPECT_TRUE(info.truncated);
  EXPECT_GT(info.message_count, 100u);
  // The message whose Write() threw may be in the file: its chunk may have been written whole before
  // the write of its message indexes failed.
  EXPECT_LE(info.message_count, written + 1);
  std::vector<Written> want(messages.begin(), messages.begin() + static_cast<std::ptrdiff_t>(info.message_count));
  for (auto& m : want) m.channel = 1;
  ExpectSame(Sorted(want), got);
}

TEST_F(McapTest, EqualTimesKeepFileOrderAcrossChunks) {
  const std::string path = Path("ties.mcap");
  Writer w;
  w.Open(path, Options(Compression::kNone, 100));
  const auto a = w.AddChannel(0, "/a", "x", {});
  const auto b = w.AddChannel(0, "/b", "x", {});
  std::uint8_t d = 0;
  for (std::uint32_t i = 0; i < 40; ++i) w.Write(i % 2 ? a : b, i, 5 + (i % 3 == 0 ? 0u : 10u), 0, &d, 1);
  w.Close();
  const auto got = ReadAll(path);
  ASSERT_EQ(got.size(), 40u);
  std::vector<std::uint32_t> seq;
  for (const auto& m : got) seq.push_back(m.sequence);
  std::vector<std::uint32_t> want;
  for (std::uint32_t i = 0; i < 40; i += 3) want.push_back(i);
  for (std::uint32_t i = 0; i < 40; ++i)
    if (i % 3 != 0) want.push_back(i);
  EXPECT_EQ(seq, want);
}

TEST_F(McapTest, WriteAllocatesPerChunkNotPerMessage) {
  for (const auto c : {Compression::kNone, Compression::kLz4, Compression::kZstd}) {
    Writer w;
    w.Open(Path("alloc.mcap"), Options(c, 4096));
    const auto a = w.AddChannel(0, "/a", "x", {});
    const auto b = w.AddChannel(0, "/b", "x", {});
    std::uint8_t data[20] = {};
    std::uint64_t t = 0;
    for (int i = 0; i < 1000; ++i) {  // warm up
      t += 10;
      w.Write(i % 2 ? a : b, 0, t, t, data, sizeof data);
    }
    const std::uint64_t before = w.bytes_written();
    g_allocations = 0;
    g_count_allocations = true;
    for (int i = 0; i < 10000; ++i) {  // times going backwards: the message indexes get sorted
      t -= 3;
      w.Write(i % 2 ? a : b, 0, t, t, data, sizeof data);
    }
    g_count_allocations = false;
    const std::uint64_t chunks = (w.bytes_written() - before) / 1000 + 1;  // a generous bound on chunks written
    EXPECT_LT(g_allocations.load(), 10000 / 20) << rsoi::mcap::ToString(c);
    EXPECT_LT(g_allocations.load(), static_cast<long>(4 * chunks + 20)) << rsoi::mcap::ToString(c);
    w.Close();
  }
}

}  // namespace
