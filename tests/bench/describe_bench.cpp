// The field-list-derived operations (Google Benchmark), each beside a hand-written baseline of the
// same work measured in the same run, so only the ratio means anything:
//   CsvRow/Wrench        derived CSV row           vs  HandCsvRow/Wrench (snprintf of the fields)
//   CsvRow/TissueEstimate, Json/Wrench, Json/TissueEstimate (no baseline: for the record)
//   FirstNonFinite/Cloud  100k-point cloud scan    vs  HandIsFinite/Cloud (a loop over the floats)
//   Equal/Cloud           100k-point cloud compare vs  HandEqual/Cloud (std::vector ==)
//   ToWire/Wrench, FromWire/Wrench                 vs  HandToWire/Wrench, HandFromWire/Wrench
//                                                      (the wave-1 hand-written converter's code)
//   ToWire/Cloud (borrows: O(1)), FromWire/Cloud   vs  HandFromWire/Cloud (memcpy of the arrays)
//   WireCheck/Wrench, WireCheck/Cloud  the received-CDR check every DDS reader makes (XCDR2)
//                                      vs  Normalize/Wrench, Normalize/Cloud (Cyclone's own
//                                      dds_stream_normalize of the same bytes, done on receipt)
//   ReadPrepared/Cloud   a DDS reader's deserialisation of a received 100k-point cloud: the check
//                        with its counts, then Cyclone's read straight into a fresh payload
//                        vs  ReadThroughStruct/Cloud (Cyclone's read into the reader's warm
//                        generated struct, then FromWire into a fresh payload: one more copy)
// Run: build/tests/bench/rsoi_describe_bench [--benchmark_filter=Wire]
#include <benchmark/benchmark.h>
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "PointCloud.h"
#include "Wrench.h"
#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "transport/dds/wire_check.hpp"
#include "transport/dds/wire_types.hpp"

namespace {

using namespace rsoi;  // NOLINT
using framework::dds::FindWireType;
using framework::dds::WriteScratch;

msg::Wrench MakeWrench() {
  msg::Wrench w;
  w.header = {1'234'567'890, "force_sensor", 42};
  w.force = {0.125, -1.5, 2.75};
  w.torque = {1e-3, -2e-3, 3e-3};
  return w;
}

msg::TissueEstimate MakeEstimate() {
  msg::TissueEstimate e;
  e.header = {1'234'567'890, "robot", 42};
  e.model = "hunt_crossley";
  e.parameter_names = {"k", "b", "n", "a0"};
  e.parameters = {512.5, 3.25, 1.41, -0.02};
  e.stiffness = 512.5;
  e.stiffness_index = 0.85;
  e.converged = true;
  e.in_contact = true;
  e.contact_location = {0.03, 0.01, -0.01};
  return e;
}

msg::PointCloud MakeCloud(std::size_t n) {
  auto d = std::make_shared<msg::PointCloudData>();
  for (std::size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    d->xyz.emplace_back(f * 1e-4f, -f * 2e-4f, 0.1f);
    d->normals.emplace_back(0.f, 0.f, 1.f);
    d->rgb.push_back({static_cast<std::uint8_t>(i), 7, 9});
    d->row.push_back(static_cast<std::int32_t>(i / 1280));
    d->col.push_back(static_cast<std::int32_t>(i % 1280));
  }
  msg::PointCloud c;
  c.header = {1, "camera", 1};
  c.data = std::move(d);
  return c;
}

template <class T>
void CsvRow(benchmark::State& state, const T& value) {
  std::string row;
  for (auto _ : state) {
    row.clear();
    msg::AppendCsvRow(TypeOpsOf<T>(), &value, row);
    benchmark::DoNotOptimize(row.data());
  }
}
void BM_CsvRowWrench(benchmark::State& state) { CsvRow(state, MakeWrench()); }
void BM_CsvRowTissueEstimate(benchmark::State& state) { CsvRow(state, MakeEstimate()); }
BENCHMARK(BM_CsvRowWrench)->Name("CsvRow/Wrench");
BENCHMARK(BM_CsvRowTissueEstimate)->Name("CsvRow/TissueEstimate");

void BM_HandCsvRowWrench(benchmark::State& state) {
  const msg::Wrench w = MakeWrench();
  std::string row;
  char buf[32];
  for (auto _ : state) {
    row.clear();
    std::snprintf(buf, sizeof buf, "%.9f", ToSeconds(w.header.stamp_ns));
    row += buf;
    row += ',';
    row += std::to_string(w.header.seq);
    row += ",\"";
    row += w.header.frame_id;
    row += '"';
    for (const auto* v : {&w.force, &w.torque}) {
      for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, ",%.9g", (*v)[i]);
        row += buf;
      }
    }
    benchmark::DoNotOptimize(row.data());
  }
}
BENCHMARK(BM_HandCsvRowWrench)->Name("HandCsvRow/Wrench");

template <class T>
void Json(benchmark::State& state, const T& value) {
  std::string out;
  for (auto _ : state) {
    out.clear();
    msg::AppendJson(TypeOpsOf<T>(), &value, out);
    benchmark::DoNotOptimize(out.data());
  }
}
void BM_JsonWrench(benchmark::State& state) { Json(state, MakeWrench()); }
void BM_JsonTissueEstimate(benchmark::State& state) { Json(state, MakeEstimate()); }
BENCHMARK(BM_JsonWrench)->Name("Json/Wrench");
BENCHMARK(BM_JsonTissueEstimate)->Name("Json/TissueEstimate");

constexpr std::size_t kCloud = 100'000;

void BM_FirstNonFiniteCloud(benchmark::State& state) {
  const msg::PointCloud c = MakeCloud(kCloud);
  for (auto _ : state) benchmark::DoNotOptimize(msg::FirstNonFinite(c));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kCloud));
}
BENCHMARK(BM_FirstNonFiniteCloud)->Name("FirstNonFinite/Cloud");

void BM_HandIsFiniteCloud(benchmark::State& state) {
  const msg::PointCloud c = MakeCloud(kCloud);
  for (auto _ : state) {
    bool ok = true;
    for (const auto& v : {&c.data->xyz, &c.data->normals}) {
      for (const auto& p : *v) ok = ok && std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
    }
    benchmark::DoNotOptimize(ok);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kCloud));
}
BENCHMARK(BM_HandIsFiniteCloud)->Name("HandIsFinite/Cloud");

void BM_EqualCloud(benchmark::State& state) {
  const msg::PointCloud a = MakeCloud(kCloud);
  const msg::PointCloud b = MakeCloud(kCloud);
  for (auto _ : state) benchmark::DoNotOptimize(msg::Equal(a, b));
}
BENCHMARK(BM_EqualCloud)->Name("Equal/Cloud");

void BM_HandEqualCloud(benchmark::State& state) {
  const msg::PointCloud a = MakeCloud(kCloud);
  const msg::PointCloud b = MakeCloud(kCloud);
  for (auto _ : state) {
    const auto& x = *a.data;
    const auto& y = *b.data;
    benchmark::DoNotOptimize(a.header == b.header && x.xyz == y.xyz && x.normals == y.normals && x.rgb == y.rgb &&
                             x.row == y.row && x.col == y.col);
  }
}
BENCHMARK(BM_HandEqualCloud)->Name("HandEqual/Cloud");

// --- the DDS wire -------------------------------------------------------------------------------

void BM_ToWireWrench(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.Wrench", 1);
  const msg::Wrench w = MakeWrench();
  rsoi_dds_Wrench wire{};
  WriteScratch scratch;
  for (auto _ : state) {
    t->ToWire(&w, &wire, scratch);
    benchmark::DoNotOptimize(wire);
  }
}
BENCHMARK(BM_ToWireWrench)->Name("ToWire/Wrench");

void BM_HandToWireWrench(benchmark::State& state) {
  const msg::Wrench w = MakeWrench();
  rsoi_dds_Wrench wire{};
  for (auto _ : state) {
    wire.header.stamp_ns = w.header.stamp_ns;
    wire.header.frame_id = const_cast<char*>(w.header.frame_id.c_str());
    wire.header.seq = w.header.seq;
    std::copy_n(w.force.data(), 3, wire.force);
    std::copy_n(w.torque.data(), 3, wire.torque);
    benchmark::DoNotOptimize(wire);
  }
}
BENCHMARK(BM_HandToWireWrench)->Name("HandToWire/Wrench");

void BM_FromWireWrench(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.Wrench", 1);
  const msg::Wrench w = MakeWrench();
  rsoi_dds_Wrench wire{};
  WriteScratch scratch;
  t->ToWire(&w, &wire, scratch);
  msg::Wrench back;
  for (auto _ : state) {
    t->FromWire(&wire, &back);
    benchmark::DoNotOptimize(back);
  }
}
BENCHMARK(BM_FromWireWrench)->Name("FromWire/Wrench");

void BM_HandFromWireWrench(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.Wrench", 1);
  const msg::Wrench w = MakeWrench();
  rsoi_dds_Wrench wire{};
  WriteScratch scratch;
  t->ToWire(&w, &wire, scratch);
  msg::Wrench back;
  for (auto _ : state) {
    back.header = {wire.header.stamp_ns, wire.header.frame_id, wire.header.seq};
    back.force = {wire.force[0], wire.force[1], wire.force[2]};
    back.torque = {wire.torque[0], wire.torque[1], wire.torque[2]};
    benchmark::DoNotOptimize(back);
  }
}
BENCHMARK(BM_HandFromWireWrench)->Name("HandFromWire/Wrench");

void BM_ToWireCloud(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.PointCloud", 1);
  const msg::PointCloud c = MakeCloud(kCloud);
  rsoi_dds_PointCloud wire{};
  WriteScratch scratch;
  for (auto _ : state) {
    t->ToWire(&c, &wire, scratch);
    benchmark::DoNotOptimize(wire);
  }
}
BENCHMARK(BM_ToWireCloud)->Name("ToWire/Cloud");

void BM_FromWireCloud(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.PointCloud", 1);
  const msg::PointCloud c = MakeCloud(kCloud);
  rsoi_dds_PointCloud wire{};
  WriteScratch scratch;
  t->ToWire(&c, &wire, scratch);
  msg::PointCloud back;
  for (auto _ : state) {
    t->FromWire(&wire, &back);
    benchmark::DoNotOptimize(back.data.get());
  }
}
BENCHMARK(BM_FromWireCloud)->Name("FromWire/Cloud");

void BM_HandFromWireCloud(benchmark::State& state) {
  // The floor: the arrays copied into a fresh payload, as the wave-1 converter did.
  const auto* t = FindWireType("rsoi.msg.PointCloud", 1);
  const msg::PointCloud c = MakeCloud(kCloud);
  rsoi_dds_PointCloud wire{};
  WriteScratch scratch;
  t->ToWire(&c, &wire, scratch);
  msg::PointCloud back;
  for (auto _ : state) {
    back.data.reset();  // as the converter does: the old payload goes first (warm pages for the new)
    auto d = std::make_shared<msg::PointCloudData>();
    d->xyz.resize(wire.xyz._length / 3);
    std::memcpy(static_cast<void*>(d->xyz.data()), wire.xyz._buffer, wire.xyz._length * sizeof(float));
    d->normals.resize(wire.normals._length / 3);
    std::memcpy(static_cast<void*>(d->normals.data()), wire.normals._buffer, wire.normals._length * sizeof(float));
    d->rgb.resize(wire.rgb._length / 3);
    std::memcpy(static_cast<void*>(d->rgb.data()), wire.rgb._buffer, wire.rgb._length);
    d->row.resize(wire.row._length);
    std::memcpy(d->row.data(), wire.row._buffer, wire.row._length * sizeof(std::int32_t));
    d->col.resize(wire.col._length);
    std::memcpy(d->col.data(), wire.col._buffer, wire.col._length * sizeof(std::int32_t));
    back.header.stamp_ns = wire.header.stamp_ns;
    back.header.frame_id = wire.header.frame_id;
    back.header.seq = wire.header.seq;
    back.data = std::move(d);
    benchmark::DoNotOptimize(back.data.get());
  }
}
BENCHMARK(BM_HandFromWireCloud)->Name("HandFromWire/Cloud");

/// XCDR2 bytes of `value` as a writer sends them (the CDR body).
template <class T>
std::vector<unsigned char> Xcdr2(const char* type, const T& value) {
  const auto* t = FindWireType(type, 1);
  std::vector<std::uint64_t> wire((t->descriptor->m_size + 7) / 8, 0);
  WriteScratch scratch;
  t->ToWire(&value, wire.data(), scratch);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 2);
  dds_stream_write(&os, reinterpret_cast<const char*>(wire.data()), t->descriptor->m_ops);
  std::vector<unsigned char> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

void WireCheck(benchmark::State& state, const char* type, const std::vector<unsigned char>& bytes) {
  const auto* t = FindWireType(type, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(framework::dds::WireSampleProblem(t->descriptor->m_ops, bytes.data(),
                                                               static_cast<std::uint32_t>(bytes.size()), 2));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void Normalize(benchmark::State& state, const char* type, std::vector<unsigned char> bytes) {
  const auto* t = FindWireType(type, 1);
  std::vector<std::uint64_t> buf(bytes.size() / 8 + 1, 0);  // aligned as a received sample
  std::memcpy(buf.data(), bytes.data(), bytes.size());
  for (auto _ : state) {
    std::uint32_t off = 0;
    benchmark::DoNotOptimize(dds_stream_normalize_data(reinterpret_cast<char*>(buf.data()), &off,
                                                       static_cast<std::uint32_t>(bytes.size()), false, 2,
                                                       t->descriptor->m_ops));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}

void BM_WireCheckWrench(benchmark::State& state) {
  WireCheck(state, "rsoi.msg.Wrench", Xcdr2("rsoi.msg.Wrench", MakeWrench()));
}
BENCHMARK(BM_WireCheckWrench)->Name("WireCheck/Wrench");
void BM_NormalizeWrench(benchmark::State& state) {
  Normalize(state, "rsoi.msg.Wrench", Xcdr2("rsoi.msg.Wrench", MakeWrench()));
}
BENCHMARK(BM_NormalizeWrench)->Name("Normalize/Wrench");
void BM_WireCheckCloud(benchmark::State& state) {
  WireCheck(state, "rsoi.msg.PointCloud", Xcdr2("rsoi.msg.PointCloud", MakeCloud(kCloud)));
}
BENCHMARK(BM_WireCheckCloud)->Name("WireCheck/Cloud");
void BM_NormalizeCloud(benchmark::State& state) {
  Normalize(state, "rsoi.msg.PointCloud", Xcdr2("rsoi.msg.PointCloud", MakeCloud(kCloud)));
}
BENCHMARK(BM_NormalizeCloud)->Name("Normalize/Cloud");

void BM_ReadThroughStructCloud(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.PointCloud", 1);
  const std::vector<unsigned char> bytes = Xcdr2("rsoi.msg.PointCloud", MakeCloud(kCloud));
  const auto size = static_cast<std::uint32_t>(bytes.size());
  rsoi_dds_PointCloud wire{};
  msg::PointCloud back;
  for (auto _ : state) {
    benchmark::DoNotOptimize(framework::dds::WireSampleProblem(t->descriptor->m_ops, bytes.data(), size, 2));
    back.data.reset();  // the reader's previous sample gone (warm pages for the new)
    dds_istream_t is;
    dds_istream_init(&is, size, bytes.data(), 2);
    dds_stream_read(&is, reinterpret_cast<char*>(&wire), t->descriptor->m_ops);
    dds_istream_fini(&is);
    t->FromWire(&wire, &back);
    benchmark::DoNotOptimize(back.data.get());
  }
  dds_stream_free_sample(&wire, t->descriptor->m_ops);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_ReadThroughStructCloud)->Name("ReadThroughStruct/Cloud");

void BM_ReadPreparedCloud(benchmark::State& state) {
  const auto* t = FindWireType("rsoi.msg.PointCloud", 1);
  const std::vector<unsigned char> bytes = Xcdr2("rsoi.msg.PointCloud", MakeCloud(kCloud));
  const auto size = static_cast<std::uint32_t>(bytes.size());
  rsoi_dds_PointCloud wire{};
  framework::dds::SequenceCounts counts;
  msg::PointCloud back;
  for (auto _ : state) {
    benchmark::DoNotOptimize(framework::dds::WireSampleProblem(t->descriptor->m_ops, bytes.data(), size, 2, &counts));
    back.data.reset();
    t->PrepareRead(&wire, &back, counts);
    dds_istream_t is;
    dds_istream_init(&is, size, bytes.data(), 2);
    dds_stream_read(&is, reinterpret_cast<char*>(&wire), t->descriptor->m_ops);
    dds_istream_fini(&is);
    t->FromPreparedWire(&wire, &back);
    t->FinishRead(&wire);
    benchmark::DoNotOptimize(back.data.get());
  }
  dds_stream_free_sample(&wire, t->descriptor->m_ops);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_ReadPreparedCloud)->Name("ReadPrepared/Cloud");

}  // namespace

BENCHMARK_MAIN();
