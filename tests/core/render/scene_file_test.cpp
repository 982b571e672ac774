// The scene file: defaults, every object type, and errors that name the file and the key.
#include "ibl/scene_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ibl/error.h"
#include "render/mesh.h"

namespace ibl {
namespace {

std::string error_of(const std::string& json) {
  try {
    parse_scene(json, "test.json", ".");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    return e.what();
  }
  return "";
}

TEST(SceneFile, ReadsEveryObjectTypeAndTheSettings) {
  std::filesystem::create_directories(IBL_TEST_OUTPUT_DIR);
  std::ofstream(std::string(IBL_TEST_OUTPUT_DIR) + "/tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const Scene s = parse_scene(R"({
    "camera": {"position": [0, -5, 1], "look_at": [0, 0, 1], "fov": 45, "width": 64, "height": 32},
    "environment": {"map": "sky.exr", "rotation": 90, "intensity": 2, "split_sun": false},
    "materials": {"a": {"albedo": [0.5, 0.6, 0.7], "mix": 0.25, "exponent": 10},
                  "m": {"exponent": "mirror", "mix": 1, "specular": 0.5}},
    "objects": [
      {"type": "sphere", "center": [0, 0, 1], "radius": 0.5, "material": "a"},
      {"type": "box", "min": [-1, -1, 0], "max": [1, 1, 0.2], "material": "m"},
      {"type": "plane", "point": [0, 3, 0], "normal": [0, -1, 0], "size": 2, "material": "a"},
      {"type": "mesh", "file": "tri.obj", "scale": 2, "translate": [0, 0, 1], "material": "a"},
      {"type": "mandelbulb", "center": [2, 0, 1], "scale": 0.5, "power": 8, "material": "a"}],
    "floor": {"height": -0.5, "occlusion_distance": null, "env_samples": 8},
    "render": {"samples": 9, "tonemap": "reinhard", "specular_clamp": 10, "secondary_rays": true, "seed": 3}
  })", "inline", IBL_TEST_OUTPUT_DIR);
  EXPECT_EQ(s.camera.width, 64);
  EXPECT_NEAR(s.camera.vertical_fov, kPi / 4, 1e-12);
  EXPECT_NEAR(s.environment.rotation, kPi / 2, 1e-12);
  EXPECT_EQ(resolve_scene_path(s, s.environment.map), std::string(IBL_TEST_OUTPUT_DIR) + "/sky.exr");
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_TRUE(s.materials[1].is_mirror());
  EXPECT_FLOAT_EQ(s.materials[1].specular.y, 0.5f);
  ASSERT_EQ(s.objects.size(), 5u);
  EXPECT_EQ(s.objects[1].material, 1);
  // What the exporters read: each shape's kind and its parameters, as the file gave them.
  const ShapeKind kinds[] = {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kPlane, ShapeKind::kMesh,
                             ShapeKind::kMandelbulb};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(s.objects[i].shape->kind(), kinds[i]) << i;
  const auto& plane = static_cast<const PlaneShape&>(*s.objects[2].shape);
  EXPECT_EQ(plane.point(), Vec3(0, 3, 0));
  EXPECT_EQ(plane.normal(), Vec3(0, -1, 0));
  EXPECT_EQ(plane.half_size(), 2);
  const auto& mesh = static_cast<const MeshShape&>(*s.objects[3].shape);
  EXPECT_EQ(mesh.source().file, "tri.obj");
  EXPECT_EQ(mesh.source().scale, 2);
  EXPECT_EQ(mesh.source().translate, Vec3(0, 0, 1));
  ASSERT_EQ(mesh.mesh().positions.size(), 3u);
  EXPECT_EQ(mesh.mesh().positions[1], Vec3(2, 0, 1));  // moved and scaled once, at parse time
  EXPECT_TRUE(std::isinf(s.floor.occlusion_distance));
  EXPECT_EQ(s.render.samples, 9);
  EXPECT_EQ(s.render.tonemap, Tonemap::kReinhard);
  EXPECT_EQ(s.render.seed, 3u);
  EXPECT_EQ(scene_exponents(s), std::vector<double>{10});
}

TEST(SceneFile, ErrorsNameTheKey) {
  EXPECT_NE(error_of("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"fov": 45, "widht": 3}})").find("camera: unknown key \"widht\""), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"width": "big"}})").find("camera.width: expected an integer"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"fov": 190}})").find("fov"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"a": {}}, "objects": [{"type": "cone", "material": "a"}]})")
                .find("objects[0]: unknown type \"cone\""), std::string::npos);
  EXPECT_NE(error_of(R"({"objects": [{"type": "sphere", "center": [0,0,0]}]})").find("missing \"material\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"a": {}}, "objects": [{"type": "sphere", "center": [0,0,0], "radius": -1, "material": "a"}]})")
                .find("objects[0]: sphere: radius"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"a": {"mix": 2}}})").find("mix must be in [0, 1]"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"a": {"exponent": "shiny"}}})").find("\"mirror\""), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"samples": 0}})").find("samples"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"secondary_depth": 0}})").find("secondary_depth must be in [1, 4]"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"secondary_depth": 5}})").find("secondary_depth must be in [1, 4]"), std::string::npos);
  EXPECT_NE(error_of(R"({"render": {"tonemap": "filmic"}})").find("unknown tonemap"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"position": [0, 0, 1e999]}})").find("JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera": {"position": [0,0,0], "look_at": [0,0,5]}})").find("parallel"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("expected an object"), std::string::npos);
}

TEST(SceneFile, MissingFilesAreReported) {
  try {
    load_scene("/nonexistent/scene.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFileNotFound);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos);
  }
  try {
    parse_scene(R"({"materials": {"a": {}}, "objects": [{"type": "mesh", "file": "nope.obj", "material": "a"}]})",
                "s.json", "/nonexistent");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFileNotFound);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/nope.obj"), std::string::npos);
  }
}

}  // namespace
}  // namespace ibl
