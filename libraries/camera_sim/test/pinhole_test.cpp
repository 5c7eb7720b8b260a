// The simulated stereo head's pinhole model: the optical frame LookAt builds, projection and
// back-projection, the right camera of the rectified pair, the CameraInfo it publishes.
#include "rsoi/camera_sim/pinhole.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace rsoi::camera_sim {
namespace {

// stereo_camera_sim's default view (its plugin.json defaults).
Pinhole DefaultLeft(int width, int height) {
  const auto pose = LookAt({0.07, -0.34, 0.5}, {0.07, 0.06, 0.015}, {0, 0, 1});
  return MakePinhole(width, height, FocalFromFov(width, 66.0), pose);
}

TEST(CameraSimPinhole, LookAtGivesAnOpticalFrameWithUpAtTheTopOfTheImage) {
  const auto pose = LookAt({0, 0, 1}, {0, 0, 0}, {0, 1, 0});
  EXPECT_TRUE(pose.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1)));  // forward
  EXPECT_TRUE(pose.linear().col(0).isApprox(Eigen::Vector3d(1, 0, 0)));   // right
  EXPECT_TRUE(pose.linear().col(1).isApprox(Eigen::Vector3d(0, -1, 0)));  // down
  EXPECT_THROW(LookAt({0, 0, 1}, {0, 0, 0}, {0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(LookAt({0, 0, 1}, {0, 0, 1}, {0, 1, 0}), std::invalid_argument);
}

TEST(CameraSimPinhole, ProjectAndBackProjectAreInverseAndTheRightCameraIsShiftedAlongX) {
  const Pinhole left = DefaultLeft(640, 384);
  const Eigen::Vector3d p(0.05, 0.07, 0.02);
  const auto uvz = left.Project(p);
  ASSERT_TRUE(uvz);
  EXPECT_TRUE(left.BackProject((*uvz)[0], (*uvz)[1], (*uvz)[2]).isApprox(p, 1e-12));
  EXPECT_TRUE(left.RayDirection((*uvz)[0], (*uvz)[1]).isApprox((p - left.origin()).normalized(), 1e-12));
  const Pinhole right = RightOf(left, 0.12);
  const auto r = right.Project(p);
  ASSERT_TRUE(r);
  EXPECT_NEAR((*uvz)[0] - (*r)[0], left.fx * 0.12 / (*uvz)[2], 1e-9) << "disparity = f B / Z";
  EXPECT_NEAR((*uvz)[1], (*r)[1], 1e-9) << "rectified: same row";
  EXPECT_NEAR(FocalFromFov(1280, 90.0), 640.0, 1e-9);
}

TEST(CameraSimPinhole, CameraInfoIsTheRosPinholeOfTheLeftCameraWithTheBaseline) {
  const Pinhole left = DefaultLeft(640, 384);
  const msg::CameraInfo info = MakeCameraInfo(left, 0.12);
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 384u);
  EXPECT_EQ(info.k, (std::array<double, 9>{left.fx, 0, 319.5, 0, left.fy, 191.5, 0, 0, 1}));
  EXPECT_EQ(info.p, (std::array<double, 12>{left.fx, 0, 319.5, 0, 0, left.fy, 191.5, 0, 0, 0, 1, 0}));
  EXPECT_EQ(info.r, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(info.d, (std::vector<double>{0, 0, 0, 0, 0}));
  EXPECT_EQ(info.baseline_m, 0.12);
}

}  // namespace
}  // namespace rsoi::camera_sim
