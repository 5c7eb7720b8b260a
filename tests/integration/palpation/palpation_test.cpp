// manifests/palpation.json run by the rsoi binary: on the default phantom the map finds the lump
// (TPR, PPV >= 0.8, centroid error <= 5 mm; the raster refined around what the first pass shows,
// the map segmented as the palpations' linear interpolant), every palpation's K is scored against the truth, and
// two runs give identical metrics and PNGs; with the
// lump moved in a copy of the phantom file (and nothing else changed) the map finds it there.
// The PNGs of the default run are copied into this test's build directory to be looked at.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int RunRsoi(const std::string& args, std::string* out) {
  FILE* p = popen((std::string(RSOI_BINARY) + " " + args + " 2>/dev/null").c_str(), "r");
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out->append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path Dir(const std::string& what) {
  const fs::path d = fs::path(::testing::TempDir()) / ("rsoi_palpation_" + std::to_string(getpid()) + "_" + what);
  fs::remove_all(d);
  return d;
}

json Metrics(const fs::path& dir) { return json::parse(std::ifstream(dir / "metrics.json")); }

void PrintSummary(const char* what, const json& m, const std::string& summary) {
  const json s = json::parse(summary, nullptr, false);
  double wall = 0.0;
  if (s.is_object() && s.contains("wall_s")) wall = s.at("wall_s").get<double>();
  std::printf("%s: TPR %.3f, PPV %.3f, centroid error %.2f mm at threshold %.3g over %d palpations; %.1f s wall\n",
              what, m.at("tpr").get<double>(), m.at("ppv").get<double>(),
              m.at("centroid_error_m").get<double>() * 1000.0, m.at("threshold").get<double>(),
              m.at("palpations").get<int>(), wall);
}

TEST(Palpation, FindsTheLumpOnTheDefaultPhantomAndRunsTwiceIdentically) {
  const std::array<fs::path, 2> dirs = {Dir("a"), Dir("b")};
  std::array<std::string, 2> summary;
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(RunRsoi("run manifests/palpation.json --json --out " + dirs[k].string(), &summary[k]), 0) << summary[k];
  }
  const json m = Metrics(dirs[0]);
  PrintSummary("default phantom", m, summary[0]);
  EXPECT_GE(m.at("tpr").get<double>(), 0.8);
  EXPECT_GE(m.at("ppv").get<double>(), 0.8);
  EXPECT_LE(m.at("centroid_error_m").get<double>(), 0.005);
  EXPECT_GE(m.at("palpations").get<int>(), 100);
  // Every mapped palpation's final K and k against the phantom's tissue under the tool when that
  // estimate was made (the phantom's law acts at the tip; on the lump's blend rim the tool slides
  // up to 0.6 mm down the hill's flank, into softer tissue, and back while unloading, so the
  // contact point's truth is not what it felt: there K reads 13-15 % "low"). Both within 5 % at
  // every palpation (measured: K max 4.7 % soft, 4.3 % lump; k 4.4 / 4.1 %; the raster alone: K
  // 3.3 / 1.8 %, the refine step palpates the lump's blend rim, where K changes fastest). With the
  // dissertation's estimator (a0 and n fitted per palpation, updated until release) K read up to
  // 8.5 % low on four rim palpations: a0 and n absorbed the tissue's change along the path.
  const json k = m.at("stiffness_index_error");
  const json kk = m.at("stiffness_error");
  const json at_contact = m.at("stiffness_index_error_at_contact");
  std::printf(
      "k error: soft median %.4f max %.4f, lump median %.4f max %.4f; K at the contact point: max %.4f / %.4f\n",
      kk.at("soft_median").get<double>(), kk.at("soft_max").get<double>(), kk.at("lump_median").get<double>(),
      kk.at("lump_max").get<double>(), at_contact.at("soft_max").get<double>(),
      at_contact.at("lump_max").get<double>());
  EXPECT_LE(kk.at("soft_max").get<double>(), 0.05);
  EXPECT_LE(kk.at("lump_max").get<double>(), 0.05);
  std::printf(
      "K error: soft median %.4f max %.4f, lump median %.4f max %.4f; fixed threshold %.4f: TPR %.3f, PPV %.3f, "
      "centroid error %.2f mm\n",
      k.at("soft_median").get<double>(), k.at("soft_max").get<double>(), k.at("lump_median").get<double>(),
      k.at("lump_max").get<double>(), m.at("fixed").at("threshold").get<double>(),
      m.at("fixed").at("tpr").get<double>(), m.at("fixed").at("ppv").get<double>(),
      m.at("fixed").at("centroid_error_m").get<double>() * 1000.0);
  EXPECT_LE(k.at("soft_median").get<double>(), 0.02);
  EXPECT_LE(k.at("lump_median").get<double>(), 0.02);
  EXPECT_LE(k.at("soft_max").get<double>(), 0.05);
  EXPECT_LE(k.at("lump_max").get<double>(), 0.05);
  EXPECT_EQ(m.at("palpations").get<int>(), 182)
      << "3 touches, 135 raster palpations and 44 of the refine step around the map's half maximum, no chatter";
  // Truth-free, on the interpolated map (segmentation "interpolated"): the fixed colour range's
  // middle (measured TPR 0.93, PPV 0.98, 0.35 mm) and the map's own half maximum (1.193 N: TPR
  // 0.93, PPV 0.98, 0.35 mm) find the lump. The display's blend, reported beside it: half maximum
  // 1.162 N, TPR 0.93, PPV 1.00, 0.21 mm.
  EXPECT_EQ(m.at("segmentation").get<std::string>(), "interpolated");
  EXPECT_TRUE(m.at("blend").at("half_maximum").is_object());
  const json half = m.at("half_maximum");
  EXPECT_GE(half.at("tpr").get<double>(), 0.8);
  EXPECT_GE(half.at("ppv").get<double>(), 0.8);
  EXPECT_LE(half.at("centroid_error_m").get<double>(), 0.003);
  for (const char* f : {"overlay_left.png", "overlay_right.png", "stiffness_map.png", "roc.csv", "roc.png",
                        "metrics.json", "palpations.csv", "convergence.png", "registration.json", "summary.json"}) {
    EXPECT_TRUE(fs::exists(dirs[0] / f)) << f;
  }
  for (const char* f : {"overlay_left.png", "overlay_right.png", "stiffness_map.png", "roc.csv", "roc.png",
                        "metrics.json", "palpations.csv", "convergence.png", "registration.json"}) {
    EXPECT_EQ(Slurp(dirs[0] / f), Slurp(dirs[1] / f)) << f << " differs between two runs";
    fs::copy_file(dirs[0] / f, fs::path(RSOI_FIGURE_DIR) / ("palpation_" + std::string(f)),
                  fs::copy_options::overwrite_existing);
  }
  // The camera was registered from the tool, not read from its config: the residual is reported.
  const json reg = json::parse(std::ifstream(dirs[0] / "registration.json"));
  EXPECT_LT(reg.at("rms_m").get<double>(), 0.002);
}

TEST(Palpation, MovingTheLumpInThePhantomFileMovesWhatTheMapFinds) {
  // The lump from under the right hill to under the left one (the hills are mirror images, so
  // it lies as deep); every instance reads the moved copy, nothing else changes.
  const fs::path dir = Dir("moved");
  const fs::path work = Dir("moved_manifest");
  fs::create_directories(work);
  json phantom = json::parse(std::ifstream("manifests/phantoms/prostate.json"));
  phantom["lump"]["center_m"] = {0.035, 0.06};
  std::ofstream(work / "prostate_moved.json") << phantom.dump(2);
  json manifest = json::parse(std::ifstream("manifests/palpation.json"));
  int uses = 0;
  for (auto& inst : manifest.at("instances")) {
    if (inst.contains("config") && inst["config"].contains("phantom")) {
      inst["config"]["phantom"] = (work / "prostate_moved.json").string();
      ++uses;
    }
  }
  EXPECT_EQ(uses, 3);  // the tissue, the camera (its surface) and the evaluation
  std::ofstream(work / "palpation_moved.json") << manifest.dump(2);
  std::string summary;
  ASSERT_EQ(RunRsoi("run " + (work / "palpation_moved.json").string() + " --json --out " + dir.string(), &summary), 0)
      << summary;
  const json m = Metrics(dir);
  PrintSummary("lump moved to (0.035, 0.06)", m, summary);
  EXPECT_NEAR(m.at("lump_center_m")[0].get<double>(), 0.035, 1e-12);
  EXPECT_GE(m.at("tpr").get<double>(), 0.8);
  EXPECT_GE(m.at("ppv").get<double>(), 0.8);
  EXPECT_LE(m.at("centroid_error_m").get<double>(), 0.005);
  const json c = m.at("detected_centroid_m");
  EXPECT_NEAR(c[0].get<double>(), 0.035, 0.005);
  fs::copy_file(dir / "stiffness_map.png", fs::path(RSOI_FIGURE_DIR) / "palpation_moved_stiffness_map.png",
                fs::copy_options::overwrite_existing);
}

// Lumps the demo was not tuned on: a seeded sweep of phantom copies, each with a lump of radius
// 6-8 mm somewhere in the rastered area (the first in the valley between the hills), every
// instance reading the copy. Scored at the sweep's best threshold (chosen with the truth), at
// the fixed threshold of the manifest (the middle of the overlay's colour range) and at the map's
// own half maximum (both chosen without), on the interpolated map the demo segments, with the
// display's blend reported beside it.
TEST(Palpation, ASeededSweepOfLumpsAnywhereInTheRasterIsFoundAtTheFixedThreshold) {
  const fs::path work = Dir("sweep");
  fs::create_directories(work);
  const json phantom = json::parse(std::ifstream("manifests/phantoms/prostate.json"));
  const json manifest = json::parse(std::ifstream("manifests/palpation.json"));
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_fixed_tpr = 1.0, worst_fixed_ppv = 1.0, worst_fixed_error = 0.0;
  double worst_half_tpr = 1.0, worst_half_ppv = 1.0, worst_half_error = 0.0;
  double worst_best_tpr = 1.0, worst_best_ppv = 1.0;
  for (int i = 0; i < 5; ++i) {
    const double r = 0.006 + 0.002 * unit(rng);
    // The rastered area in the phantom frame: x 0.020..0.118, y 0.032..0.088; the lump inside it.
    const double x = i == 0 ? 0.07 : 0.02 + r + (0.098 - 2 * r) * unit(rng);
    const double y = 0.032 + r + (0.056 - 2 * r) * unit(rng);
    json p = phantom;
    p["lump"]["center_m"] = {x, y};
    p["lump"]["radius_m"] = r;
    const fs::path pf = work / ("prostate_" + std::to_string(i) + ".json");
    std::ofstream(pf) << p.dump(2);
    json m = manifest;
    for (auto& inst : m.at("instances")) {
      if (inst.contains("config") && inst["config"].contains("phantom")) inst["config"]["phantom"] = pf.string();
    }
    const fs::path mf = work / ("palpation_" + std::to_string(i) + ".json");
    std::ofstream(mf) << m.dump(2);
    const fs::path out = work / ("out_" + std::to_string(i));
    std::string summary;
    ASSERT_EQ(RunRsoi("run " + mf.string() + " --json --out " + out.string(), &summary), 0) << summary;
    const json metrics = Metrics(out);
    const json best = metrics.at("best");
    const json fixed = metrics.at("fixed");
    const json half = metrics.at("half_maximum");
    const json blend_half = metrics.at("blend").at("half_maximum");
    std::printf(
        "lump %d: half maximum %.4g: TPR %.3f, PPV %.3f, %.2f mm (the blend's %.4g: TPR %.3f, PPV %.3f, %.2f mm) over "
        "%d palpations\n",
        i, half.at("threshold").get<double>(), half.at("tpr").get<double>(), half.at("ppv").get<double>(),
        half.at("centroid_error_m").get<double>() * 1e3, blend_half.at("threshold").get<double>(),
        blend_half.at("tpr").get<double>(), blend_half.at("ppv").get<double>(),
        blend_half.at("centroid_error_m").get<double>() * 1e3, metrics.at("palpations").get<int>());
    std::fflush(stdout);
    std::printf(
        "lump %d at (%.4f, %.4f), radius %.1f mm: best %.3g N: TPR %.3f, PPV %.3f, %.2f mm; fixed %.4g N: TPR %.3f, "
        "PPV %.3f, %.2f mm; K error soft median %.4f, lump median %.4f\n",
        i, x, y, r * 1e3, best.at("threshold").get<double>(), best.at("tpr").get<double>(),
        best.at("ppv").get<double>(), best.at("centroid_error_m").get<double>() * 1e3,
        fixed.at("threshold").get<double>(), fixed.at("tpr").get<double>(), fixed.at("ppv").get<double>(),
        fixed.at("centroid_error_m").get<double>() * 1e3,
        metrics.at("stiffness_index_error").at("soft_median").get<double>(),
        metrics.at("stiffness_index_error").at("lump_median").get<double>());
    worst_half_tpr = std::min(worst_half_tpr, half.at("tpr").get<double>());
    worst_half_ppv = std::min(worst_half_ppv, half.at("ppv").get<double>());
    worst_half_error = std::max(worst_half_error, half.at("centroid_error_m").get<double>());
    worst_fixed_tpr = std::min(worst_fixed_tpr, fixed.at("tpr").get<double>());
    worst_fixed_ppv = std::min(worst_fixed_ppv, fixed.at("ppv").get<double>());
    worst_fixed_error = std::max(worst_fixed_error, fixed.at("centroid_error_m").get<double>());
    EXPECT_LE(metrics.at("stiffness_index_error").at("soft_median").get<double>(), 0.02) << i;
    EXPECT_LE(metrics.at("stiffness_index_error").at("lump_median").get<double>(), 0.05) << i;
    // Every palpation's K and k against the tissue under the tool (measured: within 6.3 %; the
    // raster alone 4.0 %: the refine step palpates the lump's 4 mm blend rim, where K changes by
    // 15 % of the contrast per 0.6 mm the tool slides down a hill while it indents).
    for (const char* f : {"stiffness_index_error", "stiffness_error"}) {
      EXPECT_LE(metrics.at(f).at("soft_max").get<double>(), 0.075) << i << " " << f;
      EXPECT_LE(metrics.at(f).at("lump_max").get<double>(), 0.075) << i << " " << f;
    }
    // The figures at the truth-free half maximum, for every lump.
    EXPECT_GE(half.at("tpr").get<double>(), 0.8) << i;
    EXPECT_GE(half.at("ppv").get<double>(), 0.8) << i;
    EXPECT_LE(half.at("centroid_error_m").get<double>(), 0.003) << i;
    worst_best_tpr = std::min(worst_best_tpr, best.at("tpr").get<double>());
    worst_best_ppv = std::min(worst_best_ppv, best.at("ppv").get<double>());
  }
  // Measured, on the interpolated map after the refine step. With the truth (the sweep's best
  // threshold): TPR 0.95-0.99, PPV 0.94-0.98.
  EXPECT_GE(worst_best_tpr, 0.8);
  EXPECT_GE(worst_best_ppv, 0.8);
  // At the fixed threshold: TPR 0.92-0.97, PPV 0.96-0.99, centroid error <= 0.34 mm.
  EXPECT_GE(worst_fixed_tpr, 0.8);
  EXPECT_GE(worst_fixed_ppv, 0.8);
  EXPECT_LE(worst_fixed_error, 0.003);
  // At the map's own half maximum: TPR 0.92-0.96, PPV 0.96-0.99, centroid error <= 0.34 mm. Before
  // (the 7 mm raster alone, the blend segmented): TPR 0.79-0.95, lump 2, on the left hill's top
  // between four palpations, at 0.79. The raster alone cannot resolve the lump's 4 mm transition
  // (a replica of the blend with the phantom's true K at every contact point read 0.79 too); the
  // refine step palpates at 3.5 mm around what the first pass shows, and the interpolant honours
  // each palpation's value where the display's blend mixes it with its neighbours' over the 10 mm
  // disc (the blend after the refine step reads PPV 0.83-0.97: its dense palpations spread further).
  EXPECT_GE(worst_half_tpr, 0.8);
  EXPECT_GE(worst_half_ppv, 0.8);
  EXPECT_LE(worst_half_error, 0.003);
}

}  // namespace
