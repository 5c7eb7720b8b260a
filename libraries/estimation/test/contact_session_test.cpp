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

TEST(ContactSession, AZeroDirectionIsRefused) {
  ContactSession s;
  AxisConfig a;
  a.push_direction = V::Zero();
  EXPECT_THROW(s.Configure(a), std::invalid_argument);
}

}  // namespace
}  // namespace rsoi::estimation
