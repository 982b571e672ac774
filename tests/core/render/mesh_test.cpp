// Meshes: the OBJ reader's errors, and the BVH against a brute-force loop over triangles.
#include "render/mesh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ibl/error.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(IBL_TEST_OUTPUT_DIR);
  const std::string path = std::string(IBL_TEST_OUTPUT_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

ErrorCode load_error(const std::string& path, std::string* message) {
  try {
    load_obj(path);
  } catch (const Error& e) {
    *message = e.what();
    return e.code();
  }
  return ErrorCode::kOk;
}

TEST(Obj, ReadsPolygonsNormalsAndNegativeIndices) {
  const std::string path = write_file("quad.obj",
                                      "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\n"
                                      "vt 0 0\ng group\nusemtl x\nf 1//1 2//1 3//1 4//1\nf -4 -3 -2\n");
  const TriangleMesh m = load_obj(path);
  EXPECT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 3u);  // the quad fanned into two, plus one
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.normal_ids[0][0], 0);
  EXPECT_EQ(m.normal_ids[2][0], -1);
  EXPECT_DOUBLE_EQ(m.normals[0].z, 1.0);  // normalised
}

TEST(Obj, BadFilesNameTheFileAndTheLine) {
  struct Case { const char* name; const char* text; ErrorCode code; const char* says; };
  const Case cases[] = {
      {"empty.obj", "", ErrorCode::kInvalidArgument, "no faces"},
      {"badnum.obj", "v 0 0 0\nv 1 x 0\n", ErrorCode::kInvalidArgument, "line 2"},
      {"nan.obj", "v 0 0 nan\n", ErrorCode::kInvalidArgument, "line 1"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n", ErrorCode::kInvalidArgument, "out of range"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ErrorCode::kInvalidArgument, "line 4"},
      {"short.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", ErrorCode::kInvalidArgument, "at least 3"},
      {"fewcoords.obj", "v 0 0\n", ErrorCode::kInvalidArgument, "3 coordinates"},
  };
  for (const Case& c : cases) {
    const std::string path = write_file(c.name, c.text);
    std::string msg;
    EXPECT_EQ(load_error(path, &msg), c.code) << c.name;
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.says), std::string::npos) << msg;
  }
  std::string msg;
  EXPECT_EQ(load_error("/nonexistent/x.obj", &msg), ErrorCode::kFileNotFound);
  EXPECT_EQ(load_error(IBL_TEST_OUTPUT_DIR, &msg), ErrorCode::kFileUnreadable);
}

TriangleMesh random_soup(int n, std::uint64_t seed) {
  TriangleMesh m;
  Pcg32 rng(seed);
  for (int i = 0; i < n; ++i) {
    const Vec3 c(rng.next_double() * 4 - 2, rng.next_double() * 4 - 2, rng.next_double() * 4 - 2);
    for (int k = 0; k < 3; ++k) {
      m.positions.push_back(c + Vec3(rng.next_double() - 0.5, rng.next_double() - 0.5, rng.next_double() - 0.5) * 0.6);
    }
    m.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  return m;
}

TEST(MeshShape, BvhFindsExactlyWhatABruteForceLoopFinds) {
  const TriangleMesh soup = random_soup(3000, 11);
  const MeshShape bvh(soup);
  EXPECT_EQ(bvh.triangle_count(), 3000u);
  EXPECT_GT(bvh.node_count(), 3000u / 4);
  // Each triangle alone, as its own shape: the brute-force reference.
  std::vector<MeshShape> singles;
  for (const auto& t : soup.triangles) {
    TriangleMesh one;
    one.positions = {soup.positions[t[0]], soup.positions[t[1]], soup.positions[t[2]]};
    one.triangles = {{0, 1, 2}};
    singles.emplace_back(one);
  }
  Pcg32 rng(5);
  int hits = 0;
  for (int i = 0; i < 400; ++i) {
    const Vec3 o = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double())) * 5.0;
    const Vec3 target(rng.next_double() * 2 - 1, rng.next_double() * 2 - 1, rng.next_double() * 2 - 1);
    const Ray ray{o, (target - o).normalized()};
    double best = std::numeric_limits<double>::infinity();
    for (const MeshShape& s : singles) {
      SurfaceHit h;
      if (s.intersect(ray, 0, best, &h)) best = h.t;
    }
    SurfaceHit h;
    const bool hit = bvh.intersect(ray, 0, 1e30, &h);
    ASSERT_EQ(hit, std::isfinite(best)) << "ray " << i;
    EXPECT_EQ(bvh.occludes(ray, 0, 1e30), hit);
    if (hit) {
      ++hits;
      EXPECT_DOUBLE_EQ(h.t, best);
      EXPECT_LT(h.normal.dot(ray.direction), 0);  // faces the ray
      EXPECT_FALSE(bvh.occludes(ray, 0, best * (1 - 1e-9)));
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(MeshShape, SmoothNormalsAreInterpolated) {
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.normals = {Vec3(0, 0, 1), Vec3(1, 0, 1).normalized(), Vec3(0, 0, 1)};
  m.triangles = {{0, 1, 2}};
  m.normal_ids = {{0, 1, 2}};
  const MeshShape s(m);
  SurfaceHit h;
  ASSERT_TRUE(s.intersect(Ray{Vec3(0.5, 0.25, 1), Vec3(0, 0, -1)}, 0, 10, &h));
  EXPECT_NEAR(h.t, 1.0, 1e-12);
  EXPECT_GT(h.normal.x, 0.1);  // tilted toward the second vertex's normal
  EXPECT_NEAR(h.normal.length(), 1.0, 1e-12);
}

TEST(MeshShape, RejectsEmptyAndDegenerateMeshes) {
  TriangleMesh m;
  EXPECT_THROW(MeshShape{m}, Error);
  m.positions = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2)};  // collinear
  m.triangles = {{0, 1, 2}};
  EXPECT_THROW(MeshShape{m}, Error);
  m.triangles = {{0, 1, 5}};
  EXPECT_THROW(MeshShape{m}, Error);
}

}  // namespace
}  // namespace ibl
