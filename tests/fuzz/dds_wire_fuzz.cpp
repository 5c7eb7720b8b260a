// Fuzz target: a DDS sample as another host sends it, through what an RSOI reader does with it:
// Cyclone's own CDR normalisation (dds_stream_normalize_data: lengths, sequence counts against
// the payload, byte order, XCDR1/XCDR2 headers), RSOI's check of the reads Cyclone will make
// (WireSampleProblem: Debian's Cyclone 0.10.2 reads past some XCDR2 samples its normaliser
// accepts, and aborts on others; transport/dds/wire_check.hpp), the reader's prepared read
// (WireType::PrepareRead: the SDK value's arrays sized from the check's counts and lent to the
// generated struct), Cyclone's deserialisation (dds_stream_read), WireType::FromPreparedWire and
// FinishRead into the SDK value, then the received-sample limits (image dimensions and stride, cloud points and
// per-point arrays). The first byte picks the wire type; bit 0 of the second byte the byte order, bit 1 XCDR2; the rest
// is the sample's CDR body. A sample Cyclone or the check refuses never reaches the read, as on a
// live reader; one that reaches it must be read within its bytes (checked, not only by ASan).
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "fuzz_support.hpp"
#include "transport/dds/wire_check.hpp"
#include "transport/dds/wire_types.hpp"
#include "transport/received_limits.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const auto& types = rsoi::framework::dds::WireTypes();
  const rsoi::framework::dds::WireType& t = types[data[0] % types.size()];
  const bool bswap = (data[1] & 1) != 0;
  const std::uint32_t xcdr = (data[1] & 2) != 0 ? std::uint32_t{2} : std::uint32_t{1};  // the XCDR version
  // Cyclone normalises in place, in a buffer aligned as a received one is.
  const std::size_t n = size - 2;
  std::vector<std::uint64_t> buf((n + 7) / 8 + 1, 0);
  std::memcpy(buf.data(), data + 2, n);
  char* bytes = reinterpret_cast<char*>(buf.data());
  std::uint32_t off = 0;
  if (dds_stream_normalize_data(bytes, &off, static_cast<std::uint32_t>(n), bswap, xcdr, t.descriptor->m_ops) ==
      nullptr) {
    return 0;
  }
  rsoi::framework::dds::SequenceCounts counts;
  if (rsoi::framework::dds::WireSampleProblem(t.descriptor->m_ops, reinterpret_cast<const unsigned char*>(bytes),
                                              static_cast<std::uint32_t>(n), xcdr, &counts) != nullptr) {
    return 0;
  }
  void* wire = std::calloc(1, t.descriptor->m_size);
  const std::unique_ptr<void, void (*)(void*) noexcept> value(t.ops->create(), t.ops->destroy);
  t.PrepareRead(wire, value.get(), counts);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(n), bytes, xcdr);
  dds_stream_read(&is, static_cast<char*>(wire), t.descriptor->m_ops);
  if (is.m_index > n) std::abort();  // read past the sample: the check let through what it must not
  dds_istream_fini(&is);
  t.FromPreparedWire(wire, value.get());
  t.FinishRead(wire);
  dds_stream_free_sample(wire, t.descriptor->m_ops);
  std::free(wire);
  (void)rsoi::framework::ReceivedSampleProblem(*t.ops, value.get());
  return 0;
}
