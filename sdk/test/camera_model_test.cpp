// The CameraInfo camera models with ROS image_geometry's semantics: P projects (not K), the
// baseline is -P_right(0,3) / P_right(0,0), R turns camera-frame points into the rectified frame,
// and rectify / unrectify undo each other through K and D.
#include "rsoi/msg/camera_model.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace rsoi::msg {
namespace {

// A calibrated left camera as cv::stereoRectify gives it: raw K and D differ from the rectified P,
// and R is a small rotation (about 1.7 degrees).
CameraInfo Calibrated() {
  CameraInfo c;
  c.width = 640;
  c.height = 480;
  c.k = {532.8, 0, 342.5, 0, 532.9, 233.9, 0, 0, 1};
  c.d = {-0.28, 0.09, 0.0012, -0.0003, 0.0};
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) c.r[static_cast<std::size_t>(3 * i + j)] = r(i, j);
  }
  c.p = {480.0, 0, 310.0, 0, 0, 480.0, 240.0, 0, 0, 0, 1, 0};
  c.baseline_m = 0.0333;
  return c;
}

TEST(PinholeCameraModel, ProjectsWithPNotK) {
  const PinholeCameraModel m(Calibrated());
  const Eigen::Vector2d uv = m.Project3dToPixel({0.1, -0.05, 0.5});
  EXPECT_DOUBLE_EQ(uv.x(), 480.0 * 0.2 + 310.0);  // 406, where K would say 449.06
  EXPECT_DOUBLE_EQ(uv.y(), 480.0 * -0.1 + 240.0);
  EXPECT_EQ(m.fx(), 480.0);
  EXPECT_EQ(m.cy(), 240.0);
  EXPECT_EQ(m.K()(0, 2), 342.5);
  EXPECT_TRUE(m.distorted());
  EXPECT_TRUE(std::isnan(m.Project3dToPixel({0.1, 0.0, -0.5}).x())) << "behind the camera";
}

TEST(PinholeCameraModel, TheRayThroughAPixelProjectsBackOntoIt) {
  const PinholeCameraModel left(Calibrated());
  const Eigen::Vector2d uv(123.4, 401.2);
  const Eigen::Vector3d ray = left.ProjectPixelTo3dRay(uv);
  EXPECT_EQ(ray.z(), 1.0);
  EXPECT_NEAR(ray.x(), (123.4 - 310.0) / 480.0, 1e-15);
  for (double z : {0.1, 0.37, 2.0}) EXPECT_LT((left.Project3dToPixel(z * ray) - uv).norm(), 1e-9) << z;
  // The right camera (Tx = -fx B): ROS's ray is the z = 1 point that projects onto the pixel.
  CameraInfo info = Calibrated();
  info.p[3] = -480.0 * 0.0333;
  const PinholeCameraModel right(info);
  EXPECT_LT((right.Project3dToPixel(right.ProjectPixelTo3dRay(uv)) - uv).norm(), 1e-9);
}

TEST(PinholeCameraModel, CameraPointsAreRotatedByRIntoTheRectifiedFrameBeforeProjecting) {
  const PinholeCameraModel m(Calibrated());
  const Eigen::Vector3d p_camera(0.02, 0.01, 0.4);
  const Eigen::Vector3d p_rect = m.CameraToRectified(p_camera);
  EXPECT_GT((p_rect - p_camera).norm(), 1e-3) << "R is not the identity here";
  EXPECT_LT((m.RectifiedToCamera(p_rect) - p_camera).norm(), 1e-15);
  EXPECT_EQ(m.ProjectCameraPoint(p_camera), m.Project3dToPixel(p_rect));
}

TEST(PinholeCameraModel, RectifyAndUnrectifyUndoEachOtherAndUndistortWithKAndD) {
  const PinholeCameraModel m(Calibrated());
  for (const Eigen::Vector2d& raw :
       {Eigen::Vector2d(342.5, 233.9), Eigen::Vector2d(100, 80), Eigen::Vector2d(600, 420)}) {
    const Eigen::Vector2d rect = m.RectifyPoint(raw);
    EXPECT_LT((m.UnrectifyPoint(rect) - raw).norm(), 1e-6) << raw.transpose();
  }
  // The principal point of K is on the optical axis: rectified, it is R's image of (0, 0, 1).
  const Eigen::Vector2d centre = m.RectifyPoint({342.5, 233.9});
  const Eigen::Vector2d expected = m.Project3dToPixel(m.CameraToRectified(Eigen::Vector3d::UnitZ()));
  EXPECT_LT((centre - expected).norm(), 1e-9);
  // Barrel distortion (k1 < 0) pulls a raw corner pixel inwards: rectified, it moves outwards.
  const Eigen::Vector2d corner = m.RectifyPoint({20, 20});
  EXPECT_LT(corner.x(), m.Project3dToPixel(m.CameraToRectified(m.K().inverse() * Eigen::Vector3d(20, 20, 1))).x());
}

TEST(PinholeCameraModel, WithoutDistortionRectifyingIsRThenP) {
  CameraInfo c = Calibrated();
  c.d.assign(5, 0.0);
  const PinholeCameraModel m(c);
  EXPECT_FALSE(m.distorted());
  const Eigen::Vector2d raw(200, 300);
  const Eigen::Vector3d ray = m.K().inverse() * Eigen::Vector3d(raw.x(), raw.y(), 1.0);
  EXPECT_LT((m.RectifyPoint(raw) - m.ProjectCameraPoint(ray)).norm(), 1e-9);
}

TEST(PinholeCameraModel, RefusesUnusableCameraInfoNamingTheField) {
  CameraInfo c = Calibrated();
  c.p[0] = 0.0;
  EXPECT_EQ(PinholeCameraModel::Check(c), "camera_info: p[0] (fx): expected a number > 0, got 0.000000");
  try {
    const PinholeCameraModel m(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "camera_info: p[0] (fx): expected a number > 0, got 0.000000");
  }
  c = Calibrated();
  c.r[0] = 2.0;
  EXPECT_EQ(PinholeCameraModel::Check(c), "camera_info: r: expected a rotation matrix (row-major, R R^T = I, det +1)");
  c = Calibrated();
  c.k[0] = 0.0;
  EXPECT_EQ(
      PinholeCameraModel::Check(c),
      "camera_info: k[0] (fx): expected K with fx, fy > 0 (d is not zero: K is needed to undistort), got 0.000000");
  c.d.assign(5, 0.0);
  EXPECT_EQ(PinholeCameraModel::Check(c), "") << "K is not needed without distortion";
}

TEST(StereoCameraModel, TheBaselineIsMinusPRightTxOverFx) {
  CameraInfo right = Calibrated();
  right.p[3] = -480.0 * 0.05;
  const StereoCameraModel two(Calibrated(), right);
  EXPECT_DOUBLE_EQ(two.baseline(), 0.05) << "from P_right, not from baseline_m (0.0333)";
  const StereoCameraModel one = StereoCameraModel::FromLeft(Calibrated());
  EXPECT_DOUBLE_EQ(one.baseline(), 0.0333);
  EXPECT_DOUBLE_EQ(one.right().Tx(), -480.0 * 0.0333);
  EXPECT_EQ(one.right().cx(), one.left().cx());
}

TEST(StereoCameraModel, TriangulatesWhatItProjectsIntoBothImages) {
  CameraInfo right = Calibrated();
  right.p[2] = 305.0;  // cx_r != cx_l: disparity is measured beyond cx_l - cx_r
  right.p[3] = -480.0 * 0.0333;
  const StereoCameraModel m(Calibrated(), right);
  const Eigen::Vector3d p_camera(0.015, -0.02, 0.34);
  const Eigen::Vector2d l = m.ProjectCameraPoint(p_camera, false);
  const Eigen::Vector2d r = m.ProjectCameraPoint(p_camera, true);
  EXPECT_NEAR(l.y(), r.y(), 1e-9) << "rectified: one row";
  const Eigen::Vector3d p_rect = m.left().CameraToRectified(p_camera);
  EXPECT_NEAR(l.x() - r.x(), 480.0 * 0.0333 / p_rect.z() + 5.0, 1e-9) << "d = fx B / Z + (cx_l - cx_r)";
  EXPECT_NEAR(m.GetZ(l.x() - r.x()), p_rect.z(), 1e-12);
  EXPECT_NEAR(m.GetDisparity(p_rect.z()), l.x() - r.x(), 1e-9);
  EXPECT_LT((m.ProjectDisparityTo3d(l, l.x() - r.x()) - p_rect).norm(), 1e-12);
  ASSERT_TRUE(m.Triangulate(l, r));
  EXPECT_LT((*m.Triangulate(l, r) - p_rect).norm(), 1e-12);
  EXPECT_LT((*m.TriangulateToCamera(l, r) - p_camera).norm(), 1e-12);
  EXPECT_FALSE(m.Triangulate(r, l)) << "a negative disparity is no point";
  EXPECT_TRUE(std::isnan(m.GetZ(5.0))) << "zero disparity beyond cx_l - cx_r: infinitely far";
}

TEST(StereoCameraModel, TriangulatesARectifiedPairAsZEqualsFBOverDAtTheMeanRow) {
  CameraInfo c;
  c.k = {500, 0, 320, 0, 500, 192, 0, 0, 1};
  c.p = {500, 0, 320, 0, 0, 500, 192, 0, 0, 0, 1, 0};
  c.baseline_m = 0.12;
  const auto p = StereoCameraModel::FromLeft(c).Triangulate({400, 199}, {300, 201});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->z(), 500 * 0.12 / 100.0, 1e-12);
  EXPECT_NEAR(p->x(), 80.0 * 0.6 / 500.0, 1e-12);
  EXPECT_NEAR(p->y(), 8.0 * 0.6 / 500.0, 1e-12);
}

TEST(StereoCameraModel, RefusesAPairWithoutABaselineNamingTheCamera) {
  CameraInfo c = Calibrated();
  c.baseline_m = 0.0;
  EXPECT_EQ(StereoCameraModel::CheckLeft(c),
            "right camera_info: p[3] (Tx = -fx * baseline): expected < 0 (a baseline > 0), got 0.000000 (is "
            "baseline_m set?)");
  c = Calibrated();
  c.p[5] = NAN;
  EXPECT_EQ(StereoCameraModel::CheckLeft(c), "left camera_info: p[5] (fy): expected a number > 0, got nan");
  EXPECT_THROW((void)StereoCameraModel::FromLeft(c), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::msg
