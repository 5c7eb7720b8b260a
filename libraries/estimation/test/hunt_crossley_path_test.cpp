// HuntCrossleyRls when the tissue changes along the tool's path: over a lump's blend rim on a
// slope the tool slides while it indents (0.3-0.6 mm on the testbed), so the force it measures is
// f = k(p) x^n with k falling as it goes deeper and rising again as it slides back while unloading.
// Synthetic here: k falls linearly with depth, 12 % by 3 mm, as on the palpation demo's worst rim
// palpation (8400 at contact, 7300 at the deepest). The estimate is scored against the tissue
// under the tool when it was made: the last sample at which it changed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "rsoi/estimation/hunt_crossley_rls.hpp"

namespace rsoi::estimation {
namespace {

struct Sample {
  Indentation s;
  double k = 0.0;  // the tissue's k under the tool, N/m^1.5
};

// Descend at 10 mm/s, contact by the force sensor's rule, 3 mm deeper over 0.25 s, hold 0.05 s,
// lift over 0.12 s; 3 mN noise and 1/320 N quantisation (the Nano17-like sensor).
std::vector<Sample> SlidingPalpation(double k0, double fall_per_m, double n = 1.5, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Sample> out;
  double previous = 0.0, onset_depth = 0.0, onset_t = 0.0;
  bool contact = false;
  for (int i = 0; i < 2000; ++i) {
    const double t = 1e-3 * i;
    double depth = -0.001 + 0.01 * t, rate = 0.01;
    if (contact) {
      const double u = t - onset_t;
      const double top = onset_depth + 0.003;
      if (u < 0.25) {
        depth = onset_depth + 0.012 * u, rate = 0.012;
      } else if (u < 0.30) {
        depth = top, rate = 0.0;
      } else {
        depth = top - 0.025 * (u - 0.30), rate = -0.025;
      }
    }
    const double k = k0 * (1.0 - fall_per_m * std::max(depth, 0.0));
    const double xn = depth > 0.0 ? std::pow(depth, n) : 0.0;
    double f = std::max(0.0, xn * (k + 10e-3 * k * rate)) + 0.003 * gauss(rng);
    f = std::round(f * 320.0) / 320.0;
    if (!contact && previous * f > 0.002) {
      contact = true;
      onset_depth = depth;
      onset_t = t;
    }
    previous = f;
    if (!contact) continue;
    if (depth <= 0.0) break;
    Sample s;
    s.s.x = depth - onset_depth;
    s.s.xdot = rate;
    s.s.f = f;
    s.s.f_onset = out.empty() ? f : out.front().s.f_onset;
    s.s.xdot_onset = out.empty() ? rate : out.front().s.xdot_onset;
    s.k = k;
    out.push_back(s);
  }
  return out;
}

struct Scored {
  double index_error = 0.0;  // K against K under the tool when the estimate was made
  double k_error = 0.0;
  double a0 = 0.0;
  double n = 0.0;
};

Scored Palpate(HuntCrossleyRls& hc, const std::vector<Sample>& palpation) {
  double p[HuntCrossleyRls::kParameters];
  double made_k = 0.0, last_index = NAN, index = 0.0, k = 0.0;
  for (const Sample& s : palpation) {
    (void)hc.Update(s.s);
    hc.Parameters(p);
    index = hc.StiffnessIndex(0.003);
    k = p[1];
    if (index != last_index) made_k = s.k;
    last_index = index;
  }
  const double true_index = made_k * std::pow(0.003, 1.5);
  Scored r{index / true_index - 1.0, k / made_k - 1.0, p[0], p[3]};
  hc.Reset();
  return r;
}

HuntCrossleySettings Dissertation() {
  HuntCrossleySettings s;
  s.k = 7000.0;
  s.lambda = 70000.0;
  s.warm_start = true;
  return s;
}

HuntCrossleySettings PathAware() {
  HuntCrossleySettings s = Dissertation();
  s.hold_a0 = true;
  s.session_n = true;
  s.hold_on_unloading = 0.9;
  return s;
}

TEST(HuntCrossleyPath, OnUniformTissueBothSettingsEndWithinOnePercent) {
  for (const HuntCrossleySettings& s : {Dissertation(), PathAware()}) {
    HuntCrossleyRls hc;
    hc.Configure(s);
    const Scored r = Palpate(hc, SlidingPalpation(8400.0, 0.0));
    EXPECT_LT(std::abs(r.index_error), 0.01) << "session n " << s.session_n;
    EXPECT_LT(std::abs(r.k_error), 0.02) << "session n " << s.session_n;
  }
}

TEST(HuntCrossleyPath, TheDissertationsEstimatorReadsKLowWhenTheTissueSoftensAlongThePath) {
  // a0 absorbs the softening (f = a0 + k x^n with a0 > 0 and a lower k fits k(p) x^n), and
  // K = k x_c^n leaves a0 out; n drifts too.
  HuntCrossleyRls hc;
  hc.Configure(Dissertation());
  const Scored r = Palpate(hc, SlidingPalpation(8400.0, 40.0));
  std::printf("dissertation: K error %+.4f, k error %+.4f, a0 %.4f N, n %.4f\n", r.index_error, r.k_error, r.a0, r.n);
  EXPECT_GT(std::abs(r.index_error), 0.05);
}

TEST(HuntCrossleyPath, HoldingA0AndNAndTheUnloadingKeepsKAndKWithinFivePercentOfTheTissueUnderTheTool) {
  // A session as the raster's: most palpations on uniform tissue, then a few over a rim. The
  // first is fitted at the initial n, the others at the median of the coupled pair's n (which the
  // rim palpations bias, 1.525 here, but do not move).
  HuntCrossleyRls hc;
  hc.Configure(PathAware());
  for (int i = 0; i < 5; ++i) {
    const Scored r = Palpate(hc, SlidingPalpation(5000.0, 0.0, 1.5, 10 + i));
    EXPECT_LT(std::abs(r.index_error), 0.02) << i;
  }
  for (int i = 0; i < 3; ++i) {
    const Scored r = Palpate(hc, SlidingPalpation(8400.0, 40.0, 1.5, 1 + i));
    std::printf("rim palpation %d: K error %+.4f, k error %+.4f, a0 %.4f N, n %.4f\n", i, r.index_error, r.k_error,
                r.a0, r.n);
    EXPECT_LT(std::abs(r.index_error), 0.05) << i;
    EXPECT_LT(std::abs(r.k_error), 0.05) << i;
    EXPECT_EQ(r.a0, 0.0) << "a0 stays at its initial value";
    EXPECT_NEAR(r.n, 1.5, 0.005);
  }
  EXPECT_EQ(hc.session_size(), 8);
  EXPECT_EQ(hc.skips().unloading_holds, 8u);
}

TEST(HuntCrossleyPath, TheSessionNIsTheMedianOfTheNThePalpationsEndedWith) {
  // The coupled pair runs the same with and without session_n: its n at the end of each
  // palpation (published without session_n) makes the session's n, the median of those before.
  HuntCrossleySettings own = PathAware();
  own.session_n = false;
  HuntCrossleyRls pair;
  pair.Configure(own);
  std::vector<double> n;
  for (int i = 0; i < 3; ++i) n.push_back(Palpate(pair, SlidingPalpation(5000.0, 0.0, 1.55, 1 + i)).n);
  HuntCrossleyRls hc;
  hc.Configure(PathAware());
  EXPECT_EQ(hc.n(), 1.5) << "the initial n until a palpation ends";
  std::vector<double> session;
  for (int i = 0; i < 3; ++i) {
    session.push_back(hc.n());
    (void)Palpate(hc, SlidingPalpation(5000.0, 0.0, 1.55, 1 + i));
  }
  std::printf("palpations' n %.4f %.4f %.4f; session n %.4f\n", n[0], n[1], n[2], hc.n());
  EXPECT_EQ(session[0], 1.5);
  EXPECT_EQ(session[1], n[0]);
  EXPECT_DOUBLE_EQ(session[2], 0.5 * (n[0] + n[1]));
  std::sort(n.begin(), n.end());
  EXPECT_EQ(hc.n(), n[1]);
  EXPECT_EQ(hc.session_size(), 3);
  hc.Configure(PathAware());
  EXPECT_EQ(hc.session_size(), 0) << "a new configuration starts a new session";
  EXPECT_EQ(hc.n(), 1.5);
}

TEST(HuntCrossleyPath, UnloadingHoldsTheEstimate) {
  HuntCrossleyRls hc;
  hc.Configure(PathAware());
  const std::vector<Sample> palpation = SlidingPalpation(8400.0, 40.0);
  double p[HuntCrossleyRls::kParameters], held[HuntCrossleyRls::kParameters];
  std::size_t first_held = 0;
  for (std::size_t i = 0; i < palpation.size(); ++i) {
    const ModelUpdate u = hc.Update(palpation[i].s);
    hc.Parameters(p);
    if (hc.skips().unloading_holds == 1 && first_held == 0) {
      first_held = i;
      std::copy(p, p + HuntCrossleyRls::kParameters, held);
    }
    if (first_held > 0) {
      for (int j = 0; j < HuntCrossleyRls::kParameters; ++j) EXPECT_EQ(p[j], held[j]) << i;
      EXPECT_EQ(u.relative_increment, 0.0);
    }
  }
  ASSERT_GT(first_held, 0u);
  EXPECT_LT(palpation[first_held].s.xdot, 0.0) << "held while unloading";
}

}  // namespace
}  // namespace rsoi::estimation
