// The models' updates never allocate: operator new is counted in this test binary (the
// benchmarks' counting replacement, tests/bench/alloc_counter.cpp), in which the models are linked
// statically.
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include "rsoi/estimation/adaptive_identification.hpp"
#include "rsoi/estimation/hunt_crossley_rls.hpp"
#include "rsoi/estimation/kelvin_voigt_rls.hpp"
#include "rsoi/estimation/multi_estimator.hpp"
#include "synthetic_palpation.hpp"

namespace rsoi::estimation {
namespace {

const double* g_sink = nullptr;  // keeps the reserve observable

template <class Model>
std::uint64_t AllocationsIn(Model& model) {
  const auto palpation = testing::Palpate({}, 0.5);
  double p[8];
  const std::uint64_t before = bench::AllocationCount();
  for (const auto& s : palpation.samples) {
    (void)model.Update(s);
    model.Parameters(p);
    (void)model.Stiffness();
    (void)model.StiffnessIndex(0.003);
  }
  model.Reset();
  return bench::AllocationCount() - before;
}

TEST(NoAllocation, NoModelUpdateAllocates) {
  HuntCrossleyRls hc;
  hc.Configure({});
  KelvinVoigtRls kv;
  kv.Configure({});
  AdaptiveIdentification ai;
  ai.Configure({});
  MultiEstimator me;
  me.Configure({});
  EXPECT_EQ(AllocationsIn(hc), 0u);
  EXPECT_EQ(AllocationsIn(kv), 0u);
  EXPECT_EQ(AllocationsIn(ai), 0u);
  EXPECT_EQ(AllocationsIn(me), 0u);
  // With a0 held, the session's n (a median sorted at every release) and the unloading hold.
  HuntCrossleySettings s;
  s.warm_start = true;
  s.hold_a0 = true;
  s.session_n = true;
  s.hold_on_unloading = 0.9;
  HuntCrossleyRls session;
  session.Configure(s);
  EXPECT_EQ(AllocationsIn(session), 0u);
}

TEST(NoAllocation, TheCounterCounts) {
  const std::uint64_t before = bench::AllocationCount();
  std::vector<double> v;
  v.reserve(10);
  const std::uint64_t after = bench::AllocationCount();
  g_sink = v.data();
  EXPECT_EQ(after - before, 1u);
}

}  // namespace
}  // namespace rsoi::estimation
