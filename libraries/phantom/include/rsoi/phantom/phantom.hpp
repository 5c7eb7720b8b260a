#pragma once
/// @file
/// A tissue phantom: a smooth analytic height field over a rectangular footprint, a spherical
/// hard lump beneath it, Hunt-Crossley parameters for the soft tissue and the lump, and a seeded
/// procedural surface texture. Shared by the simulated testbed's plugins (tissue_phantom,
/// stereo_camera_sim, ...). The file format is documented in manifests/phantoms/README.md.
///
/// Local frame: origin at a footprint corner on the base plane; x in [0, width] (left/right),
/// y in [0, depth] (backward/forward), z up from the base (the table). Lengths in metres.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace rsoi::phantom {

/// f = k x^n + lambda x^n xdot (N, m, s), x = indentation along the normal.
/// Units: k in N/m^n, lambda in N s/m^(n+1), n dimensionless.
struct HuntCrossley {
  double k;
  double lambda;
  double n;
  /// The law itself, never negative (the tissue pushes, never pulls); 0 for x <= 0.
  double Force(double x, double xdot) const;
};

/// A Gaussian hill on the surface: height_m * exp(-((x-cx)/sx)^2/2 - ((y-cy)/sy)^2/2).
struct Bump {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d sigma_m = Eigen::Vector2d::Ones();
  double height_m = 0.0;
};

/// The seeded procedural texture: multi-octave value noise around a base colour plus dark spots.
struct Texture {
  std::uint64_t seed = 1;
  Eigen::Vector3d base_rgb = Eigen::Vector3d(0.8, 0.5, 0.45);
  double contrast = 0.3;     ///< peak relative brightness variation of the noise
  double feature_m = 0.004;  ///< size of the finest noise feature
  int octaves = 3;
  double spot_spacing_m = 0.006;  ///< one candidate spot per cell of this size (0: no spots)
  double spot_radius_m = 0.001;
  Eigen::Vector3d spot_rgb = Eigen::Vector3d(0.2, 0.12, 0.1);
};

/// Everything a phantom file says, in SI units. Phantom::Load fills one from JSON.
struct PhantomSpec {
  std::string name;
  std::string description;
  double width_m = 0.1;  ///< footprint along x
  double depth_m = 0.1;  ///< footprint along y
  double base_m = 0.02;  ///< height of the flat part before the hills are added
  double edge_m = 0.0;   ///< width of the smooth roll-off to 0 at the footprint border
  std::vector<Bump> bumps;
  HuntCrossley soft{0.0, 0.0, 1.0};
  HuntCrossley lump{0.0, 0.0, 1.0};
  Eigen::Vector2d lump_center_m = Eigen::Vector2d::Zero();
  double lump_radius_m = 0.01;
  double lump_depth_m = 0.01;   ///< depth of the lump's centre below the surface at lump_center_m
  double lump_blend_m = 0.002;  ///< width of the smooth soft-to-lump transition outside the radius
  Texture texture;
};

class Phantom {
 public:
  /// Reads and validates a phantom file. Throws std::runtime_error reading
  /// "<file>: <json pointer>: expected <what>, got <value>" (or the JSON syntax error).
  static Phantom Load(const std::string& path);
  /// Builds a phantom from a spec; `source` names it in error messages. Throws like Load.
  static Phantom FromSpec(PhantomSpec spec, const std::string& source = "<spec>");

  /// Surface z (m) in the local frame; 0 outside the footprint.
  double Height(double x, double y) const;
  /// dHeight/dx and dHeight/dy; zero outside the footprint.
  Eigen::Vector2d Gradient(double x, double y) const;
  /// Outward unit surface normal; +z outside the footprint.
  Eigen::Vector3d Normal(double x, double y) const;
  bool InFootprint(double x, double y) const;
  /// Smooth 0 (soft) .. 1 (lump) at `depth` m below the surface at (x, y): 1 inside the lump's
  /// sphere, smoothstep down to 0 at lump_blend_m outside it.
  double LumpFraction(double x, double y, double depth) const;
  /// Soft..lump parameters, each blended linearly by LumpFraction.
  HuntCrossley TissueAt(double x, double y, double depth) const;
  /// Surface texture colour, rgb in [0, 1], deterministic for a given texture seed.
  Eigen::Vector3d Albedo(double x, double y) const;
  /// Ray parameter t in [0, t_max] of the first crossing of the surface over the footprint along
  /// origin + t dir (local frame; dir need not be unit), or nullopt. The base plane outside the
  /// footprint is not part of the phantom.
  std::optional<double> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const;

  Eigen::Vector2d lump_center() const { return spec_.lump_center_m; }
  double lump_radius() const { return spec_.lump_radius_m; }
  double lump_depth() const { return spec_.lump_depth_m; }
  /// Bounding box (m): footprint along x and y, highest surface point along z.
  double width() const { return spec_.width_m; }
  double depth() const { return spec_.depth_m; }
  double height() const { return height_m_; }
  const std::string& name() const { return spec_.name; }
  const PhantomSpec& spec() const { return spec_; }

 private:
  explicit Phantom(PhantomSpec spec);
  /// Height and gradient in one pass (gradient may be null).
  double Surface(double x, double y, Eigen::Vector2d* gradient) const;

  PhantomSpec spec_;
  Eigen::Vector3d lump_center_3d_ = Eigen::Vector3d::Zero();
  double height_m_ = 0.0;
  double max_slope_ = 0.0;  // bound on |gradient| over the footprint, for safe ray marching
};

}  // namespace rsoi::phantom
