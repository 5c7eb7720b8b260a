// sink/image_writer: Image ports to PNG, TIFF or PFM files (every N frames, and the last) and
// optionally to a video file with OpenCV. See README.md.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <rsoi/rsoi.hpp>

namespace {

// The image as a BGR (or grey) cv::Mat OpenCV can write; nullopt for an encoding it cannot.
std::optional<cv::Mat> ToWritable(const rsoi::msg::Image& im, std::string* why) {
  int type = -1;
  int channels = 0;
  std::size_t bytes = 0;
  if (im.encoding == "rgb8" || im.encoding == "bgr8") {
    type = CV_8UC3, channels = 3, bytes = 1;
  } else if (im.encoding == "rgba8") {
    type = CV_8UC4, channels = 4, bytes = 1;
  } else if (im.encoding == "mono8") {
    type = CV_8UC1, channels = 1, bytes = 1;
  } else if (im.encoding == "mono16") {
    type = CV_16UC1, channels = 1, bytes = 2;
  } else if (im.encoding == "32FC1") {
    type = CV_32FC1, channels = 1, bytes = 4;
  } else {
    *why = "encoding \"" + im.encoding + "\" cannot be written (rgb8, bgr8, rgba8, mono8, mono16, 32FC1)";
    return std::nullopt;
  }
  const std::size_t row = static_cast<std::size_t>(im.width) * static_cast<std::size_t>(channels) * bytes;
  if (im.empty() || im.width == 0 || im.height == 0 || im.stride < row ||
      im.data->size() < static_cast<std::size_t>(im.stride) * (im.height - 1) + row) {
    *why = "image of " + std::to_string(im.width) + "x" + std::to_string(im.height) + " with stride " +
           std::to_string(im.stride) + " does not fit its buffer";
    return std::nullopt;
  }
  const cv::Mat view(static_cast<int>(im.height), static_cast<int>(im.width), type,
                     const_cast<std::uint8_t*>(im.data->data()), im.stride);
  cv::Mat out;
  if (im.encoding == "rgb8") {
    cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  } else if (im.encoding == "rgba8") {
    cv::cvtColor(view, out, cv::COLOR_RGBA2BGRA);
  } else {
    out = view.clone();
  }
  return out;
}

class ImageWriter final : public rsoi::Component {
 public:
  ImageWriter() : in_(DeclareInput<rsoi::msg::Image>("image", {.units = "", .doc = "Images to write."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    file_ = config.Get<std::string>("file", instance_id() + ".png");
    const std::string ext = std::filesystem::path(file_).extension().string();
    if (ext != ".png" && ext != ".tiff" && ext != ".tif" && ext != ".pfm") {
      config.Fail("file", "expected a file name ending in .png, .tiff, .tif or .pfm, got \"" + file_ + "\"");
    }
    ext_ = ext;
    every_ = config.Get<int>("every");
    video_file_ = config.Get<std::string>("video");
    const std::string fourcc = config.Get<std::string>("fourcc");
    if (fourcc.size() != 4) config.Fail("fourcc", "expected four characters, got \"" + fourcc + "\"");
    fourcc_ = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
    mjpeg_ = fourcc == "MJPG" && std::filesystem::path(video_file_).extension() == ".avi";
    fps_ = config.Get<double>("fps");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    count_ = 0;
    written_ = 0;
    last_.reset();
    warned_ = false;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    while (in_.Read() == rsoi::ReadStatus::kNew) {
      const rsoi::msg::Image& im = in_.value();
      ++count_;
      last_ = im;  // shares the buffer, no copy
      if (every_ > 0 && (count_ - 1) % static_cast<std::uint64_t>(every_) == 0) WritePng(im, Numbered(count_));
      if (!video_file_.empty()) WriteVideoFrame(im);
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (last_) WritePng(*last_, file_);
    if (video_) video_->release();
    video_.reset();
    Log(rsoi::LogLevel::kInfo, std::to_string(count_) + " images received, " + std::to_string(written_) +
                                   " files written" + (last_ ? ", the last as " + file_ : ", none received"));
    return rsoi::CallbackReturn::kSuccess;
  }

  void OnSafeState() override {
    if (video_) video_->release();
  }

 private:
  std::string Numbered(std::uint64_t n) const {
    const std::filesystem::path p(file_);
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%06llu", static_cast<unsigned long long>(n));
    return (p.parent_path() / (p.stem().string() + buf + ext_)).string();
  }

  void WritePng(const rsoi::msg::Image& im, const std::string& name) {
    std::string why;
    auto m = ToWritable(im, &why);
    if (!m) return Warn(why);
    // PNG holds 8 and 16 bits; float images (disparity, depth) go to 32-bit TIFF or PFM, and PFM
    // holds floats only.
    if (m->depth() == CV_32F && ext_ == ".png")
      return Warn(im.encoding + " images need a .tiff or .pfm file, not .png");
    if (ext_ == ".pfm" && m->depth() != CV_32F) m->convertTo(*m, CV_32F);
    const std::string path = OutputPath(name);
    if (!cv::imwrite(path, *m)) throw std::runtime_error("cannot write " + path);
    ++written_;
  }

  void WriteVideoFrame(const rsoi::msg::Image& im) {
    std::string why;
    auto m = ToWritable(im, &why);
    if (!m) return Warn(why);
    if (m->channels() == 4) cv::cvtColor(*m, *m, cv::COLOR_BGRA2BGR);
    if (m->channels() == 1 && m->depth() == CV_8U) cv::cvtColor(*m, *m, cv::COLOR_GRAY2BGR);
    if (m->channels() != 3 || m->depth() != CV_8U) return Warn("only 8-bit images go to the video");
    if (!video_) {
      const std::string path = OutputPath(video_file_);
      // OpenCV's own MJPEG encoder needs no codec library; other fourccs go to whatever backend has one.
      video_.emplace(path, mjpeg_ ? cv::CAP_OPENCV_MJPEG : cv::CAP_ANY, fourcc_, fps_, m->size(), true);
      if (!video_->isOpened())
        throw std::runtime_error("cannot open the video " + path + " for writing with this fourcc");
      size_ = m->size();
    }
    if (m->size() != size_) return Warn("image size changed; the video keeps its first size and skips the frame");
    video_->write(*m);
  }

  void Warn(const std::string& why) {
    if (!warned_) Log(rsoi::LogLevel::kWarn, why + " (said once)");
    warned_ = true;
  }

  rsoi::InputPort<rsoi::msg::Image>& in_;
  std::string file_;
  std::string ext_ = ".png";
  int every_ = 0;
  std::string video_file_;
  int fourcc_ = 0;
  bool mjpeg_ = false;
  double fps_ = 30.0;
  std::uint64_t count_ = 0;
  std::uint64_t written_ = 0;
  std::optional<rsoi::msg::Image> last_;
  std::optional<cv::VideoWriter> video_;
  cv::Size size_;
  bool warned_ = false;
};

}  // namespace

RSOI_PLUGIN(ImageWriter, "image_writer", "1.0.0")
