#include "transport/received_limits.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "rsoi/msg/geometry.hpp"
#include "rsoi/msg/vision.hpp"

namespace rsoi::framework {
namespace {

msg::Image Rgb(std::uint32_t width, std::uint32_t height, std::uint32_t stride, std::size_t bytes) {
  msg::Image im;
  im.width = width;
  im.height = height;
  im.stride = stride;
  im.encoding = "rgb8";
  im.data = std::make_shared<const std::vector<std::uint8_t>>(bytes);
  return im;
}

std::string Problem(const msg::Image& im) { return ReceivedSampleProblem(TypeOpsOf<msg::Image>(), &im); }

TEST(ReceivedSampleProblem, AcceptsConsistentImagesAndEmptyOnes) {
  EXPECT_EQ(Problem(Rgb(4, 2, 12, 24)), "");
  EXPECT_EQ(Problem(Rgb(4, 2, 16, 32)), "");  // rows padded
  msg::Image no_pixels;
  no_pixels.width = 640;
  no_pixels.height = 480;
  EXPECT_EQ(Problem(no_pixels), "");
}

TEST(ReceivedSampleProblem, RefusesImagesBeyondTheLimitOrWhosePixelsDoNotFit) {
  EXPECT_EQ(Problem(Rgb(16385, 1, 49155, 49155)),
            "image width 16385 is over the limit of 16384 pixels (kMaxImageDimension in "
            "framework/common/limits.hpp; raise it there)");
  msg::Image tall;
  tall.height = 1000000;
  EXPECT_EQ(Problem(tall),
            "image height 1000000 is over the limit of 16384 pixels (kMaxImageDimension in "
            "framework/common/limits.hpp; raise it there)");
  EXPECT_EQ(Problem(Rgb(4, 2, 8, 16)), "image stride 8 is less than a row of 4 rgb8 pixels (12 bytes)");
  EXPECT_EQ(Problem(Rgb(4, 2, 12, 23)), "image has 23 bytes of pixels, expected height 2 x stride 12 = 24");
  msg::StereoImage pair;
  pair.left = Rgb(4, 2, 12, 24);
  pair.right = Rgb(4, 3, 12, 24);
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::StereoImage>(), &pair),
            "right image has 24 bytes of pixels, expected height 3 x stride 12 = 36");
}

TEST(ReceivedSampleProblem, RefusesCloudsBeyondTheLimitOrWithMismatchedPerPointArrays) {
  auto d = std::make_shared<msg::PointCloudData>();
  d->xyz.resize(3);
  d->normals.resize(3);
  msg::PointCloud c;
  c.data = d;
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::PointCloud>(), &c), "");
  d->rgb.resize(2);
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::PointCloud>(), &c),
            "point cloud of 3 points has 2 rgb (expected none or one a point)");
  d->rgb.clear();
  d->xyz.resize(10'000'001);
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::PointCloud>(), &c),
            "point cloud of 10000001 points is over the limit of 10000000 (kMaxCloudPoints in "
            "framework/common/limits.hpp; raise it there)");
  msg::PointCloud empty;
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::PointCloud>(), &empty), "");
}

TEST(ReceivedSampleProblem, RefusesNaNAndInfinitiesAnywhere) {
  msg::Pose p;
  p.position = {0.1, 0.2, 0.3};
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::Pose>(), &p), "");
  p.position.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ReceivedSampleProblem(TypeOpsOf<msg::Pose>(), &p),
            "Pose.position.y is NaN (values written by instances are finite: the sender is broken or hostile)");
  p.position.y() = 0.2;
  p.orientation.w() = -std::numeric_limits<double>::infinity();
  EXPECT_NE(ReceivedSampleProblem(TypeOpsOf<msg::Pose>(), &p).find("is -inf"), std::string::npos);
  auto d = std::make_shared<msg::PointCloudData>();
  d->xyz.assign(3, Eigen::Vector3f(0.f, 0.f, 1.f));
  d->xyz[2].z() = std::numeric_limits<float>::infinity();
  msg::PointCloud c;
  c.data = d;
  EXPECT_NE(ReceivedSampleProblem(TypeOpsOf<msg::PointCloud>(), &c).find(" is inf (values written by instances"),
            std::string::npos);
}

}  // namespace
}  // namespace rsoi::framework
