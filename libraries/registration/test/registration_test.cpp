#include "rsoi/registration/registration.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace {

using rsoi::registration::FitRigid;
using rsoi::registration::LocalFrameFromThreePoints;

Eigen::Isometry3d KnownPose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.5, 1.0).normalized()) *
                Eigen::AngleAxisd(2.4, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.07, -0.31, 0.42);
  return t;
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(LocalFrame, AxesFollowTheThreeMeasuredPoints) {
  const Eigen::Vector3d o(0.01, 0.02, 0.03);
  const Eigen::Vector3d x = o + Eigen::Vector3d(0.05, 0.0, 0.0);
  // p_y need not be on the y axis: only its side of the x axis and the plane matter.
  const Eigen::Vector3d y = o + Eigen::Vector3d(0.02, 0.04, 0.0);
  const Eigen::Isometry3d local = LocalFrameFromThreePoints(o, x, y);
  EXPECT_TRUE(local.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_TRUE(local.translation().isApprox(o));
  // ^L P = R^T (^R P - P_o)
  const Eigen::Vector3d p_local = local.inverse() * Eigen::Vector3d(0.03, 0.05, 0.03);
  EXPECT_NEAR(p_local.x(), 0.02, 1e-12);
  EXPECT_NEAR(p_local.y(), 0.03, 1e-12);
  EXPECT_NEAR(p_local.z(), 0.0, 1e-12);
}

TEST(LocalFrame, RecoversARotatedFrameWithinTheTipNoise) {
  const Eigen::Isometry3d truth = KnownPose();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0005);  // 0.5 mm per axis at the tip
  auto measure = [&](const Eigen::Vector3d& local) {
    return Eigen::Vector3d(truth * local + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  };
  const Eigen::Isometry3d est =
      LocalFrameFromThreePoints(measure({0, 0, 0}), measure({0.1, 0, 0}), measure({0, 0.08, 0}));
  // 0.5 mm over a 0.08..0.1 m baseline: about 0.5/80 rad; allow 4 sigma.
  EXPECT_LT(AngleBetween(est.linear(), truth.linear()), 4.0 * 0.0005 * std::sqrt(2.0) / 0.08);
  EXPECT_LT((est.translation() - truth.translation()).norm(), 4.0 * 0.0005 * std::sqrt(3.0));
  EXPECT_TRUE((est.linear().transpose() * est.linear()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(est.linear().determinant(), 1.0, 1e-12);
}

TEST(LocalFrame, CollinearPointsAreRefusedWithTheReason) {
  try {
    (void)LocalFrameFromThreePoints({0, 0, 0}, {0.1, 0, 0}, {0.05, 0.0000001, 0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nearly collinear"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)LocalFrameFromThreePoints({0, 0, 0}, {0, 0, 0}, {0, 0.1, 0}), std::invalid_argument);
}

TEST(RigidFit, ExactPointsGiveTheTransformAndZeroResidual) {
  const Eigen::Isometry3d truth = KnownPose();
  const std::vector<Eigen::Vector3d> src = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.08, 0.01}, {0.03, 0.02, 0.05}};
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.emplace_back(truth * p);
  const auto fit = FitRigid(src, dst);
  EXPECT_TRUE(fit.transform.matrix().isApprox(truth.matrix(), 1e-9));
  EXPECT_LT(fit.rms_m, 1e-12);
  EXPECT_EQ(fit.count, 4);
  ASSERT_EQ(fit.residuals_m.size(), 4u);
}

TEST(RigidFit, RecoversAKnownTransformWithinTheNoise) {
  const Eigen::Isometry3d truth = KnownPose();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> where(-0.05, 0.05);
  const double sigma = 0.001;  // 1 mm per axis on the measured side
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3d> src;
  std::vector<Eigen::Vector3d> dst;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d p(where(rng), where(rng), 0.5 * where(rng));
    src.push_back(p);
    dst.emplace_back(truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const auto fit = FitRigid(src, dst);
  // The translation error of the centroid is about sigma / sqrt(N) per axis; the rotation about
  // sigma / (spread sqrt(N)). Bounds at about 4 standard errors.
  EXPECT_LT((fit.transform.translation() - truth.translation()).norm(), 4.0 * sigma * std::sqrt(3.0 / 20.0) + 0.002);
  EXPECT_LT(AngleBetween(fit.transform.linear(), truth.linear()), 4.0 * sigma / (0.02 * std::sqrt(20.0)));
  // The residual estimates the noise: E|e|^2 = 3 sigma^2 (N - 6)/N for a 6-dof fit.
  EXPECT_GT(fit.rms_m, 0.6 * sigma * std::sqrt(3.0));
  EXPECT_LT(fit.rms_m, 1.3 * sigma * std::sqrt(3.0));
  EXPECT_NEAR(fit.transform.linear().determinant(), 1.0, 1e-12);
  // A point away from the fiducials maps to within a few noise levels of the truth.
  const Eigen::Vector3d probe(0.02, -0.03, 0.01);
  EXPECT_LT((fit.transform * probe - truth * probe).norm(), 4.0 * sigma);
}

TEST(RigidFit, PlanarFiducialsDoNotReflect) {
  // Coplanar points admit a reflection with the same error; the fit must return a rotation.
  const Eigen::Isometry3d truth = KnownPose();
  std::vector<Eigen::Vector3d> src = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}, {0.05, 0.02, 0}};
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.emplace_back(truth * p);
  const auto fit = FitRigid(src, dst);
  EXPECT_NEAR(fit.transform.linear().determinant(), 1.0, 1e-9);
  EXPECT_TRUE(fit.transform.matrix().isApprox(truth.matrix(), 1e-9));
}

TEST(RigidFit, BadInputIsRefusedWithTheReason) {
  EXPECT_THROW((void)FitRigid({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW((void)FitRigid({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  try {
    (void)FitRigid({{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}}, {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)FitRigid({{0, 0, 0}, {0.1, 0, 0}, {0, NAN, 0}}, {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}}),
               std::invalid_argument);
}

TEST(Frames, CameraFromLocalComposesLikeSection5) {
  const Eigen::Isometry3d camera_in_robot = KnownPose();
  Eigen::Isometry3d local_in_robot = Eigen::Isometry3d::Identity();
  local_in_robot.translation() = Eigen::Vector3d(-0.05, -0.04, -0.03);
  const Eigen::Vector3d p_local(0.01, 0.02, 0.0);
  const Eigen::Vector3d p_robot = local_in_robot * p_local;
  const Eigen::Vector3d p_camera = camera_in_robot.inverse() * p_robot;
  EXPECT_TRUE((rsoi::registration::LocalInCamera(camera_in_robot, local_in_robot) * p_local).isApprox(p_camera));
  const auto msg = rsoi::registration::ToTransform(camera_in_robot, "robot", "camera_left");
  EXPECT_EQ(msg.header.frame_id, "robot");
  EXPECT_EQ(msg.child_frame_id, "camera_left");
  EXPECT_TRUE(msg.ToIsometry().matrix().isApprox(camera_in_robot.matrix(), 1e-12));
}

}  // namespace
