// sink/cloud_writer: PointCloud ports to PCD or PLY files with PCL's io. See README.md.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <rsoi/rsoi.hpp>

namespace {

class CloudWriter final : public rsoi::Component {
 public:
  CloudWriter() : in_(DeclareInput<rsoi::msg::PointCloud>("cloud", {.units = "m", .doc = "Clouds to write."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    file_ = config.Get<std::string>("file", instance_id() + ".pcd");
    ext_ = std::filesystem::path(file_).extension().string();
    if (ext_ != ".pcd" && ext_ != ".ply")
      config.Fail("file", "expected a file name ending in .pcd or .ply, got \"" + file_ + "\"");
    every_ = config.Get<int>("every");
    binary_ = config.Get<bool>("binary");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    count_ = written_ = 0;
    last_.reset();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    while (in_.Read() == rsoi::ReadStatus::kNew) {
      ++count_;
      last_ = in_.value();  // shares the points, no copy
      if (every_ > 0 && (count_ - 1) % static_cast<std::uint64_t>(every_) == 0) Write(*last_, Numbered(count_));
    }
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (last_) Write(*last_, file_);
    Log(rsoi::LogLevel::kInfo, std::to_string(count_) + " clouds received, " + std::to_string(written_) +
                                   " files written" + (last_ ? ", the last as " + file_ : ", none received"));
    return rsoi::CallbackReturn::kSuccess;
  }

 private:
  std::string Numbered(std::uint64_t n) const {
    const std::filesystem::path p(file_);
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%06llu", static_cast<unsigned long long>(n));
    return (p.parent_path() / (p.stem().string() + buf + ext_)).string();
  }

  // The richest PCL point type the cloud fills: normals and rgb when it has them.
  template <class P>
  void Save(const pcl::PointCloud<P>& cloud, const std::string& path) {
    const int rc = ext_ == ".pcd"
                       ? (binary_ ? pcl::io::savePCDFileBinary(path, cloud) : pcl::io::savePCDFileASCII(path, cloud))
                       : pcl::io::savePLYFile(path, cloud, binary_);
    if (rc != 0) throw std::runtime_error("cannot write " + path);
    ++written_;
  }

  template <class P>
  pcl::PointCloud<P> Convert(const rsoi::msg::PointCloudData& d, bool normals, bool rgb) {
    pcl::PointCloud<P> out;
    out.resize(d.size());
    out.width = static_cast<std::uint32_t>(d.size());
    out.height = 1;
    out.is_dense = true;
    for (std::size_t i = 0; i < d.size(); ++i) {
      P& p = out[i];
      p.x = d.xyz[i].x(), p.y = d.xyz[i].y(), p.z = d.xyz[i].z();
      out.is_dense = out.is_dense && d.xyz[i].allFinite();
      if constexpr (requires { p.normal_x; }) {
        if (normals) p.normal_x = d.normals[i].x(), p.normal_y = d.normals[i].y(), p.normal_z = d.normals[i].z();
      }
      if constexpr (requires { p.r; }) {
        if (rgb) p.r = d.rgb[i][0], p.g = d.rgb[i][1], p.b = d.rgb[i][2];
      }
    }
    return out;
  }

  void Write(const rsoi::msg::PointCloud& cloud, const std::string& name) {
    static const rsoi::msg::PointCloudData kEmpty;
    const rsoi::msg::PointCloudData& d = cloud.data ? *cloud.data : kEmpty;
    const bool normals = !d.normals.empty() && d.normals.size() == d.size();
    const bool rgb = !d.rgb.empty() && d.rgb.size() == d.size();
    const std::string path = OutputPath(name);
    if (normals && rgb) {
      Save(Convert<pcl::PointXYZRGBNormal>(d, true, true), path);
    } else if (normals) {
      Save(Convert<pcl::PointNormal>(d, true, false), path);
    } else if (rgb) {
      Save(Convert<pcl::PointXYZRGB>(d, false, true), path);
    } else {
      Save(Convert<pcl::PointXYZ>(d, false, false), path);
    }
  }

  rsoi::InputPort<rsoi::msg::PointCloud>& in_;
  std::string file_;
  std::string ext_ = ".pcd";
  int every_ = 0;
  bool binary_ = true;
  std::uint64_t count_ = 0;
  std::uint64_t written_ = 0;
  std::optional<rsoi::msg::PointCloud> last_;
};

}  // namespace

RSOI_PLUGIN(CloudWriter, "cloud_writer", "1.0.0")
