// Internal: MCAP constants and little-endian encoding helpers shared by the writer and the reader.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace rsoi::mcap::detail {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kOpHeader = 0x01,
  kOpFooter = 0x02,
  kOpSchema = 0x03,
  kOpChannel = 0x04,
  kOpMessage = 0x05,
  kOpChunk = 0x06,
  kOpMessageIndex = 0x07,
  kOpChunkIndex = 0x08,
  kOpAttachment = 0x09,
  kOpAttachmentIndex = 0x0A,
  kOpStatistics = 0x0B,
  kOpMetadata = 0x0C,
  kOpMetadataIndex = 0x0D,
  kOpSummaryOffset = 0x0E,
  kOpDataEnd = 0x0F,
};

inline constexpr std::size_t kRecordHeaderSize = 9;                                       // opcode u8, length u64
inline constexpr std::size_t kFooterContentSize = 8 + 8 + 4;                              // two u64 and a u32
inline constexpr std::size_t kFooterRecordSize = kRecordHeaderSize + kFooterContentSize;  // 29
inline constexpr std::size_t kMessageFixedSize = 2 + 4 + 8 + 8;                           // before the data

const char* OpName(std::uint8_t op);

inline std::uint32_t Crc32(std::uint32_t crc, const std::uint8_t* data, std::size_t size) {
  // zlib's crc32 takes a uInt length: feed it in pieces.
  while (size > 0) {
    const auto piece = static_cast<uInt>(size > (1u << 30) ? (1u << 30) : size);
    crc = static_cast<std::uint32_t>(crc32(crc, data, piece));
    data += piece;
    size -= piece;
  }
  return crc;
}

// ---- appending to a byte buffer (its capacity is kept across clear()) --------------------------

inline void PutU8(std::vector<std::uint8_t>& b, std::uint8_t v) { b.push_back(v); }
inline void PutU16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void PutU32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void PutU64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void PutBytes(std::vector<std::uint8_t>& b, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  b.insert(b.end(), p, p + size);
}
inline void PutString(std::vector<std::uint8_t>& b, std::string_view s) {
  PutU32(b, static_cast<std::uint32_t>(s.size()));
  PutBytes(b, s.data(), s.size());
}
inline void PutStringMap(std::vector<std::uint8_t>& b, const std::map<std::string, std::string>& m) {
  std::size_t bytes = 0;
  for (const auto& [k, v] : m) bytes += 8 + k.size() + v.size();
  PutU32(b, static_cast<std::uint32_t>(bytes));
  for (const auto& [k, v] : m) {
    PutString(b, k);
    PutString(b, v);
  }
}
inline void SetU64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
// Starts a record: opcode and a length placeholder; EndRecord fills the length in.
inline std::size_t BeginRecord(std::vector<std::uint8_t>& b, std::uint8_t op) {
  PutU8(b, op);
  const std::size_t at = b.size();
  PutU64(b, 0);
  return at;
}
inline void EndRecord(std::vector<std::uint8_t>& b, std::size_t length_at) {
  SetU64(b, length_at, b.size() - length_at - 8);
}

inline std::uint16_t GetU16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline std::uint32_t GetU32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline std::uint64_t GetU64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

}  // namespace rsoi::mcap::detail
