// The walk mirrors dds_stream_read_impl, _adr, _seq, _arr and _delimited of Cyclone DDS 0.10.2
// (src/core/ddsi/src/ddsi_cdrstream.c) for the operations RSOI's types use: the same alignment
// (XCDR1: to the value's size up to 8; XCDR2: up to 4), the same DHEADERs (an appendable struct's,
// and a sequence's or array's of non-primitive elements in XCDR2), the same members skipped when an
// appendable struct's DHEADER ends before them; only every read is checked against the end.
#include "transport/dds/wire_check.hpp"

#include <cstring>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_sertype.h>

namespace rsoi::framework::dds {

namespace {

constexpr const char* kPastTheEnd =
    "its CDR claims more data than it carries (a length, a count or an 8-byte value runs past the end of "
    "the sample: the sender is broken or hostile)";
constexpr const char* kAbsentAppendable =
    "it leaves out a nested appendable struct (Cyclone DDS 0.10.2 aborts the process when it fills in the "
    "struct's default)";
constexpr const char* kUnknown = "an operation this check does not know (RSOI's wire types do not use it)";

bool IsPrimitive(std::uint32_t subtype) {
  return subtype == DDS_OP_VAL_BLN || subtype == DDS_OP_VAL_1BY || subtype == DDS_OP_VAL_2BY ||
         subtype == DDS_OP_VAL_4BY || subtype == DDS_OP_VAL_8BY;
}

std::uint32_t PrimitiveSize(std::uint32_t subtype) {
  switch (subtype) {
    case DDS_OP_VAL_2BY:
      return 2;
    case DDS_OP_VAL_4BY:
      return 4;
    case DDS_OP_VAL_8BY:
      return 8;
    default:
      return 1;  // BLN, 1BY
  }
}

// The bytes were written by Cyclone's receive thread, through locks in the uninstrumented
// libddsc the thread sanitizer cannot see (the same hand-over dds_take makes inside it).
class Walk {
 public:
  Walk(const unsigned char* data, std::uint32_t size, bool xcdr2, SequenceCounts* counts)
      : data_(data), size_(size), xcdr2_(xcdr2), counts_(counts) {}

  const char* problem() const { return problem_; }

  /// dds_stream_read_impl: the ops of one struct, up to its RTS. Null on a problem.
  const std::uint32_t* Struct(const std::uint32_t* ops) {
    std::uint32_t insn = 0;
    while ((insn = *ops) != DDS_OP_RTS) {
      switch (DDS_OP(insn)) {
        case DDS_OP_ADR:
          ops = Member(insn, ops);
          break;
        case DDS_OP_JSR:
          if (Struct(ops + DDS_OP_JUMP(insn)) == nullptr) return nullptr;
          ++ops;
          break;
        case DDS_OP_DLC:
          if (!xcdr2_) return Fail(kUnknown);  // Cyclone asserts XCDR2 here
          ops = Delimited(ops);
          break;
        default:
          return Fail(kUnknown);
      }
      if (ops == nullptr) return nullptr;
    }
    return ops;
  }

 private:
  const std::uint32_t* Fail(const char* why) {
    if (problem_ == nullptr) problem_ = why;
    return nullptr;
  }

  void Align(std::uint32_t n) {
    const std::uint64_t a = xcdr2_ && n > 4 ? 4 : n;
    pos_ = (pos_ + a - 1) & ~(a - 1);
  }

  /// Consumes `n` bytes at the (aligned) position; false, and a problem, past the end.
  bool Take(std::uint64_t n) {
    if (pos_ > size_ || size_ - pos_ < n) {
      Fail(kPastTheEnd);
      return false;
    }
    pos_ += n;
    return true;
  }

  __attribute__((no_sanitize("thread"))) bool Get4(std::uint32_t* v) {
    Align(4);
    if (pos_ > size_ || size_ - pos_ < 4) {
      Fail(kPastTheEnd);
      return false;
    }
    std::memcpy(v, data_ + pos_, 4);
    pos_ += 4;
    return true;
  }

  bool Primitives(std::uint32_t subtype, std::uint64_t count) {
    const std::uint32_t size = PrimitiveSize(subtype);
    Align(size);
    return Take(count * size);
  }

  /// How many words the member's ops take (dds_stream_skip_adr for the supported ones).
  static std::uint32_t MemberOps(std::uint32_t insn, const std::uint32_t* ops) {
    switch (DDS_OP_TYPE(insn)) {
      case DDS_OP_VAL_SEQ:
        return DDS_OP_SUBTYPE(insn) == DDS_OP_VAL_STR || IsPrimitive(DDS_OP_SUBTYPE(insn)) ? 2 : 0;
      case DDS_OP_VAL_ARR:
        return IsPrimitive(DDS_OP_SUBTYPE(insn)) ? 3 : 0;
      case DDS_OP_VAL_EXT: {
        const std::uint32_t jmp = DDS_OP_ADR_JMP(ops[2]);
        return jmp != 0 ? jmp : 3;
      }
      case DDS_OP_VAL_BLN:
      case DDS_OP_VAL_1BY:
      case DDS_OP_VAL_2BY:
      case DDS_OP_VAL_4BY:
      case DDS_OP_VAL_8BY:
      case DDS_OP_VAL_STR:
        return 2;
      default:
        return 0;
    }
  }

  /// dds_stream_read_adr: one member.
  const std::uint32_t* Member(std::uint32_t insn, const std::uint32_t* ops) {
    // Optional and external members read a presence flag or allocate: not in RSOI's types.
    if ((insn & DDS_OP_FLAG_OPT) != 0 || DDS_OP_TYPE_FLAGS(insn) != 0) return Fail(kUnknown);
    const std::uint32_t length = MemberOps(insn, ops);
    if (length == 0) return Fail(kUnknown);
    const std::uint32_t type = DDS_OP_TYPE(insn);
    const std::uint32_t subtype = DDS_OP_SUBTYPE(insn);
    std::uint32_t n = 0;
    switch (type) {
      case DDS_OP_VAL_STR:  // dds_stream_reuse_string: the length, then that many bytes
        if (!Get4(&n) || !Take(n)) return nullptr;
        break;
      case DDS_OP_VAL_SEQ:
        if (xcdr2_ && !IsPrimitive(subtype) && !Get4(&n)) return nullptr;  // the DHEADER, skipped
        if (!Get4(&n)) return nullptr;                                     // the count
        if (subtype == DDS_OP_VAL_STR) {
          for (std::uint32_t i = 0; i < n; ++i) {  // each needs >= 4 bytes: a false count ends soon
            std::uint32_t len = 0;
            if (!Get4(&len) || !Take(len)) return nullptr;
          }
        } else if (n > 0 && !Primitives(subtype, n)) {
          return nullptr;
        }
        if (counts_ != nullptr && subtype != DDS_OP_VAL_BLN && IsPrimitive(subtype) &&
            counts_->size < SequenceCounts::kCapacity) {
          counts_->entries[counts_->size++] = {static_cast<std::uint32_t>(base_ + ops[1]), n, PrimitiveSize(subtype)};
        }
        break;
      case DDS_OP_VAL_ARR:  // primitive elements: no DHEADER, the count is the type's
        if (!Primitives(subtype, ops[2])) return nullptr;
        break;
      case DDS_OP_VAL_EXT: {
        const std::uint32_t* sub = ops + DDS_OP_ADR_JSR(ops[2]);
        if ((insn & DDS_OP_FLAG_BASE) != 0 && sub[0] == DDS_OP_DLC) ++sub;
        const std::uint64_t outer = base_;  // the nested struct's members are placed from its start
        base_ += ops[1];
        const bool ok = Struct(sub) != nullptr;
        base_ = outer;
        if (!ok) return nullptr;
        break;
      }
      default:  // BLN, 1BY, 2BY, 4BY, 8BY
        if (!Primitives(type, 1)) return nullptr;
        break;
    }
    return ops + length;
  }

  /// Whether dds_stream_skip_adr_default, filling in an absent member, reaches an operation it
  /// aborts on: the DLC of an appendable struct nested at any depth (fixed upstream after 0.10.x,
  /// cyclonedds commit 54a011b "Fix in cdrstream skip_default function for delimited and PL-CDR").
  static bool DefaultAborts(std::uint32_t insn, const std::uint32_t* ops) {
    if (DDS_OP(insn) != DDS_OP_ADR || DDS_OP_TYPE(insn) != DDS_OP_VAL_EXT) return false;
    for (const std::uint32_t* sub = ops + DDS_OP_ADR_JSR(ops[2]); *sub != DDS_OP_RTS;) {
      if (DDS_OP(*sub) != DDS_OP_ADR) return true;
      if (DefaultAborts(*sub, sub)) return true;
      const std::uint32_t length = MemberOps(*sub, sub);
      if (length == 0) return true;
      sub += length;
    }
    return false;
  }

  /// dds_stream_read_delimited: an appendable struct. Members past its DHEADER's end are absent
  /// (left as they are); the position then moves to that end.
  const std::uint32_t* Delimited(const std::uint32_t* ops) {
    std::uint32_t dheader = 0;
    if (!Get4(&dheader)) return nullptr;
    const std::uint64_t start = pos_;
    ++ops;
    std::uint32_t insn = 0;
    while ((insn = *ops) != DDS_OP_RTS) {
      if (DDS_OP(insn) == DDS_OP_ADR) {
        if (pos_ - start < dheader) {
          ops = Member(insn, ops);
        } else if (DefaultAborts(insn, ops)) {
          return Fail(kAbsentAppendable);
        } else {
          const std::uint32_t length = MemberOps(insn, ops);
          ops = length == 0 ? Fail(kUnknown) : ops + length;
        }
      } else if (DDS_OP(insn) == DDS_OP_JSR) {
        if (Struct(ops + DDS_OP_JUMP(insn)) == nullptr) return nullptr;
        ++ops;
      } else {
        return Fail(kUnknown);  // Cyclone aborts
      }
      if (ops == nullptr) return nullptr;
    }
    if (dheader > pos_ - start) pos_ = start + dheader;
    return ops;
  }

  const unsigned char* data_;
  std::uint64_t size_;
  std::uint64_t pos_ = 0;  // 64 bits: a position past the end is compared, never wrapped
  bool xcdr2_;
  SequenceCounts* counts_;
  std::uint64_t base_ = 0;  // the offset in the generated struct of the struct being read
  const char* problem_ = nullptr;
};

}  // namespace

const char* WireSampleProblem(const std::uint32_t* ops, const unsigned char* data, std::uint32_t size,
                              std::uint32_t xcdr_version, SequenceCounts* counts) noexcept {
  if (counts != nullptr) counts->size = 0;
  Walk walk(data, size, xcdr_version == 2, counts);
  if (walk.Struct(ops) == nullptr) return walk.problem() != nullptr ? walk.problem() : kPastTheEnd;
  return nullptr;
}

__attribute__((no_sanitize("thread"))) const char* SerializedSampleProblem(const std::uint32_t* ops,
                                                                           const unsigned char* sample,
                                                                           std::uint32_t size,
                                                                           SequenceCounts* counts) noexcept {
  if (size < 4) return "it is shorter than its encapsulation header";
  std::uint16_t id = 0;  // the encapsulation identifier, in this machine's order (as Cyclone keeps it)
  std::memcpy(&id, sample, sizeof id);
  const std::uint32_t version = ddsi_sertype_enc_id_xcdr_version(id);
  if (version != 1 && version != 2) return "its encapsulation is neither XCDR1 nor XCDR2";
  return WireSampleProblem(ops, sample + 4, size - 4, version, counts);
}

}  // namespace rsoi::framework::dds
