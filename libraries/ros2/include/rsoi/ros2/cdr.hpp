#pragma once
/// @file
/// OMG CDR as ROS 2 puts it on the wire (rmw_cyclonedds `Serialization.cpp`, XCDR1 / "CDR_Legacy"):
/// a 4-byte encapsulation header `00 01 00 00` (little-endian), then the fields in declaration
/// order, each primitive aligned to its own size (8 at most) counted from the byte after the
/// header; strings as a uint32 length that includes the NUL, the bytes and the NUL; sequences as
/// a uint32 count and the elements; fixed arrays without a prefix.
///
/// The reader is for bytes from outside the process: every length is checked against the bytes
/// that remain before anything is allocated, and a violation throws CdrError naming the offset.

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace rsoi::ros2 {

static_assert(std::endian::native == std::endian::little, "the CDR writer assumes a little-endian host");

class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Appends CDR to a byte buffer the caller owns and reuses (Start() keeps its capacity).
class CdrWriter {
 public:
  explicit CdrWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  /// Clears the buffer and writes the little-endian encapsulation header.
  void Start() {
    out_.resize(4);
    out_[0] = 0x00;
    out_[1] = 0x01;  // CDR_LE
    out_[2] = 0x00;
    out_[3] = 0x00;
  }

  template <class T>
  requires std::is_arithmetic_v<T>
  void Put(T v) {
    Align(sizeof(T));
    Raw(&v, sizeof(T));
  }
  void PutBool(bool v) { Put<std::uint8_t>(v ? 1 : 0); }
  void PutString(std::string_view s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    Raw(s.data(), s.size());
    out_.push_back(0);
  }
  /// A sequence's count; the caller writes the elements.
  void PutCount(std::size_t n) { Put<std::uint32_t>(static_cast<std::uint32_t>(n)); }
  /// A sequence of primitives (count, then the elements, aligned once).
  template <class T>
  requires std::is_arithmetic_v<T>
  void PutSequence(const T* data, std::size_t n) {
    PutCount(n);
    if (n == 0) return;
    Align(sizeof(T));
    Raw(data, n * sizeof(T));
  }
  /// A fixed array of primitives (no count).
  template <class T>
  requires std::is_arithmetic_v<T>
  void PutArray(const T* data, std::size_t n) {
    if (n == 0) return;
    Align(sizeof(T));
    Raw(data, n * sizeof(T));
  }
  /// Reserves n bytes of a sequence<octet> and returns where to write them (the count is
  /// written). The pointer is valid until the next write.
  std::uint8_t* PutOctets(std::size_t n) {
    PutCount(n);
    const std::size_t at = out_.size();
    out_.resize(at + n);
    return out_.data() + at;
  }

  std::size_t size() const { return out_.size(); }

 private:
  void Align(std::size_t n) {
    const std::size_t pos = out_.size() - 4;
    const std::size_t pad = (n - pos % n) % n;
    out_.resize(out_.size() + pad, std::uint8_t{0});
  }
  void Raw(const void* p, std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    std::memcpy(out_.data() + at, p, n);
  }
  std::vector<std::uint8_t>& out_;
};

/// Reads CDR written by any ROS 2 implementation (either byte order), bounds-checked.
class CdrReader {
 public:
  /// Reads and checks the encapsulation header (CDR_BE 00 00, CDR_LE 00 01; options ignored).
  CdrReader(const std::uint8_t* data, std::size_t size);

  template <class T>
  requires std::is_arithmetic_v<T> T Get() {
    Align(sizeof(T));
    Need(sizeof(T), "a value");
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (swap_ && sizeof(T) > 1) v = Swap(v);
    return v;
  }
  bool GetBool() { return Get<std::uint8_t>() != 0; }
  std::string GetString();
  void GetString(std::string& out);
  /// A sequence's count, checked against the bytes that remain (each element needs at least
  /// min_element_size bytes).
  std::size_t GetCount(std::size_t min_element_size);
  template <class T>
  requires std::is_arithmetic_v<T>
  void GetSequence(std::vector<T>& out) {
    const std::size_t n = GetCount(sizeof(T));
    out.resize(n);
    GetArray(out.data(), n);
  }
  template <class T>
  requires std::is_arithmetic_v<T>
  void GetArray(T* out, std::size_t n) {
    if (n == 0) return;
    Align(sizeof(T));
    Need(n * sizeof(T), "an array");
    std::memcpy(out, data_ + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    if (swap_ && sizeof(T) > 1) {
      for (std::size_t i = 0; i < n; ++i) out[i] = Swap(out[i]);
    }
  }
  /// A sequence<octet>: returns where its bytes are (inside the reader's buffer) and its count.
  const std::uint8_t* GetOctets(std::size_t& n);

  std::size_t offset() const { return pos_ + 4; }
  std::size_t remaining() const { return size_ - pos_; }
  bool big_endian() const { return swap_; }

 private:
  template <class T>
  static T Swap(T v) {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                 std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U u;
    std::memcpy(&u, &v, sizeof(T));
    if constexpr (sizeof(T) == 2) {
      u = __builtin_bswap16(u);
    } else if constexpr (sizeof(T) == 4) {
      u = __builtin_bswap32(u);
    } else {
      u = __builtin_bswap64(u);
    }
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }
  void Align(std::size_t n);
  void Need(std::size_t n, const char* what) const;

  const std::uint8_t* data_;  // after the encapsulation header
  std::size_t size_;
  std::size_t pos_ = 0;
  bool swap_ = false;
};

}  // namespace rsoi::ros2
