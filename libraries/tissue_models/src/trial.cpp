#include "rsoi/tissue/trial.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "csv.hpp"

namespace rsoi::tissue {
namespace {

constexpr const char* kTrialColumns = "t,x,xdot,xddot,f (optional region, contact_x, contact_y, contact_z)";

std::string Fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

Region ParseRegion(const detail::CsvFile& csv, std::size_t row, std::size_t column) {
  const std::string& cell = csv.Cell(row, column);
  if (cell == "soft") return Region::kSoft;
  if (cell == "hard") return Region::kHard;
  csv.Fail(row, column, "expected \"soft\" or \"hard\", got \"" + cell + "\"");
}

/// Rows of a csv_sink file by stamp (ns).
struct Stamped {
  detail::CsvFile csv;
  std::size_t stamp;
  std::map<std::int64_t, std::size_t> by_tick;

  Stamped(const std::filesystem::path& file, const std::string& columns)
      : csv(file), stamp(csv.Require("stamp_s", columns)) {
    for (std::size_t r = 0; r < csv.rows(); ++r) by_tick[Tick(r)] = r;
  }
  std::int64_t Tick(std::size_t row) const { return std::llround(csv.Number(row, stamp) * 1e9); }
  Eigen::Vector3d Vec(std::size_t row, const std::size_t (&cols)[3]) const {
    return {csv.Number(row, cols[0]), csv.Number(row, cols[1]), csv.Number(row, cols[2])};
  }
  std::size_t RowAt(std::int64_t tick, const Stamped& asker, std::size_t asker_row) const {
    const auto it = by_tick.find(tick);
    if (it == by_tick.end()) {
      throw TrialFormatError(csv.file() + ": no row stamped " + asker.csv.Cell(asker_row, asker.stamp) +
                             " s, needed for " + asker.csv.file() + ":" + std::to_string(asker.csv.Line(asker_row)));
    }
    return it->second;
  }
};

}  // namespace

std::string_view ToString(Region region) {
  switch (region) {
    case Region::kSoft:
      return "soft";
    case Region::kHard:
      return "hard";
    case Region::kUnknown:
      break;
  }
  return "unknown";
}

Trial ReadTrialCsv(const std::filesystem::path& file) {
  const detail::CsvFile csv(file);
  const std::size_t ct = csv.Require("t", kTrialColumns);
  const std::size_t cx = csv.Require("x", kTrialColumns);
  const std::size_t cv = csv.Require("xdot", kTrialColumns);
  const std::size_t ca = csv.Require("xddot", kTrialColumns);
  const std::size_t cf = csv.Require("f", kTrialColumns);
  const auto region = csv.Column("region");
  const std::optional<std::size_t> contact[3] = {csv.Column("contact_x"), csv.Column("contact_y"),
                                                 csv.Column("contact_z")};
  const int contact_columns = (contact[0] ? 1 : 0) + (contact[1] ? 1 : 0) + (contact[2] ? 1 : 0);
  if (contact_columns != 0 && contact_columns != 3) {
    throw TrialFormatError(file.string() + ": expected all three of contact_x, contact_y, contact_z or none, got " +
                           std::to_string(contact_columns));
  }
  if (csv.rows() == 0) throw TrialFormatError(file.string() + ": no samples after the header");
  Trial trial;
  trial.name = file.stem().string();
  trial.t.reserve(csv.rows());
  trial.samples.reserve(csv.rows());
  for (std::size_t r = 0; r < csv.rows(); ++r) {
    const double t = csv.Number(r, ct);
    if (r > 0 && !(t > trial.t.back())) {
      csv.Fail(r, ct, "expected a time after the previous row's " + Fmt(trial.t.back()) + " s, got " + Fmt(t));
    }
    trial.t.push_back(t);
    trial.samples.push_back({csv.Number(r, cx), csv.Number(r, cv), csv.Number(r, ca), csv.Number(r, cf)});
    if (region) {
      const Region here = ParseRegion(csv, r, *region);
      if (r > 0 && here != trial.region) {
        csv.Fail(r, *region,
                 "expected the same region on every row (\"" + std::string(ToString(trial.region)) +
                     "\" above), got \"" + csv.Cell(r, *region) + "\"");
      }
      trial.region = here;
    }
  }
  if (contact_columns == 3) {
    trial.contact = Eigen::Vector3d(csv.Number(0, *contact[0]), csv.Number(0, *contact[1]), csv.Number(0, *contact[2]));
  }
  return trial;
}

void WriteTrialCsv(const Trial& trial, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw TrialFormatError(file.string() + ": cannot open the file for writing");
  out << "# rsoi.palpation_trial/1: t s, x m (into the tissue from the contact point), xdot m/s, xddot m/s^2, "
         "f N (tissue on the tool, along the palpation axis)\n";
  out << "t,x,xdot,xddot,f";
  if (trial.region != Region::kUnknown) out << ",region";
  if (trial.contact) out << ",contact_x,contact_y,contact_z";
  out << '\n';
  for (std::size_t i = 0; i < trial.samples.size(); ++i) {
    const Sample& s = trial.samples[i];
    out << Fmt(trial.t[i]) << ',' << Fmt(s.x) << ',' << Fmt(s.xdot) << ',' << Fmt(s.xddot) << ',' << Fmt(s.f);
    if (trial.region != Region::kUnknown) out << ',' << ToString(trial.region);
    if (trial.contact) {
      out << ',' << Fmt(trial.contact->x()) << ',' << Fmt(trial.contact->y()) << ',' << Fmt(trial.contact->z());
    }
    out << '\n';
  }
  if (!out) throw TrialFormatError(file.string() + ": write failed");
}

CutResult CutRecording(const std::filesystem::path& dir, const CutOptions& options) {
  if (!(std::abs(options.direction.norm() - 1.0) < 1e-9)) {
    throw std::invalid_argument("CutRecording: the palpation direction must be a unit vector");
  }
  // Column names as csv_sink writes them from each message's field list.
  const Stamped position(dir / options.position_file, "stamp_s,seq,frame_id,position.x,position.y,position.z,...");
  const Stamped velocity(dir / options.velocity_file, "stamp_s,seq,frame_id,linear.x,linear.y,linear.z,...");
  const Stamped force(dir / options.force_file, "stamp_s,seq,frame_id,force.x,force.y,force.z,...");
  const Stamped contact(dir / options.contact_file,
                        "stamp_s,seq,frame_id,in_contact,location.x,location.y,location.z,normal_force");
  auto xyz = [](const Stamped& s, const std::string& field, std::size_t(&out)[3]) {
    const std::string expected = field + ".x," + field + ".y," + field + ".z";
    for (int i = 0; i < 3; ++i) out[i] = s.csv.Require(field + "." + "xyz"[i], expected);
  };
  std::size_t pc[3];
  std::size_t vc[3];
  std::size_t fc[3];
  std::size_t lc[3];
  xyz(position, "position", pc);
  xyz(velocity, "linear", vc);
  xyz(force, "force", fc);
  xyz(contact, "location", lc);
  const std::size_t in_contact = contact.csv.Require("in_contact", "in_contact,location.x,location.y,location.z");
  const Eigen::Vector3d& d = options.direction;

  CutResult result;
  int number = 0;
  std::size_t r = 0;
  while (r < contact.csv.rows()) {
    if (contact.csv.Number(r, in_contact) == 0.0) {
      ++r;
      continue;
    }
    const std::size_t begin = r;
    while (r < contact.csv.rows() && contact.csv.Number(r, in_contact) != 0.0) ++r;
    const std::size_t end = r;  // one past the last contact sample
    ++number;
    const std::string at = contact.csv.Cell(begin, contact.stamp) + " s";
    if (end - begin < options.min_samples) {
      result.skipped.push_back("contact " + std::to_string(number) + " at " + at + ": " + std::to_string(end - begin) +
                               " samples, fewer than " + std::to_string(options.min_samples));
      continue;
    }
    Trial trial;
    const Eigen::Vector3d location = contact.Vec(begin, lc);
    trial.contact = location;
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();
    for (std::size_t c = begin; c < end; ++c) {
      const std::int64_t tick = contact.Tick(c);
      const Eigen::Vector3d p = position.Vec(position.RowAt(tick, contact, c), pc);
      const Eigen::Vector3d v = velocity.Vec(velocity.RowAt(tick, contact, c), vc);
      const Eigen::Vector3d f = force.Vec(force.RowAt(tick, contact, c), fc);
      if (c == begin) origin = p;
      trial.t.push_back(static_cast<double>(tick) * 1e-9);
      trial.samples.push_back({(p - origin).dot(d), v.dot(d), 0.0, -f.dot(d)});
    }
    auto& s = trial.samples;
    const auto& t = trial.t;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const std::size_t a = i == 0 ? 0 : i - 1;
      const std::size_t b = i + 1 == s.size() ? i : i + 1;
      s[i].xddot = (s[b].xdot - s[a].xdot) / (t[b] - t[a]);
    }
    if (options.hard_center) {
      const Eigen::Vector3d w = location - *options.hard_center;
      trial.region = (w - w.dot(d) * d).norm() <= options.hard_radius ? Region::kHard : Region::kSoft;
    }
    char name[64];
    std::snprintf(name, sizeof name, "trial_%03d", number);
    trial.name = name;
    if (trial.region != Region::kUnknown) trial.name += "_" + std::string(ToString(trial.region));
    result.trials.push_back(std::move(trial));
  }
  return result;
}

}  // namespace rsoi::tissue
