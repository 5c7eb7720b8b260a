#include "rsoi/ros2/cdr.hpp"

#include <string>

namespace rsoi::ros2 {

CdrReader::CdrReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
  if (size < 4) {
    throw CdrError("CDR: " + std::to_string(size) + " bytes, fewer than the 4-byte encapsulation header");
  }
  if (data[0] != 0x00 || data[1] > 0x01) {
    throw CdrError("CDR: encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) +
                   " is not plain CDR (expected 0,1 little-endian or 0,0 big-endian; XCDR2 is not used by ROS 2)");
  }
  swap_ = data[1] == 0x00;
  data_ = data + 4;
  size_ = size - 4;
}

void CdrReader::Align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  // Trailing padding may be absent at the very end; a value after it is checked by Need.
  pos_ = pos_ + pad <= size_ ? pos_ + pad : size_;
}

void CdrReader::Need(std::size_t n, const char* what) const {
  if (n > size_ - pos_) {
    throw CdrError("CDR: " + std::string(what) + " of " + std::to_string(n) + " bytes at offset " +
                   std::to_string(pos_ + 4) + " runs past the end (" + std::to_string(size_ - pos_) + " bytes remain)");
  }
}

std::size_t CdrReader::GetCount(std::size_t min_element_size) {
  const std::size_t at = pos_ + 4;
  const std::size_t n = Get<std::uint32_t>();
  if (min_element_size > 0 && n > (size_ - pos_) / min_element_size) {
    throw CdrError("CDR: a sequence at offset " + std::to_string(at) + " claims " + std::to_string(n) +
                   " elements, more than the " + std::to_string(size_ - pos_) + " remaining bytes can hold");
  }
  return n;
}

void CdrReader::GetString(std::string& out) {
  const std::size_t at = pos_ + 4;
  const std::size_t n = GetCount(1);
  if (n == 0) {  // some writers send 0 for the empty string
    out.clear();
    return;
  }
  Need(n, "a string");
  if (data_[pos_ + n - 1] != 0) {
    throw CdrError("CDR: the string at offset " + std::to_string(at) + " does not end in NUL");
  }
  out.assign(reinterpret_cast<const char*>(data_ + pos_), n - 1);
  pos_ += n;
}

std::string CdrReader::GetString() {
  std::string s;
  GetString(s);
  return s;
}

const std::uint8_t* CdrReader::GetOctets(std::size_t& n) {
  n = GetCount(1);
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

}  // namespace rsoi::ros2
