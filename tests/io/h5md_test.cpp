// H5MD trajectories: the layout of DESIGN §6 checked through the HDF5 C API, exact round trips
// of frames and checkpoints, resuming with open_append, /analysis and /parameters.
#include "io/h5md.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "io/journaled_file.h"
#include "trajectory_fixture.h"

namespace flocsim {
namespace {

using test::frame_box;
using test::frame_extras;
using test::frame_state;
using test::same_bits;
using test::small_params;

constexpr const char* kScene = "name = \"tiny\"\n[fiber]\nsegments = 3\n";

// Three frames with every kind of observable, a checkpoint and an analysis record.
void write_sample(const std::string& path, const Params& p) {
  TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
  for (std::int64_t k = 0; k < 3; ++k) {
    const State s = frame_state(p, k);
    FrameObservables obs;
    obs.contacts_per_fiber = 0.5 * static_cast<double>(k);
    Mat3 stress;
    stress << 1, 2, 3, 4, 5, 6, 7, 8, 9;
    obs.stress = stress * static_cast<double>(k + 1);
    if (k != 1) obs.floc_id = {0, 0, 1, static_cast<std::int32_t>(k)};
    obs.more["friction_iterations"] = Array{{}, {static_cast<double>(2 * k)}};
    obs.more["orientation_tensor"] = Array{{3, 3}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    w.append_frame(s, frame_box(p, s), obs);
  }
  w.write_checkpoint(frame_state(p, 2), frame_extras(2));
  AnalysisRecord a;
  a.attributes["g_001L"] = 4.5;
  a.attributes["flocculated"] = std::int64_t{1};
  a.attributes["verdict"] = std::string("flocculated");
  a.datasets["r_over_L"] = Array{{3}, {0.01, 0.03, 0.05}};
  a.datasets["g"] = Array{{3}, {4.5, 2.0, 1.1}};
  a.datasets["pp"] = Array{{3, 3}, {0.5, 0, 0.2, 0, 0.1, 0, 0.2, 0, 0.4}};
  w.write_analysis(a);
  w.close();
}

// Thin HDF5 helpers for checking the file independently of the reader.
struct H5 {
  hid_t id;
  explicit H5(hid_t i) : id(i) { EXPECT_GE(i, 0); }
  ~H5() {
    if (id >= 0) H5Idec_ref(id);
  }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
};

bool has(hid_t file, const std::string& path) {
  return H5Oexists_by_name(file, path.c_str(), H5P_DEFAULT) > 0;
}

std::vector<hsize_t> dims(hid_t file, const std::string& path) {
  H5 d(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  H5 space(H5Dget_space(d.id));
  std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.id)));
  H5Sget_simple_extent_dims(space.id, out.data(), nullptr);
  return out;
}

bool has_type(hid_t file, const std::string& path, hid_t expected) {
  H5 d(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  H5 t(H5Dget_type(d.id));
  return H5Tequal(t.id, expected) > 0;
}

std::string string_attribute(hid_t file, const std::string& object, const std::string& name) {
  H5 a(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
  H5 type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id, H5T_VARIABLE);
  H5Tset_cset(type.id, H5T_CSET_UTF8);
  char* text = nullptr;
  EXPECT_GE(H5Aread(a.id, type.id, &text), 0);
  std::string s = text ? text : "";
  H5free_memory(text);
  return s;
}

std::vector<std::int64_t> integer_attribute(hid_t file, const std::string& object,
                                            const std::string& name) {
  H5 a(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
  H5 space(H5Aget_space(a.id));
  std::vector<std::int64_t> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.id)));
  EXPECT_GE(H5Aread(a.id, H5T_NATIVE_INT64, v.data()), 0);
  return v;
}

void expect_time_series(hid_t file, const std::string& group, std::vector<hsize_t> value_dims) {
  SCOPED_TRACE(group);
  ASSERT_TRUE(has(file, group + "/step"));
  ASSERT_TRUE(has(file, group + "/time"));
  ASSERT_TRUE(has(file, group + "/value"));
  EXPECT_EQ(dims(file, group + "/step"), std::vector<hsize_t>{value_dims[0]});
  EXPECT_EQ(dims(file, group + "/time"), std::vector<hsize_t>{value_dims[0]});
  EXPECT_EQ(dims(file, group + "/value"), value_dims);
  EXPECT_TRUE(has_type(file, group + "/step", H5T_STD_I64LE));
  EXPECT_TRUE(has_type(file, group + "/time", H5T_IEEE_F64LE));
  // No unit attribute on time: H5MD reads that as a reduced unit (strain here); readers such as
  // MDAnalysis refuse unit names they do not know.
  EXPECT_LE(H5Aexists_by_name(file, (group + "/time").c_str(), "unit", H5P_DEFAULT), 0);
  H5 d(H5Dopen2(file, (group + "/value").c_str(), H5P_DEFAULT));
  H5 space(H5Dget_space(d.id));
  std::vector<hsize_t> max(value_dims.size());
  H5Sget_simple_extent_dims(space.id, nullptr, max.data());
  EXPECT_EQ(max[0], H5S_UNLIMITED) << "extensible along frames";
  H5 dcpl(H5Dget_create_plist(d.id));
  EXPECT_EQ(H5Pget_layout(dcpl.id), H5D_CHUNKED);
}

bool deflated(hid_t file, const std::string& path) {
  H5 d(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  H5 dcpl(H5Dget_create_plist(d.id));
  for (int i = 0; i < H5Pget_nfilters(dcpl.id); ++i) {
    unsigned flags = 0;
    size_t n = 0;
    unsigned config = 0;
    if (H5Pget_filter2(dcpl.id, static_cast<unsigned>(i), &flags, &n, nullptr, 0, nullptr,
                       &config) == H5Z_FILTER_DEFLATE) {
      return true;
    }
  }
  return false;
}

TEST(H5md, FileHasEveryGroupDatasetAndAttributeOfTheDesign) {
  test::TempDir dir;
  const std::string path = dir.file("sample.h5");
  const Params p = small_params();
  write_sample(path, p);
  EXPECT_FALSE(std::filesystem::exists(journaled_file::journal_path(path)))
      << "a closed file leaves no journal";

  H5 f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  const hsize_t n = static_cast<hsize_t>(p.N_fib * p.N_seg);

  EXPECT_EQ(integer_attribute(f.id, "/h5md", "version"), (std::vector<std::int64_t>{1, 1}));
  EXPECT_TRUE(has(f.id, "/h5md/author"));
  EXPECT_FALSE(string_attribute(f.id, "/h5md/author", "name").empty());
  EXPECT_EQ(string_attribute(f.id, "/h5md/creator", "name"), "flocsim");
  EXPECT_FALSE(string_attribute(f.id, "/h5md/creator", "version").empty());

  expect_time_series(f.id, "/particles/segments/position", {3, n, 3});
  EXPECT_TRUE(has_type(f.id, "/particles/segments/position/value", H5T_IEEE_F64LE));
  EXPECT_TRUE(deflated(f.id, "/particles/segments/position/value"));
  EXPECT_LE(H5Aexists_by_name(f.id, "/particles/segments/position/value", "unit", H5P_DEFAULT), 0)
      << "lengths in b, a reduced unit: no unit name a reader would misread";
  expect_time_series(f.id, "/particles/segments/orientation", {3, n, 4});
  EXPECT_TRUE(has_type(f.id, "/particles/segments/orientation/value", H5T_IEEE_F64LE));
  EXPECT_TRUE(deflated(f.id, "/particles/segments/orientation/value"));

  EXPECT_EQ(dims(f.id, "/particles/segments/fiber_index"), std::vector<hsize_t>{n});
  EXPECT_TRUE(has_type(f.id, "/particles/segments/fiber_index", H5T_STD_I32LE));

  EXPECT_EQ(integer_attribute(f.id, "/particles/segments/box", "dimension"),
            std::vector<std::int64_t>{3});
  {
    H5 a(H5Aopen_by_name(f.id, "/particles/segments/box", "boundary", H5P_DEFAULT, H5P_DEFAULT));
    H5 type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.id, H5T_VARIABLE);
    H5Tset_cset(type.id, H5T_CSET_UTF8);
    char* boundary[3] = {nullptr, nullptr, nullptr};
    ASSERT_GE(H5Aread(a.id, type.id, boundary), 0);
    for (char* b : boundary) {
      EXPECT_STREQ(b, "periodic");
      H5free_memory(b);
    }
  }
  // The box of each frame as its Lees–Edwards image lattice: rows (side, 0, 0), (0, side, 0),
  // (offset, 0, side).
  expect_time_series(f.id, "/particles/segments/box/edges", {3, 3, 3});
  {
    H5 d(H5Dopen2(f.id, "/particles/segments/box/edges/value", H5P_DEFAULT));
    double edges[3][3][3] = {};
    ASSERT_GE(H5Dread(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges), 0);
    for (std::int64_t k = 0; k < 3; ++k) {
      const LeesEdwardsBox box = frame_box(p, frame_state(p, k));
      const double expected[3][3] = {
          {p.box_side, 0, 0}, {0, p.box_side, 0}, {box.offset, 0, p.box_side}};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_EQ(edges[k][i][j], expected[i][j]) << k << i << j;
    }
  }
  // Readers that take the first group under /particles as the particles find the segments.
  {
    H5 particles(H5Gopen2(f.id, "/particles", H5P_DEFAULT));
    char first[64] = {};
    ASSERT_GT(H5Lget_name_by_idx(particles.id, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, 0, first,
                                 sizeof first, H5P_DEFAULT), 0);
    EXPECT_STREQ(first, "segments");
  }
  // Fiber centres, the points of the paper's g(r), as a particle group of their own.
  expect_time_series(f.id, "/particles/fibers/position", {3, static_cast<hsize_t>(p.N_fib), 3});
  {
    H5 d(H5Dopen2(f.id, "/particles/fibers/position/value", H5P_DEFAULT));
    std::vector<double> centres(3 * 3 * static_cast<std::size_t>(p.N_fib));
    ASSERT_GE(H5Dread(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, centres.data()), 0);
    const State last = frame_state(p, 2);
    for (int fiber = 0; fiber < p.N_fib; ++fiber)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(centres[3 * (2 * static_cast<std::size_t>(p.N_fib) + fiber) + c],
                  fiber_center(last, fiber)[c]);
  }

  expect_time_series(f.id, "/particles/fibers/floc_id", {2, static_cast<hsize_t>(p.N_fib)});
  EXPECT_TRUE(has_type(f.id, "/particles/fibers/floc_id/value", H5T_STD_I32LE));
  EXPECT_TRUE(has(f.id, "/particles/fibers/box/edges"));
  EXPECT_TRUE(deflated(f.id, "/particles/fibers/floc_id/value"));

  expect_time_series(f.id, "/observables/lees_edwards_offset", {3});
  EXPECT_EQ(string_attribute(f.id, "/observables/lees_edwards_offset/value", "unit"), "b");
  expect_time_series(f.id, "/observables/contacts_per_fiber", {3});
  expect_time_series(f.id, "/observables/stress", {3, 3, 3});
  expect_time_series(f.id, "/observables/friction_iterations", {3});
  expect_time_series(f.id, "/observables/orientation_tensor", {3, 3, 3});

  EXPECT_EQ(string_attribute(f.id, "/parameters", "scene"), kScene);
  for (const char* name :
       {"segments_per_fiber", "aspect_ratio", "segment_half_length", "fiber_length", "box_side",
        "fibers", "stiffness", "mu_stat", "mu_kin", "theta_eq", "phi_eq", "dt"}) {
    EXPECT_GT(H5Aexists_by_name(f.id, "/parameters", name, H5P_DEFAULT), 0) << name;
  }
  for (const NamedValue& v : parameter_attributes(p)) {
    EXPECT_GT(H5Aexists_by_name(f.id, "/parameters", v.name.c_str(), H5P_DEFAULT), 0) << v.name;
  }

  EXPECT_TRUE(has(f.id, "/analysis/g"));
  EXPECT_TRUE(has(f.id, "/analysis/r_over_L"));
  EXPECT_EQ(dims(f.id, "/analysis/pp"), (std::vector<hsize_t>{3, 3}));
  EXPECT_GT(H5Aexists_by_name(f.id, "/analysis", "g_001L", H5P_DEFAULT), 0);
  EXPECT_TRUE(has(f.id, "/checkpoint/position"));
  EXPECT_TRUE(has(f.id, "/checkpoint/orientation"));
}

TEST(H5md, H5dumpReadsTheFile) {
  if (std::system("command -v h5dump > /dev/null 2>&1") != 0) GTEST_SKIP() << "no h5dump";
  test::TempDir dir;
  const std::string path = dir.file("sample.h5");
  write_sample(path, small_params());
  const std::string out = dir.file("dump.txt");
  ASSERT_EQ(std::system(("h5dump -H " + path + " > " + out + " 2>&1").c_str()), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("GROUP \"h5md\""), std::string::npos);
  EXPECT_NE(text.find("DATASET \"value\""), std::string::npos);
}

TEST(H5md, FramesRoundTripBitForBit) {
  test::TempDir dir;
  const std::string path = dir.file("sample.h5");
  const Params p = small_params();
  write_sample(path, p);

  const TrajectoryReader r = TrajectoryReader::open(path);
  ASSERT_EQ(r.frames(), 3);
  EXPECT_EQ(r.segments(), p.N_fib * p.N_seg);
  EXPECT_EQ(r.segments_per_fiber(), p.N_seg);
  EXPECT_EQ(r.fibers(), p.N_fib);
  EXPECT_EQ(r.box_side(), p.box_side);
  for (int i = 0; i < r.segments(); ++i) EXPECT_EQ(r.fiber_index()[i], i / p.N_seg);
  for (std::int64_t k = 0; k < 3; ++k) {
    SCOPED_TRACE(k);
    const State expected = frame_state(p, k);
    test::expect_same_state(expected, r.read_state(k));
    const Frame f = r.read_frame(k);
    EXPECT_TRUE(same_bits(f.box.offset, frame_box(p, expected).offset));
    EXPECT_EQ(f.box.side, p.box_side);
    if (k == 1) {
      EXPECT_TRUE(f.floc_id.empty());
    } else {
      EXPECT_EQ(f.floc_id, (std::vector<std::int32_t>{0, 0, 1, static_cast<std::int32_t>(k)}));
    }
  }
  EXPECT_THROW(r.read_frame(3), TrajectoryError);

  const Series stress = r.read_observable("stress");
  EXPECT_EQ(stress.step, (std::vector<std::int64_t>{0, 1250, 2500}));
  EXPECT_EQ(stress.value_shape, (std::vector<std::size_t>{3, 3}));
  ASSERT_EQ(stress.values.size(), 27u);
  EXPECT_EQ(stress.values[9 * 2 + 1], 2.0 * 3.0);  // row-major: sigma_xy of frame 2
  EXPECT_EQ(stress.values[9 * 2 + 3], 4.0 * 3.0);  // sigma_yx
  const Series contacts = r.read_observable("contacts_per_fiber");
  EXPECT_EQ(contacts.values, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_TRUE(contacts.value_shape.empty());
  const Series iterations = r.read_observable("friction_iterations");
  EXPECT_EQ(iterations.values, (std::vector<double>{0.0, 2.0, 4.0}));
  const std::vector<std::string> names = r.observable_names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()),
            (std::set<std::string>{"contacts_per_fiber", "friction_iterations",
                                   "lees_edwards_offset", "orientation_tensor", "stress"}));
  const Series flocs = r.read_series("/particles/fibers/floc_id");
  EXPECT_EQ(flocs.step, (std::vector<std::int64_t>{0, 2500}));
}

TEST(H5md, CheckpointRoundTripsBitForBit) {
  test::TempDir dir;
  const std::string path = dir.file("sample.h5");
  const Params p = small_params();
  write_sample(path, p);

  const auto c = TrajectoryReader::open(path).read_checkpoint();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->frames, 3);
  test::expect_same_state(frame_state(p, 2), c->state);
  const CheckpointExtras e = frame_extras(2);
  ASSERT_EQ(c->extras.doubles.size(), 1u);
  const auto& nc = c->extras.doubles.at("nc_sum");
  ASSERT_EQ(nc.size(), 3u);
  for (std::size_t i = 0; i < nc.size(); ++i) {
    EXPECT_TRUE(same_bits(nc[i], e.doubles.at("nc_sum")[i]));
  }
  EXPECT_EQ(c->extras.integers, e.integers);
}

TEST(H5md, LaterCheckpointReplacesEarlierOne) {
  test::TempDir dir;
  const std::string path = dir.file("replace.h5");
  const Params p = small_params();
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
    w.write_checkpoint(frame_state(p, 1), frame_extras(1));
    CheckpointExtras fewer;
    fewer.doubles["other"] = {};
    fewer.integers["rng"] = {1, 2, 3, 4, 5};
    w.write_checkpoint(frame_state(p, 5), fewer);
    const auto c = w.checkpoint();
    ASSERT_TRUE(c.has_value());
    test::expect_same_state(frame_state(p, 5), c->state);
    EXPECT_EQ(c->extras.doubles, fewer.doubles);
    EXPECT_EQ(c->extras.integers, fewer.integers);
  }
  const auto c = TrajectoryReader::open(path).read_checkpoint();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->extras.doubles.count("nc_sum"), 0u);
  EXPECT_EQ(c->extras.integers.at("rng").size(), 5u);
}

TEST(H5md, OpenAppendTruncatesEverySeriesToTheCheckpointAndContinues) {
  test::TempDir dir;
  const std::string path = dir.file("resume.h5");
  const Params p = small_params();
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
    for (std::int64_t k = 0; k < 5; ++k) {
      const State s = frame_state(p, k);
      FrameObservables obs;
      obs.contacts_per_fiber = 1.0;
      obs.floc_id = {0, 1, 2, 3};
      if (k >= 3) obs.more["late"] = Array{{2}, {1.0, 2.0}};  // appears after the checkpoint
      w.append_frame(s, frame_box(p, s), obs);
      if (k == 2) w.write_checkpoint(s, frame_extras(k));
    }
    w.flush();  // frames 3 and 4 are committed too: the file holds them
  }
  EXPECT_EQ(TrajectoryReader::open(path).frames(), 5);
  {
    TrajectoryWriter w = TrajectoryWriter::open_append(path);
    EXPECT_EQ(w.frames(), 3);
    const auto c = w.checkpoint();
    ASSERT_TRUE(c.has_value());
    test::expect_same_state(frame_state(p, 2), c->state);
    const State s = frame_state(p, 10);
    w.append_frame(s, frame_box(p, s), {});
    w.close();
  }
  const TrajectoryReader r = TrajectoryReader::open(path);
  ASSERT_EQ(r.frames(), 4);
  for (std::int64_t k = 0; k < 3; ++k) test::expect_same_state(frame_state(p, k), r.read_state(k));
  test::expect_same_state(frame_state(p, 10), r.read_state(3));
  EXPECT_EQ(r.read_observable("contacts_per_fiber").values.size(), 3u);
  EXPECT_EQ(r.read_observable("late").values.size(), 0u);
  EXPECT_EQ(r.read_series("/particles/fibers/floc_id").step.size(), 3u);
  EXPECT_EQ(r.read_observable("lees_edwards_offset").values.size(), 4u);
}

TEST(H5md, OpenAppendWithoutCheckpointIsAnError) {
  test::TempDir dir;
  const std::string path = dir.file("none.h5");
  const Params p = small_params();
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
    const State s = frame_state(p, 0);
    w.append_frame(s, frame_box(p, s));
  }
  try {
    TrajectoryWriter::open_append(path);
    FAIL() << "no error";
  } catch (const TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(H5md, AFileBeingWrittenCannotBeOpenedAgain) {
  test::TempDir dir;
  const std::string path = dir.file("busy.h5");
  const Params p = small_params();
  TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
  EXPECT_THROW(TrajectoryReader::open(path), TrajectoryError);
  EXPECT_THROW(TrajectoryWriter::open_append(path), TrajectoryError);
  EXPECT_THROW(TrajectoryWriter::create(path, p, kScene), TrajectoryError);
  const State s = frame_state(p, 0);
  w.append_frame(s, frame_box(p, s));  // the failed opens did not disturb the writer
  w.write_checkpoint(s);
  w.close();
  EXPECT_EQ(TrajectoryReader::open(path).frames(), 1);
}

TEST(H5md, WrongSizesAreRejectedWithoutDamagingTheWriter) {
  test::TempDir dir;
  const std::string path = dir.file("sizes.h5");
  const Params p = small_params();
  TrajectoryWriter w = TrajectoryWriter::create(path, p, kScene);
  State s = frame_state(p, 0);
  State short_state = s;
  short_state.r.pop_back();
  short_state.q.pop_back();
  EXPECT_THROW(w.append_frame(short_state, frame_box(p, s)), TrajectoryError);
  FrameObservables bad_flocs;
  bad_flocs.floc_id = {1, 2};
  EXPECT_THROW(w.append_frame(s, frame_box(p, s), bad_flocs), TrajectoryError);
  FrameObservables bad_shape;
  bad_shape.more["x"] = Array{{2, 2}, {1, 2, 3}};
  EXPECT_THROW(w.append_frame(s, frame_box(p, s), bad_shape), TrajectoryError);
  FrameObservables reserved;
  reserved.more["stress"] = Array{{}, {1}};
  EXPECT_THROW(w.append_frame(s, frame_box(p, s), reserved), TrajectoryError);
  EXPECT_THROW(w.append_frame(s, LeesEdwardsBox{2 * p.box_side, 0.0}), TrajectoryError);
  w.append_frame(s, frame_box(p, s));
  w.close();
  EXPECT_EQ(TrajectoryReader::open(path).frames(), 1);
}

TEST(H5md, AnalysisIsReplacedByName) {
  test::TempDir dir;
  const std::string path = dir.file("analysis.h5");
  write_sample(path, small_params());
  auto a = TrajectoryReader::open(path).read_analysis();
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(std::get<double>(a->attributes.at("g_001L")), 4.5);
  EXPECT_EQ(std::get<std::int64_t>(a->attributes.at("flocculated")), 1);
  EXPECT_EQ(std::get<std::string>(a->attributes.at("verdict")), "flocculated");
  EXPECT_EQ(a->datasets.at("pp").shape, (std::vector<std::size_t>{3, 3}));
  EXPECT_EQ(a->datasets.at("g").values, (std::vector<double>{4.5, 2.0, 1.1}));

  AnalysisRecord again;
  again.attributes["g_001L"] = 1.2;
  again.attributes["eta_sp"] = 3.25;
  again.datasets["g"] = Array{{2}, {1.2, 1.0}};
  write_analysis(path, again);
  a = TrajectoryReader::open(path).read_analysis();
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->attributes.size(), 2u);
  EXPECT_EQ(std::get<double>(a->attributes.at("eta_sp")), 3.25);
  EXPECT_EQ(a->datasets.size(), 1u);
  EXPECT_EQ(TrajectoryReader::open(path).frames(), 3);
}

TEST(H5md, ParametersAttributesHoldTheirValues) {
  test::TempDir dir;
  const std::string path = dir.file("params.h5");
  const Params p = small_params();
  write_sample(path, p);
  const TrajectoryReader r = TrajectoryReader::open(path);
  const auto attrs = r.parameters();
  EXPECT_EQ(std::get<std::int64_t>(attrs.at("segments_per_fiber")), 3);
  EXPECT_EQ(std::get<std::int64_t>(attrs.at("fibers")), 4);
  EXPECT_EQ(std::get<double>(attrs.at("aspect_ratio")), 30.0);
  EXPECT_EQ(std::get<double>(attrs.at("segment_half_length")), p.l);
  EXPECT_EQ(std::get<double>(attrs.at("fiber_length")), p.L);
  EXPECT_EQ(std::get<double>(attrs.at("box_side")), p.box_side);
  EXPECT_EQ(std::get<double>(attrs.at("dt")), p.spec.dt);
  EXPECT_EQ(std::get<std::string>(attrs.at("joint")), "ball");
  EXPECT_EQ(attrs.count("scene"), 0u);
  EXPECT_EQ(r.scene_text(), kScene);
  EXPECT_EQ(attrs.size(), parameter_attributes(p).size());
}

// Counts the fields of an aggregate: the largest N for which T{any x N} compiles.
struct AnyField {
  template <class T>
  operator T() const;
};
template <class T, class... Fields>
constexpr std::size_t field_count() {
  if constexpr (requires { T{Fields{}..., AnyField{}}; }) {
    return field_count<T, Fields..., AnyField>();
  } else {
    return sizeof...(Fields);
  }
}

TEST(H5md, ParameterAttributesListEveryFieldOfParams) {
  // A field added to ModelSpec or Params must be added to parameter_attributes() as well; the
  // counts below change with it.
  EXPECT_EQ(field_count<ModelSpec>(), 33u) << "update parameter_attributes() and this test";
  EXPECT_EQ(field_count<Params>(), 17u) << "update parameter_attributes() and this test";
  EXPECT_EQ(field_count<ResistanceFunctions>(), 5u);
  // ModelSpec's fields (the 5 class lists as TOML text), Params' 12 scalar derived fields
  // (N_seg is segments_per_fiber; classes and fiber_class are the /parameters/fiber_* datasets
  // of a polydisperse run), the 5 resistance functions, and the total number of segments.
  const std::size_t expected = 33 + 12 + 5 + 1;
  const auto list = parameter_attributes(small_params());
  EXPECT_EQ(list.size(), expected);
  std::set<std::string> names;
  for (const auto& v : list) {
    EXPECT_TRUE(names.insert(v.name).second) << "duplicate " << v.name;
    EXPECT_FALSE(v.meaning.empty()) << v.name;
  }
}

}  // namespace
}  // namespace flocsim
