#pragma once
/// @file
/// The camera models of a `CameraInfo`, with the semantics of ROS image_geometry's
/// PinholeCameraModel and StereoCameraModel, so every consumer reads K, D, R and P the same way:
///
/// - **P projects**: rectified pixels come from P (`Project3dToPixel`, `ProjectPixelTo3dRay`),
///   never from K. K and D describe the raw image; they are used only to rectify or unrectify a
///   raw pixel. For a pair that was rectified already (the simulated camera) K == P[:, 0:3] and
///   D = 0, so both read the same; for a real calibration (`rsoi-stereo-calibrate`) they differ.
/// - **Frames**: ROS's functions take points in the *rectified* left frame. RSOI's ports carry
///   points in the left *camera* (optical) frame, which R rotates into the rectified one:
///   p_rect = R p_camera (`CameraToRectified`, `RectifiedToCamera`); R = I for a rectified pair.
///   `ProjectCameraPoint` and `StereoCameraModel::TriangulateToCamera` do the whole chain.
/// - **Stereo**: a rectified pair shares rows; the right camera's P is the left's with
///   P(0,3) = -fx B, so baseline B = -P_right(0,3) / P_right(0,0) and depth Z = fx B / (d - (cx_l -
///   cx_r)) from disparity d = u_left - u_right. A CameraInfo carries one camera: the right one is
///   either given (`StereoCameraModel(left, right)`) or is the left one moved `baseline_m` along
///   +x with the same cx (`StereoCameraModel::FromLeft`, what cv::stereoRectify with
///   CALIB_ZERO_DISPARITY gives).
///
/// Everything here is pure and allocation-free once constructed (the cycle-time functions); the
/// checks that build a model return or throw a message naming the offending field.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "rsoi/msg/vision.hpp"

namespace rsoi::msg {

/// One camera of a CameraInfo (ROS image_geometry::PinholeCameraModel).
class PinholeCameraModel {
 public:
  PinholeCameraModel() = default;
  /// Throws std::invalid_argument with CheckCameraInfo's message when `info` cannot be used.
  explicit PinholeCameraModel(const CameraInfo& info) {
    if (std::string why = Check(info); !why.empty()) throw std::invalid_argument(why);
    Load(info);
  }

  /// Why `info` cannot make a model ("" when it can): P's fx, fy > 0 and finite, cx, cy finite; K's
  /// fx, fy > 0 when there is distortion to undo; R a rotation; at most 8 plumb_bob/rational
  /// coefficients. The message names the field, e.g. `camera_info: p[0] (fx): expected > 0, got 0`.
  static std::string Check(const CameraInfo& info) {
    const auto& p = info.p;
    if (!(p[0] > 0.0) || !std::isfinite(p[0])) return Bad("p[0] (fx)", "a number > 0", p[0]);
    if (!(p[5] > 0.0) || !std::isfinite(p[5])) return Bad("p[5] (fy)", "a number > 0", p[5]);
    if (!std::isfinite(p[2])) return Bad("p[2] (cx)", "a finite number", p[2]);
    if (!std::isfinite(p[6])) return Bad("p[6] (cy)", "a finite number", p[6]);
    if (!std::isfinite(p[3]) || !std::isfinite(p[7])) return Bad("p[3] (Tx) / p[7] (Ty)", "finite numbers", p[3]);
    if (info.d.size() > 8) {
      return "camera_info: d: expected at most 8 coefficients (plumb_bob or rational_polynomial), got " +
             std::to_string(info.d.size());
    }
    bool distorted = false;
    for (double k : info.d) distorted = distorted || k != 0.0;
    if (distorted && (!(info.k[0] > 0.0) || !(info.k[4] > 0.0))) {
      return Bad("k[0] (fx)", "K with fx, fy > 0 (d is not zero: K is needed to undistort)", info.k[0]);
    }
    const Eigen::Matrix3d r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(info.r.data());
    if (!r.allFinite() || !(r * r.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6) || r.determinant() < 0.0) {
      return "camera_info: r: expected a rotation matrix (row-major, R R^T = I, det +1)";
    }
    return "";
  }

  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  /// The rectified camera (from P).
  double fx() const { return p_(0, 0); }
  double fy() const { return p_(1, 1); }
  double cx() const { return p_(0, 2); }
  double cy() const { return p_(1, 2); }
  double Tx() const { return p_(0, 3); }  ///< -fx B for the right camera of a pair, 0 for the left
  double Ty() const { return p_(1, 3); }
  const Eigen::Matrix3d& K() const { return k_; }
  const Eigen::Matrix3d& R() const { return r_; }
  const Eigen::Matrix<double, 3, 4>& P() const { return p_; }
  /// True when D has a non-zero coefficient (the raw image differs from the rectified one beyond R).
  bool distorted() const { return distorted_; }

  /// Rectified pixel (u = column, v = row) of a point in the rectified frame (ROS
  /// project3dToPixel). The point must be in front of the camera (z > 0); NaN otherwise.
  Eigen::Vector2d Project3dToPixel(const Eigen::Vector3d& p_rect) const {
    if (!(p_rect.z() > 0.0)) return Eigen::Vector2d::Constant(NAN);
    return {(fx() * p_rect.x() + Tx()) / p_rect.z() + cx(), (fy() * p_rect.y() + Ty()) / p_rect.z() + cy()};
  }

  /// The point at z = 1 (rectified frame) that projects onto a rectified pixel (ROS
  /// projectPixelTo3dRay). For the left camera (Tx = Ty = 0) it is the ray through the pixel: every
  /// multiple of it projects there too.
  Eigen::Vector3d ProjectPixelTo3dRay(const Eigen::Vector2d& uv_rect) const {
    return {(uv_rect.x() - cx() - Tx()) / fx(), (uv_rect.y() - cy() - Ty()) / fy(), 1.0};
  }

  Eigen::Vector3d CameraToRectified(const Eigen::Vector3d& p_camera) const { return r_ * p_camera; }
  Eigen::Vector3d RectifiedToCamera(const Eigen::Vector3d& p_rect) const { return r_.transpose() * p_rect; }

  /// Rectified pixel of a point in the camera (optical) frame: R, then P.
  Eigen::Vector2d ProjectCameraPoint(const Eigen::Vector3d& p_camera) const {
    return Project3dToPixel(CameraToRectified(p_camera));
  }

  /// The rectified pixel of a raw pixel (ROS rectifyPoint, cv::undistortPoints(K, D, R, P)):
  /// the distortion is inverted by fixed-point iteration (20 steps, as OpenCV does with a criterion).
  Eigen::Vector2d RectifyPoint(const Eigen::Vector2d& uv_raw) const {
    const double x0 = (uv_raw.x() - k_(0, 2)) / k_(0, 0);
    const double y0 = (uv_raw.y() - k_(1, 2)) / k_(1, 1);
    Eigen::Vector2d n(x0, y0);
    if (distorted_) {
      for (int i = 0; i < 20; ++i) {
        const double r2 = n.squaredNorm();
        const double r4 = r2 * r2;
        const double r6 = r4 * r2;
        const double radial =
            (1.0 + d_[5] * r2 + d_[6] * r4 + d_[7] * r6) / (1.0 + d_[0] * r2 + d_[1] * r4 + d_[4] * r6);
        const double dx = 2.0 * d_[2] * n.x() * n.y() + d_[3] * (r2 + 2.0 * n.x() * n.x());
        const double dy = d_[2] * (r2 + 2.0 * n.y() * n.y()) + 2.0 * d_[3] * n.x() * n.y();
        n = Eigen::Vector2d((x0 - dx) * radial, (y0 - dy) * radial);
      }
    }
    return Project3dToPixel(r_ * Eigen::Vector3d(n.x(), n.y(), 1.0));
  }

  /// The raw pixel of a rectified pixel (ROS unrectifyPoint): the ray through it, rotated back by
  /// R^T, distorted with D and projected with K.
  Eigen::Vector2d UnrectifyPoint(const Eigen::Vector2d& uv_rect) const {
    const Eigen::Vector3d ray = RectifiedToCamera(ProjectPixelTo3dRay(uv_rect));
    const double x = ray.x() / ray.z();
    const double y = ray.y() / ray.z();
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    const double r6 = r4 * r2;
    const double radial = (1.0 + d_[0] * r2 + d_[1] * r4 + d_[4] * r6) / (1.0 + d_[5] * r2 + d_[6] * r4 + d_[7] * r6);
    const double xd = x * radial + 2.0 * d_[2] * x * y + d_[3] * (r2 + 2.0 * x * x);
    const double yd = y * radial + d_[2] * (r2 + 2.0 * y * y) + 2.0 * d_[3] * x * y;
    return {k_(0, 0) * xd + k_(0, 1) * yd + k_(0, 2), k_(1, 1) * yd + k_(1, 2)};
  }

 private:
  static std::string Bad(const char* field, const char* expected, double got) {
    return std::string("camera_info: ") + field + ": expected " + expected + ", got " + std::to_string(got);
  }

  void Load(const CameraInfo& info) {
    width_ = info.width;
    height_ = info.height;
    k_ = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(info.k.data());
    r_ = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(info.r.data());
    p_ = Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>(info.p.data());
    d_.fill(0.0);
    distorted_ = false;
    for (std::size_t i = 0; i < info.d.size(); ++i) {
      d_[i] = info.d[i];
      distorted_ = distorted_ || info.d[i] != 0.0;
    }
    if (!distorted_ && !(k_(0, 0) > 0.0 && k_(1, 1) > 0.0)) k_ = p_.leftCols<3>();  // nothing to undistort
  }

  std::uint32_t width_ = 0;
  std::uint32_t height_ = 0;
  Eigen::Matrix3d k_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d r_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> p_ = Eigen::Matrix<double, 3, 4>::Zero();
  std::array<double, 8> d_{};  ///< k1 k2 p1 p2 k3 k4 k5 k6 (plumb_bob: the first five)
  bool distorted_ = false;
};

/// A rectified stereo pair (ROS image_geometry::StereoCameraModel).
class StereoCameraModel {
 public:
  StereoCameraModel() = default;
  /// Both cameras; the baseline is -P_right(0,3) / P_right(0,0). Throws std::invalid_argument when
  /// either camera is unusable or the baseline is not > 0 (messages name "left"/"right" and the field).
  StereoCameraModel(const CameraInfo& left, const CameraInfo& right) {
    if (std::string why = Check(left, right); !why.empty()) throw std::invalid_argument(why);
    left_ = PinholeCameraModel(left);
    right_ = PinholeCameraModel(right);
  }

  /// The pair of an RSOI CameraInfo (the left camera and `baseline_m`): the right camera is the left
  /// one with P(0,3) = -fx baseline_m and the same cx, cy. Throws like the two-camera constructor.
  static StereoCameraModel FromLeft(const CameraInfo& left) { return StereoCameraModel(left, RightOf(left)); }

  /// Why FromLeft(left) would throw ("" when it would not).
  static std::string CheckLeft(const CameraInfo& left) { return Check(left, RightOf(left)); }

  /// Why the two-camera constructor would throw ("" when it would not).
  static std::string Check(const CameraInfo& left, const CameraInfo& right) {
    if (std::string why = PinholeCameraModel::Check(left); !why.empty()) return "left " + why;
    if (std::string why = PinholeCameraModel::Check(right); !why.empty()) return "right " + why;
    const double b = -right.p[3] / right.p[0];
    if (!(b > 0.0) || !std::isfinite(b)) {
      return "right camera_info: p[3] (Tx = -fx * baseline): expected < 0 (a baseline > 0), got " +
             std::to_string(right.p[3]) + " (is baseline_m set?)";
    }
    return "";
  }

  const PinholeCameraModel& left() const { return left_; }
  const PinholeCameraModel& right() const { return right_; }
  /// Metres; -P_right(0,3) / P_right(0,0).
  double baseline() const { return -right_.Tx() / right_.fx(); }

  /// Depth (m, rectified frame) of a disparity (px); NaN when the disparity is not beyond cx_l - cx_r.
  double GetZ(double disparity) const {
    const double d = disparity - (left_.cx() - right_.cx());
    return d > 0.0 ? -right_.Tx() / d : NAN;
  }
  /// Disparity (px) of a depth (m).
  double GetDisparity(double z) const { return -right_.Tx() / z + (left_.cx() - right_.cx()); }

  /// The rectified-frame point at a left rectified pixel with a disparity (ROS
  /// projectDisparityTo3d, X and Y along the left ray so fx != fy is handled); NaN for d <= 0.
  Eigen::Vector3d ProjectDisparityTo3d(const Eigen::Vector2d& left_uv_rect, double disparity) const {
    return left_.ProjectPixelTo3dRay(left_uv_rect) * GetZ(disparity);
  }

  /// The rectified-frame point seen at a left and a right rectified pixel: disparity u_l - u_r, at
  /// the mean of the two rows (equal on a rectified pair up to detection noise). nullopt when the
  /// disparity is not positive.
  std::optional<Eigen::Vector3d> Triangulate(const Eigen::Vector2d& left_uv, const Eigen::Vector2d& right_uv) const {
    const double z = GetZ(left_uv.x() - right_uv.x());
    if (!(z > 0.0) || !std::isfinite(z)) return std::nullopt;
    return left_.ProjectPixelTo3dRay({left_uv.x(), 0.5 * (left_uv.y() + right_uv.y())}) * z;
  }

  /// Triangulate, then rotated into the left camera (optical) frame by R^T.
  std::optional<Eigen::Vector3d> TriangulateToCamera(const Eigen::Vector2d& left_uv,
                                                     const Eigen::Vector2d& right_uv) const {
    const auto p = Triangulate(left_uv, right_uv);
    if (!p) return std::nullopt;
    return left_.RectifiedToCamera(*p);
  }

  /// Rectified pixel in the left (`right` false) or right image of a left-camera-frame point.
  Eigen::Vector2d ProjectCameraPoint(const Eigen::Vector3d& p_camera, bool right) const {
    return (right ? right_ : left_).Project3dToPixel(left_.CameraToRectified(p_camera));
  }

 private:
  static CameraInfo RightOf(const CameraInfo& left) {
    CameraInfo right = left;
    right.p[3] = left.p[3] - left.p[0] * left.baseline_m;
    return right;
  }

  PinholeCameraModel left_;
  PinholeCameraModel right_;
};

}  // namespace rsoi::msg
