#include "serve/jpeg.hpp"

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rsoi::framework {

bool EncodeJpeg(const msg::Image& image, int quality, std::string& out) {
  if (image.empty() || image.width == 0 || image.height == 0) return false;
  int type = 0;
  int code = -1;  // cvtColor code to BGR (or gray), -1: none
  const std::string& e = image.encoding;
  if (e == "rgb8") {
    type = CV_8UC3;
    code = cv::COLOR_RGB2BGR;
  } else if (e == "bgr8") {
    type = CV_8UC3;
  } else if (e == "rgba8") {
    type = CV_8UC4;
    code = cv::COLOR_RGBA2BGR;
  } else if (e == "bgra8") {
    type = CV_8UC4;
    code = cv::COLOR_BGRA2BGR;
  } else if (e == "mono8") {
    type = CV_8UC1;
  } else if (e == "mono16") {
    type = CV_16UC1;
  } else if (e == "32FC1") {
    type = CV_32FC1;
  } else {
    return false;
  }
  const std::size_t row = static_cast<std::size_t>(image.width) * CV_ELEM_SIZE(type);
  const std::size_t stride = image.stride != 0 ? image.stride : row;
  if (stride < row || image.data->size() < stride * image.height) return false;
  // A view of the shared pixels (never written).
  const cv::Mat src(static_cast<int>(image.height), static_cast<int>(image.width), type,
                    const_cast<std::uint8_t*>(image.data->data()),
                    stride);  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  cv::Mat shown;
  if (code >= 0) {
    cv::cvtColor(src, shown, code);
  } else if (type == CV_16UC1) {
    src.convertTo(shown, CV_8U, 1.0 / 256.0);
  } else if (type == CV_32FC1) {
    double lo = 0;
    double hi = 0;
    cv::minMaxLoc(src, &lo, &hi);
    src.convertTo(shown, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  } else {
    shown = src;
  }
  std::vector<std::uint8_t> buffer;
  if (!cv::imencode(".jpg", shown, buffer, {cv::IMWRITE_JPEG_QUALITY, quality})) return false;
  out.assign(buffer.begin(), buffer.end());
  return true;
}

}  // namespace rsoi::framework
