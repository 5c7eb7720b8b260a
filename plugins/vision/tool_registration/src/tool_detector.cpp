#include "tool_detector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace rsoi::tool_registration {

std::optional<Blob> DetectTool(const cv::Mat& rgb, const DetectorOptions& o) {
  CV_Assert(rgb.type() == CV_8UC3);
  cv::Mat channels[3];
  cv::split(rgb, channels);
  cv::Mat hi;
  cv::Mat lo;
  cv::max(channels[0], channels[1], hi);
  cv::max(hi, channels[2], hi);
  cv::min(channels[0], channels[1], lo);
  cv::min(lo, channels[2], lo);
  cv::Mat chroma = hi - lo;
  cv::Mat mask = (chroma <= o.max_chroma) & (hi >= o.min_value);
  // Close the noise holes inside the sphere, then open away isolated grey pixels of the scene.
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3});
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1;
  int best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) {
      best = i;
      best_area = area;
    }
  }
  if (best < 0 || best_area < o.min_area_px) return std::nullopt;
  const cv::Rect box(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                     stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  if (box.x <= 0 || box.y <= 0 || box.x + box.width >= rgb.cols || box.y + box.height >= rgb.rows) return std::nullopt;
  const double aspect = static_cast<double>(std::max(box.width, box.height)) / std::min(box.width, box.height);
  const double fill = best_area / (M_PI / 4.0 * box.width * box.height);
  if (aspect > o.max_aspect || fill < o.min_fill) return std::nullopt;
  Blob b;
  b.centroid = {centroids.at<double>(best, 0), centroids.at<double>(best, 1)};
  b.area = best_area;
  b.box = box;
  return b;
}

}  // namespace rsoi::tool_registration
