#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "rsoi/estimation/contact_session.hpp"

namespace rsoi::estimation {
namespace {

using V = Eigen::Vector3d;

TEST(ContactSession, IndentationIsDepthAlongThePushDirectionFromTheOnsetPoint) {
  ContactSession s;
  s.Configure({});  // push down (-z)
  EXPECT_EQ(s.Update(false, V(0, 0, 0.01), V::Zero(), V::Zero()), SessionEvent::kNone);
  EXPECT_EQ(s.Update(true, V(0.01, 0.02, 0.0), V(0, 0, -0.01), V(0, 0, 0.05)), SessionEvent::kOnset);
  EXPECT_EQ(s.location(), V(0.01, 0.02, 0.0));
  EXPECT_DOUBLE_EQ(s.indentation().x, 0.0);
  EXPECT_DOUBLE_EQ(s.indentation().xdot, 0.01);
  EXPECT_DOUBLE_EQ(s.indentation().f, 0.05);  // the tissue pushes the tool up: +z on the tool
  EXPECT_DOUBLE_EQ(s.indentation().f_onset, 0.05);
  EXPECT_EQ(s.Update(true, V(0.012, 0.02, -0.003), V(0, 0, -0.005), V(0.1, 0, 0.8)), SessionEvent::kNone);
  EXPECT_DOUBLE_EQ(s.indentation().x, 0.003);  // lateral motion does not count
  EXPECT_DOUBLE_EQ(s.indentation().xdot, 0.005);
  EXPECT_DOUBLE_EQ(s.indentation().f, 0.8);
  EXPECT_DOUBLE_EQ(s.indentation().f_onset, 0.05);
  EXPECT_EQ(s.location(), V(0.01, 0.02, 0.0));  // fixed at onset
  EXPECT_EQ(s.Update(false, V(0, 0, 0.01), V::Zero(), V::Zero()), SessionEvent::kRelease);
  EXPECT_FALSE(s.in_contact());
}

TEST(ContactSession, TheAxisCanComeFromTheForceAtContact) {
  ContactSession s;
  AxisConfig a;
  a.from_force_at_contact = true;
  s.Configure(a);
  EXPECT_EQ(s.Update(true, V::Zero(), V::Zero(), V(0.3, 0, 0.4)), SessionEvent::kOnset);
  EXPECT_TRUE(s.direction().isApprox(V(-0.6, 0, -0.8)));
  s.Update(true, V(-0.006, 0, -0.008), V::Zero(), V(0.6, 0, 0.8));
  EXPECT_NEAR(s.indentation().x, 0.01, 1e-12);
  EXPECT_NEAR(s.indentation().f, 1.0, 1e-12);
  s.Release();
  s.Update(true, V::Zero(), V::Zero(), V(0, 0, 0.001));  // too small: the fixed axis
  EXPECT_EQ(s.direction(), V(0, 0, -1));
}

TEST(ContactSession, TheAxisCanFollowTheSummedForceAlongASlope) {
  // A surface tilted by 30 degrees about y (normal (sin 30, 0, cos 30)); the tool is pushed
  // straight down and slides 1 mm down the slope. Along the normal the indentation is what the
  // tissue feels; the vertical axis would read cos 30 of it and less than the normal force.
  ContactSession s;
  AxisConfig a;
  a.follow_force = true;
  s.Configure(a);
  const V normal(0.5, 0, std::sqrt(3.0) / 2.0);
  EXPECT_EQ(s.Update(true, V::Zero(), V::Zero(), 0.05 * normal + V(0.004, -0.003, 0)), SessionEvent::kOnset);
  EXPECT_GT((s.direction() + normal).norm(), 1e-3) << "onset noise tilts the first estimate";
  const V slide = V(std::sqrt(3.0) / 2.0, 0, -0.5) * 0.001;  // along the surface, downhill
  const V indent = -normal * 0.002;
  for (int k = 1; k <= 200; ++k)
    s.Update(true, indent * (k / 200.0) + slide * (k / 200.0), V::Zero(), normal * (0.005 * k));
  EXPECT_LT((s.direction() + normal).norm(), 1e-3);
  EXPECT_NEAR(s.indentation().x, 0.002, 2e-6) << "sliding along the surface is not indentation";
  EXPECT_NEAR(s.indentation().f, 1.0, 1e-3);
}

TEST(ContactSession, AZeroDirectionIsRefused) {
  ContactSession s;
  AxisConfig a;
  a.push_direction = V::Zero();
  EXPECT_THROW(s.Configure(a), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::estimation
