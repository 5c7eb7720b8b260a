// The field lists and everything derived from them: CSV, JSON, finiteness, equality, samples,
// for the standard types and for a third party's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"

namespace rsoi::msg {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
std::vector<std::string> Columns() {
  std::vector<std::string> cols;
  EXPECT_TRUE(CsvColumns(TypeOpsOf<T>(), cols));
  return cols;
}

template <class T>
std::string Row(const T& v) {
  std::string row;
  EXPECT_TRUE(AppendCsvRow(TypeOpsOf<T>(), &v, row));
  return row;
}

template <class T>
std::string Json(const T& v, JsonOptions o = {}) {
  std::string out;
  EXPECT_TRUE(AppendJson(TypeOpsOf<T>(), &v, out, o));
  return out;
}

template <class... T>
void ForEachStandard(TypeList<T...>, auto&& f) {
  (f(TypeOpsOf<T>()), ...);
}

// --- the field lists ----------------------------------------------------------------------------

/// Byte ranges of every listed field of a default value: ordered, disjoint, and leaving no gap
/// larger than alignment padding — so no member is left out of the list (one hidden in padding
/// aside) and none is listed twice.
void ExpectListsEveryMember(const TypeOps& ops) {
  const ValueDescription& d = *ops.description;
  void* v = ops.create();
  const auto* base = static_cast<const char*>(v);
  std::size_t end = 0;
  for (std::size_t i = 0; i < d.field_count; ++i) {
    const FieldDescription& f = d.fields[i];
    const auto offset = static_cast<std::size_t>(static_cast<const char*>(f.get(v)) - base);
    EXPECT_GE(offset, end) << ops.name << "." << f.name << " overlaps the field before it or is out of order";
    EXPECT_LT(offset - end, std::max<std::size_t>(f.type->align, 1))
        << ops.name << ": a member before " << f.name << " is not in the field list";
    end = offset + f.type->size;
  }
  EXPECT_LT(d.size - end, d.align) << ops.name << ": a member after the last listed field is not in the field list";
  ops.destroy(v);
}

TEST(FieldLists, EveryStandardTypeIsDescribedCompletely) {
  std::size_t n = 0;
  ForEachStandard(StandardTypeList{}, [&](const TypeOps& ops) {
    ASSERT_NE(ops.description, nullptr) << ops.name;
    ExpectListsEveryMember(ops);
    ++n;
  });
  EXPECT_EQ(n, StandardTypeNames().size());
  EXPECT_EQ(StandardTypeNames().front(), "rsoi.msg.Vector3/1");
  ASSERT_NE(StandardTypeOps("rsoi.msg.Wrench/1"), nullptr);
  EXPECT_STREQ(StandardTypeOps("rsoi.msg.Wrench/1")->name, "rsoi.msg.Wrench");
  EXPECT_EQ(StandardTypeOps("rsoi.msg.Wrench/2"), nullptr);
}

TEST(FieldLists, CompileTimeVisitorSeesNamesAndFields) {
  Wrench w;
  w.force = {1, 2, 3};
  std::vector<std::string> names;
  double sum = 0;
  ForEachField(w, [&](const char* name, const auto& field) {
    names.emplace_back(name);
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, Eigen::Vector3d>) sum += field.sum();
  });
  EXPECT_EQ(names, (std::vector<std::string>{"header", "force", "torque"}));
  EXPECT_EQ(sum, 6.0);
  static_assert(FieldCount<TissueEstimate>() == 10);
}

TEST(FieldLists, EnumsAreNamedAndUnknownValuesHaveASafeReading) {
  const ValueDescription& state = *TypeOpsOf<OperatingState>().description->fields[1].type;
  ASSERT_EQ(state.kind, ValueKind::kEnum);
  EXPECT_EQ(state.enumerator_count, 4u);
  EXPECT_EQ(state.enumerators[1], "ENABLED");
  EXPECT_EQ(state.unknown_as, static_cast<std::uint8_t>(OperatingState::State::kFault));
  EXPECT_EQ(ToString(StateCommand::Command::kResume), "resume");
}

// --- CSV --------------------------------------------------------------------------------------------

TEST(Csv, WrenchColumnsAndRow) {
  EXPECT_EQ(Columns<Wrench>(), (std::vector<std::string>{"stamp_s", "seq", "frame_id", "force.x", "force.y", "force.z",
                                                         "torque.x", "torque.y", "torque.z"}));
  Wrench w;
  w.header = {1'500'000'000, "tool", 3};
  w.force = {1, -2, 0.5};
  EXPECT_EQ(Row(w), "1.500000000,3,\"tool\",1,-2,0.5,0,0,0");
}

TEST(Csv, QuaternionsAreXyzwLikeEigenAndTheWire) {
  EXPECT_EQ(Columns<Pose>(),
            (std::vector<std::string>{"stamp_s", "seq", "frame_id", "position.x", "position.y", "position.z",
                                      "orientation.x", "orientation.y", "orientation.z", "orientation.w"}));
  Pose p;
  p.orientation = Eigen::Quaterniond(0.5, 0.1, 0.2, 0.3);  // w x y z
  EXPECT_TRUE(Row(p).ends_with(",0.1,0.2,0.3,0.5"));
}

TEST(Csv, SequencesAreOneJoinedCellAndPayloadsTheirSizes) {
  TissueEstimate e;
  e.model = "hunt_crossley";
  e.parameter_names = {"k", "b"};
  e.parameters = {500, 2.5};
  EXPECT_EQ(Row(e), "0.000000000,0,\"\",\"hunt_crossley\",\"k b\",\"500 2.5\",0,0,0,0,0,0,0,0");
  EXPECT_EQ(Columns<PointCloud>(),
            (std::vector<std::string>{"stamp_s", "seq", "frame_id", "data.xyz.size", "data.normals.size",
                                      "data.rgb.size", "data.row.size", "data.col.size"}));
  PointCloud c;
  EXPECT_EQ(Row(c), "0.000000000,0,\"\",0,0,0,0,0") << "an empty payload has zero sizes";
  auto d = std::make_shared<PointCloudData>();
  d->xyz.resize(7);
  d->rgb.resize(7);
  c.data = d;
  EXPECT_EQ(Row(c), "0.000000000,0,\"\",7,0,7,0,0");
  Polygon2D poly;
  poly.points = {{1, 2}, {3, 4}};
  EXPECT_EQ(Row(poly), "0.000000000,0,\"\",\"1 2 3 4\"");
}

TEST(Csv, NestedStructsAndArraysArePaths) {
  const auto cols = Columns<StereoImage>();
  EXPECT_EQ(cols[3], "left.header.stamp_s");
  EXPECT_NE(std::find(cols.begin(), cols.end(), "right.data.size"), cols.end());
  const auto cam = Columns<CameraInfo>();
  EXPECT_NE(std::find(cam.begin(), cam.end(), "k[8]"), cam.end());
  EXPECT_NE(std::find(cam.begin(), cam.end(), "p[11]"), cam.end());
}

TEST(Csv, EveryStandardTypeHasAsManyCellsAsColumns) {
  ForEachStandard(StandardTypeList{}, [](const TypeOps& ops) {
    std::vector<std::string> cols;
    ASSERT_TRUE(CsvColumns(ops, cols));
    void* v = ops.create();
    (void)FillSample(ops, v, 3, 1000);
    std::string row;
    ASSERT_TRUE(AppendCsvRow(ops, v, row));
    // No cell of a sample contains a comma.
    EXPECT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')) + 1, cols.size())
        << ops.name << ": " << row;
    ops.destroy(v);
  });
}

TEST(Csv, QuotesInStringsAreDoubledAndEnumsNamed) {
  ModeCommand m;
  m.mode = "say \"hi\"";
  EXPECT_EQ(Row(m), "0.000000000,0,\"\",\"say \"\"hi\"\"\",0");
  OperatingState s;
  s.state = OperatingState::State::kPaused;
  EXPECT_EQ(Row(s), "0.000000000,0,\"\",\"PAUSED\",0,0");
}

struct Opaque {
  RSOI_MESSAGE_TYPE("my_lab.Opaque", 1);
  Header header;
};

TEST(Csv, TypesWithoutAFieldListAreRefused) {
  std::vector<std::string> cols;
  EXPECT_FALSE(CsvColumns(TypeOpsOf<Opaque>(), cols));
  Opaque o;
  std::string s;
  EXPECT_FALSE(AppendCsvRow(TypeOpsOf<Opaque>(), &o, s));
  EXPECT_FALSE(AppendJson(TypeOpsOf<Opaque>(), &o, s));
  EXPECT_EQ(FirstNonFinite(TypeOpsOf<Opaque>(), &o), "");
  EXPECT_FALSE(Equal(TypeOpsOf<Opaque>(), &o, &o));
}

// --- JSON -----------------------------------------------------------------------------------------

TEST(Json, FieldOrderVectorsAsObjectsEnumsByName) {
  Wrench w;
  w.header = {5, "tool", 2};
  w.force = {1, 2, kNaN};
  EXPECT_EQ(Json(w), R"({"header":{"stamp_ns":5,"frame_id":"tool","seq":2},"force":{"x":1.0,"y":2.0,"z":null},)"
                     R"("torque":{"x":0.0,"y":0.0,"z":0.0}})");
  OperatingState s;
  s.state = OperatingState::State::kEnabled;
  EXPECT_EQ(Json(s),
            R"({"header":{"stamp_ns":0,"frame_id":"","seq":0},"state":"ENABLED","is_homed":false,"is_busy":false})");
}

TEST(Json, PayloadsAreSizesUnlessAsked) {
  Image im;
  im.width = 1;
  im.height = 1;
  im.stride = 3;
  im.encoding = "rgb8";
  im.data = std::make_shared<const std::vector<std::uint8_t>>(std::vector<std::uint8_t>{'a', 'b', 'c'});
  EXPECT_NE(Json(im).find(R"("data":{"size":3})"), std::string::npos) << Json(im);
  EXPECT_NE(Json(im, {.payloads = true}).find(R"("data":"YWJj")"), std::string::npos) << Json(im, {.payloads = true});
  PointCloud c;
  EXPECT_NE(Json(c).find(R"("data":null)"), std::string::npos);
  auto d = std::make_shared<PointCloudData>();
  d->xyz = {{1, 2, 3}};
  c.data = d;
  EXPECT_NE(Json(c, {.payloads = true}).find(R"("xyz":[{"x":1.0,"y":2.0,"z":3.0}])"), std::string::npos);
}

// --- finiteness ---------------------------------------------------------------------------------

TEST(Finite, NamesTheFieldInScalarsVectorsCloudsAndMatrices) {
  Wrench w;
  EXPECT_EQ(FirstNonFinite(w), "");
  w.torque.y() = kNaN;
  EXPECT_EQ(FirstNonFinite(w), "Wrench.torque.y is NaN");
  w.torque.y() = -kInf;
  EXPECT_EQ(FirstNonFinite(w), "Wrench.torque.y is -inf");

  TissueEstimate e;
  e.parameters = {1, 2, kNaN, 4};
  EXPECT_EQ(FirstNonFinite(e), "TissueEstimate.parameters[2] is NaN");

  JointState j;
  j.effort = {0, kInf};
  EXPECT_EQ(FirstNonFinite(j), "JointState.effort[1] is inf");

  auto d = std::make_shared<PointCloudData>();
  d->xyz.assign(100, Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  d->xyz[17].y() = std::numeric_limits<float>::quiet_NaN();
  PointCloud c;
  c.data = d;
  EXPECT_EQ(FirstNonFinite(c), "PointCloud.data.xyz[17].y is NaN");

  // The scan goes in blocks of 64 values: every position of every block and of the tail, floats
  // and doubles, each kind of non-finite value, and the first of two.
  for (const std::size_t points : {1u, 21u, 22u, 43u, 1000u}) {
    for (std::size_t bad = 0; bad < points * 3; bad += (points < 50 ? 1 : 7)) {
      auto cloud = std::make_shared<PointCloudData>();
      cloud->xyz.assign(points, Eigen::Vector3f(0.1f, 0.2f, 0.3f));
      cloud->xyz[bad / 3][static_cast<int>(bad % 3)] =
          bad % 2 == 0 ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::quiet_NaN();
      if (bad + 5 < points * 3) cloud->xyz[(bad + 5) / 3][static_cast<int>((bad + 5) % 3)] = kInf;
      PointCloud pc;
      pc.data = cloud;
      const std::string want = "PointCloud.data.xyz[" + std::to_string(bad / 3) + "]." + "xyz"[bad % 3] + " is " +
                               (bad % 2 == 0 ? "-inf" : "NaN");
      ASSERT_EQ(FirstNonFinite(pc), want) << points << " points, bad value " << bad;
    }
  }
  for (const std::size_t n : {63u, 64u, 65u, 130u}) {
    for (std::size_t bad = 0; bad < n; ++bad) {
      JointState js;
      js.position.assign(n, 0.5);
      js.position[bad] = kNaN;
      ASSERT_EQ(FirstNonFinite(js), "JointState.position[" + std::to_string(bad) + "] is NaN") << n;
    }
  }

  CameraInfo cam;
  cam.k[4] = kNaN;
  EXPECT_EQ(FirstNonFinite(cam), "CameraInfo.k[4] is NaN");

  Polygon2D poly;
  poly.points = {{1, 2}, {3, kInf}};
  EXPECT_EQ(FirstNonFinite(poly), "Polygon2D.points[1].y is inf");
  EXPECT_FALSE(AllFinite(TypeOpsOf<Polygon2D>(), &poly));

  ModeCommand m;
  m.mode = "nan";
  EXPECT_EQ(FirstNonFinite(m), "") << "text is not a number";
}

// --- equality -------------------------------------------------------------------------------------

TEST(Equality, FieldWiseWithPayloadsByContent) {
  TissueEstimate a;
  a.parameters = {1, 2};
  TissueEstimate b = a;
  EXPECT_TRUE(Equal(a, b));
  b.parameters[1] = 3;
  EXPECT_FALSE(Equal(a, b));
  b = a;
  b.header.frame_id = "other";
  EXPECT_FALSE(Equal(a, b));

  PointCloud c1;
  PointCloud c2;
  EXPECT_TRUE(Equal(c1, c2));
  auto d = std::make_shared<PointCloudData>();
  d->xyz = {{1, 2, 3}};
  c1.data = d;
  EXPECT_FALSE(Equal(c1, c2)) << "empty vs a payload";
  c2.data = std::make_shared<PointCloudData>(*d);
  EXPECT_TRUE(Equal(c1, c2)) << "equal content in another buffer";
  auto e = std::make_shared<PointCloudData>(*d);
  e->xyz[0].z() = 4;
  c2.data = e;
  EXPECT_FALSE(Equal(c1, c2));

  Vector3 n;
  n.value.x() = kNaN;
  EXPECT_FALSE(Equal(n, n)) << "NaN is unequal to itself";
}

// --- samples --------------------------------------------------------------------------------------

TEST(Samples, DeterministicStampedPlausibleAndConsistent) {
  ForEachStandard(StandardTypeList{}, [](const TypeOps& ops) {
    void* a = ops.create();
    void* b = ops.create();
    ASSERT_TRUE(FillSample(ops, a, 42, 7'000'000));
    ASSERT_TRUE(FillSample(ops, b, 42, 7'000'000));
    EXPECT_TRUE(Equal(ops, a, b)) << ops.name << ": samples are deterministic";
    EXPECT_EQ(FirstNonFinite(ops, a), "") << ops.name;
    const ValueDescription& d = *ops.description;
    const auto& h = *static_cast<const Header*>(d.fields[0].get(a));
    EXPECT_EQ(h.stamp_ns, 7'000'000) << ops.name;
    EXPECT_EQ(h.seq, 43u) << ops.name;
    EXPECT_EQ(h.frame_id, "world") << ops.name;
    ASSERT_TRUE(FillSample(ops, b, 43, 8'000'000));
    EXPECT_FALSE(Equal(ops, a, b)) << ops.name << ": the next sample differs";
    ops.destroy(a);
    ops.destroy(b);
  });
  JointState j;
  ASSERT_TRUE(FillSample(TypeOpsOf<JointState>(), &j, 0, 0));
  EXPECT_EQ(j.name.size(), j.position.size());
  EXPECT_EQ(j.name.size(), j.effort.size());
  Pose p;
  ASSERT_TRUE(FillSample(TypeOpsOf<Pose>(), &p, 17, 0));
  EXPECT_NEAR(p.orientation.norm(), 1.0, 1e-12);
  OperatingState s;
  ASSERT_TRUE(FillSample(TypeOpsOf<OperatingState>(), &s, 0, 0));
  EXPECT_EQ(s.state, OperatingState::State::kEnabled);
  PointCloud c;
  ASSERT_TRUE(FillSample(TypeOpsOf<PointCloud>(), &c, 0, 0));
  const auto* payload = c.data.get();
  ASSERT_TRUE(FillSample(TypeOpsOf<PointCloud>(), &c, 1, 0));
  EXPECT_EQ(c.data.get(), payload) << "a payload is filled once and kept";
  EXPECT_EQ(c.data->normals.size(), c.size());
}

// --- the type added with nothing but its struct, field list and IDL ------------------------------

TEST(Float64Array, EveryDerivedUse) {
  Float64Array j;  // a 2 x 3 jacobian
  j.header = {2'000'000, "psm1", 9};
  j.shape = {2, 3};
  j.data = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(Columns<Float64Array>(), (std::vector<std::string>{"stamp_s", "seq", "frame_id", "shape", "data"}));
  EXPECT_EQ(Row(j), "0.002000000,9,\"psm1\",\"2 3\",\"1 2 3 4 5 6\"");
  EXPECT_EQ(Json(j), R"({"header":{"stamp_ns":2000000,"frame_id":"psm1","seq":9},"shape":[2,3],)"
                     R"("data":[1.0,2.0,3.0,4.0,5.0,6.0]})");
  Float64Array k = j;
  EXPECT_TRUE(Equal(j, k));
  k.data[5] = kNaN;
  EXPECT_FALSE(Equal(j, k));
  EXPECT_EQ(FirstNonFinite(k), "Float64Array.data[5] is NaN");
  ASSERT_TRUE(FillSample(TypeOpsOf<Float64Array>(), &k, 0, 0));
  EXPECT_EQ(k.data.size(), 6u);
  EXPECT_NE(StandardTypeOps("rsoi.msg.Float64Array/1"), nullptr);
}

// --- a third party's types ------------------------------------------------------------------------

}  // namespace
}  // namespace rsoi::msg

namespace my_lab {

enum class Grip : std::uint8_t { kOpen, kClosed };
constexpr rsoi::EnumNames<2> RsoiDescribeEnum(Grip) { return {{"open", "closed"}, 0}; }

/// Described in place.
struct Gripper {
  RSOI_MESSAGE_TYPE("my_lab.Gripper", 1);
  rsoi::msg::Header header;
  Grip grip = Grip::kOpen;
  double jaw_m = 0.0;
  std::array<float, 2> finger_force_n{};
  std::vector<std::int32_t> ticks;
  RSOI_FIELDS(Gripper, header, grip, jaw_m, finger_force_n, ticks);
};

/// A struct someone else owns, described beside it.
struct Legacy {
  RSOI_MESSAGE_TYPE("my_lab.Legacy", 1);
  rsoi::msg::Header header;
  Eigen::Vector2f xy = Eigen::Vector2f::Zero();
  std::string label;
};
RSOI_DESCRIBE_FIELDS(Legacy, header, xy, label);

}  // namespace my_lab

namespace rsoi::msg {
namespace {

TEST(ThirdParty, OwnTypesGetEveryDerivedUse) {
  my_lab::Gripper g;
  g.grip = my_lab::Grip::kClosed;
  g.jaw_m = 0.004;
  g.ticks = {1, 2};
  EXPECT_EQ(Columns<my_lab::Gripper>(), (std::vector<std::string>{"stamp_s", "seq", "frame_id", "grip", "jaw_m",
                                                                  "finger_force_n[0]", "finger_force_n[1]", "ticks"}));
  EXPECT_EQ(Row(g), "0.000000000,0,\"\",\"closed\",0.004,0,0,\"1 2\"");
  EXPECT_EQ(Json(g), R"({"header":{"stamp_ns":0,"frame_id":"","seq":0},"grip":"closed","jaw_m":0.004,)"
                     R"("finger_force_n":[0.0,0.0],"ticks":[1,2]})");
  g.finger_force_n[1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(FirstNonFinite(g), "Gripper.finger_force_n[1] is inf");
  my_lab::Gripper h = g;
  EXPECT_TRUE(Equal(g, h));
  ASSERT_TRUE(FillSample(TypeOpsOf<my_lab::Gripper>(), &h, 0, 0));
  EXPECT_EQ(h.ticks.size(), 6u);

  my_lab::Legacy l;
  l.label = "probe";
  l.xy = {1, 2};
  EXPECT_EQ(Columns<my_lab::Legacy>(),
            (std::vector<std::string>{"stamp_s", "seq", "frame_id", "xy.x", "xy.y", "label"}));
  EXPECT_EQ(Row(l), "0.000000000,0,\"\",1,2,\"probe\"");
  EXPECT_STREQ(TypeOpsOf<my_lab::Legacy>().description->name, "Legacy");
}

}  // namespace
}  // namespace rsoi::msg
