#pragma once
/// @file
/// The stiffness map of Yamamoto 2011 (2.4.2, 4.2.7; SCIENCE.md §4): each palpation is a coloured
/// circle in hue-saturation-lightness (HSL) space:
/// - hue from stiffness, green (120°, k_min) through yellow (60°) to red (0°, k_max);
/// - saturation h = exp(-d² / σ) of the squared distance d² to the palpated point, with
///   σ = r² / ln 2 so that h = 1/2 on the rim of the palpation disc (radius r, projected);
/// - where circles overlap the saturations are summed and clipped at 1 and the hue is blended:
///   the h-weighted mean of the stiffness is mapped to hue (identical to blending the hues while
///   the estimates stay inside [k_min, k_max]; outside it the mean is clamped after blending);
/// - lightness 0.5; drawn with alpha 0.5 over the video wherever the summed saturation reaches
///   `cutoff` (the circle's extent); every other pixel is left exactly as the camera image.
/// The same accumulation serves the left and right images (pixel distances) and the map texture
/// over the region of interest in the local tissue frame (distances in metres).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace rsoi::stiffness_map {

/// 0 at k_min, 1 at k_max, clamped; 0 when the range is empty.
double StiffnessFraction(double k, double k_min, double k_max);
/// Hue in degrees: 120 (green) at fraction 0, 60 (yellow) at 1/2, 0 (red) at 1.
double HueDegrees(double fraction);
/// σ of h = exp(-d²/σ) such that h = 1/2 at d = radius: σ = radius² / ln 2.
double SigmaForRadius(double radius);
/// The RGB colour (0..255, rounded) of hue `hue_deg`, saturation `s`, lightness 0.5 — computed
/// with cv::cvtColor(COLOR_HLS2RGB), as the renderer does.
cv::Vec3b HslColour(double hue_deg, double s);

/// One palpation's circle in some 2D space (pixels or texels): centre, σ and the stiffness.
struct Splat {
  double x = 0.0;
  double y = 0.0;
  double sigma = 1.0;  ///< of h = exp(-d²/σ), in squared units of x, y
  double stiffness = 0.0;
};

/// Summed saturation and saturation-weighted stiffness over a width x height grid.
class Accumulator {
 public:
  /// `floor`: contributions of one circle below this h are not added (bounds the work per circle).
  Accumulator(int width, int height, double floor);
  void Clear();
  /// Adds a circle; the part outside the grid is dropped.
  void Add(const Splat& s);
  int width() const { return width_; }
  int height() const { return height_; }
  double floor() const { return floor_; }
  /// Σh and Σh·k at a cell.
  float sum_h(int x, int y) const { return sum_h_[Index(x, y)]; }
  float sum_hk(int x, int y) const { return sum_hk_[Index(x, y)]; }
  /// The cells any circle touched so far (empty when none).
  const cv::Rect& touched() const { return touched_; }
  /// The window of cells a circle touches, clipped to the grid (may be empty).
  cv::Rect Window(const Splat& s) const;

 private:
  std::size_t Index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
  }
  int width_;
  int height_;
  double floor_;
  std::vector<float> sum_h_;
  std::vector<float> sum_hk_;
  cv::Rect touched_;
};

/// One palpated point in grid cells (as a Splat's x, y) and its stiffness.
struct Sample {
  double x = 0.0;
  double y = 0.0;
  double stiffness = 0.0;
};

/// The piecewise-linear interpolant of the samples over their Delaunay triangulation
/// (cv::Subdiv2D), evaluated at the cell centres of a width x height grid: CV_32FC2, channel 0
/// the interpolated stiffness, channel 1 1 inside the triangulation (the samples' convex hull),
/// 0 (and stiffness 0) outside. Unlike the display's blend it honours the samples: at a palpated
/// point it is that palpation's value, and between palpations it varies linearly, so a lump
/// between palpations is not flattened by their neighbours. Samples closer than 1e-3 cells are
/// merged (their mean); fewer than three distinct, or all collinear: nothing is inside.
cv::Mat InterpolateLinear(const std::vector<Sample>& samples, int width, int height);

struct Style {
  double k_min = 5000.0;
  double k_max = 9500.0;
  double alpha = 0.5;
  double cutoff = 0.05;  ///< summed saturation at which a pixel belongs to the overlay
};

/// Reusable buffers of the renderer (no allocation per frame once warmed up).
struct Scratch {
  cv::Mat hls;
  cv::Mat rgb;
  cv::Mat mask;
};

/// Writes into `out` (rgb8, same size as `video`) the video with the overlay of `acc` plus the
/// optional `extra` circle (the palpation in progress) composited. `video` is rgb8 with the
/// accumulator's size. Pixels where the summed saturation stays below style.cutoff are copied.
void Composite(const cv::Mat& video, const Accumulator& acc, const std::optional<Splat>& extra, const Style& style,
               Scratch& scratch, cv::Mat& out);

/// The map alone: `acc` rendered as HSL colour (alpha 1) on a light grey background, flipped so
/// that +y is up, with a colour bar and the range written beside it. `scale` enlarges each cell.
cv::Mat RenderMap(const Accumulator& acc, const Style& style, int scale, const std::string& units);

/// Draws a vertical colour bar (k_min green at the bottom to k_max red at the top) into `rect`
/// of the rgb8 image, with the two values written beside it.
void DrawColourBar(cv::Mat& rgb, const cv::Rect& rect, const Style& style, const std::string& units);

}  // namespace rsoi::stiffness_map
