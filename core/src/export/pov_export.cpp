// The POV-Ray 3.7 exporter: see pov_export.h for what the text holds and why.
#include "ibl/pov_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "ibl/convention.h"
#include "ibl/error.h"
#include "ibl/lobe.h"
#include "ibl/shape.h"
#include "render/mesh.h"
#include "sphere/frame.h"

namespace ibl {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw Error(ErrorCode::kInvalidArgument, "export_povray: " + what);
}

// The shortest of %.15g ... %.17g that reads back to the same double.
std::string num(double v) {
  if (v == 0) return "0";  // no "-0"
  char buf[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// The same for a float (colours): %.6g ... %.9g.
std::string numf(float v) {
  if (v == 0) return "0";
  char buf[32];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return buf;
}

std::string vec(const Vec3& v) { return "<" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + ">"; }

std::string rgb(const Rgb& c) { return "rgb <" + numf(c.x) + ", " + numf(c.y) + ", " + numf(c.z) + ">"; }

// A world position or direction in POV-Ray's frame.
std::string pov(const Vec3& world) { return vec(blender_to_povray(world)); }

Vec3 rotate_z(const Vec3& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Vec3(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
}

Rgb scaled(const Rgb& c, double k) {
  return Rgb(static_cast<float>(c.x * k), static_cast<float>(c.y * k), static_cast<float>(c.z * k));
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_settings(const PovExportSettings& s, const std::string& sky) {
  if (sky.empty()) fail("the sky map path is empty");
  if (sky.find_first_of("\"\n\r") != std::string::npos) {
    fail("the sky map path '" + sky + "' holds a quote or a newline, which a POV-Ray string cannot");
  }
  if (s.comment.find_first_of("\n\r") != std::string::npos) fail("the comment holds a newline");
  if (s.width < 0 || s.height < 0) fail("width and height must be >= 0 (0 keeps the scene's)");
  if (!(s.floor_albedo >= 0) || !std::isfinite(s.floor_albedo)) fail("floor_albedo must be finite and >= 0");
  if (s.area_light_size < 2 || s.area_light_size > 64) fail("area_light_size must be in [2, 64]");
  if (!(s.sun_distance > 0) || !std::isfinite(s.sun_distance)) fail("sun_distance must be finite and > 0");
  const PovRadiosity& r = s.radiosity;
  if (r.enabled) {
    if (r.count < 1) fail("radiosity count must be >= 1");
    if (r.nearest_count < 1 || r.nearest_count > 20) fail("radiosity nearest_count must be in [1, 20]");
    if (r.recursion_limit < 1 || r.recursion_limit > 20) fail("radiosity recursion_limit must be in [1, 20]");
    for (double v : {r.error_bound, r.pretrace_start, r.pretrace_end, r.minimum_reuse, r.maximum_reuse,
                     r.low_error_factor, r.adc_bailout}) {
      if (!(v > 0) || !std::isfinite(v)) fail("radiosity values must be finite and > 0");
    }
    if (!(r.gray_threshold >= 0 && r.gray_threshold <= 1)) fail("radiosity gray_threshold must be in [0, 1]");
  }
}

void write_radiosity(std::ostringstream& o, const PovRadiosity& r) {
  o << "  radiosity {\n"
    << "    count " << r.count << "\n"
    << "    error_bound " << num(r.error_bound) << "\n"
    << "    nearest_count " << r.nearest_count << "\n"
    << "    pretrace_start " << num(r.pretrace_start) << "\n"
    << "    pretrace_end " << num(r.pretrace_end) << "\n"
    << "    minimum_reuse " << num(r.minimum_reuse) << "\n"
    << "    maximum_reuse " << num(r.maximum_reuse) << "\n"
    << "    recursion_limit " << r.recursion_limit << "\n"
    << "    gray_threshold " << num(r.gray_threshold) << "\n"
    << "    low_error_factor " << num(r.low_error_factor) << "\n"
    << "    adc_bailout " << num(r.adc_bailout) << "\n"
    << "  }\n";
}

// camera_ray of shadow_catcher.h: r = f + ((2x/W - 1)(W/H) tan) right + ((1 - 2y/H) tan) up'.
void write_camera(std::ostringstream& o, const Camera& cam, int width, int height) {
  const Vec3 f = (cam.look_at - cam.position).normalized();
  const Vec3 right = f.cross(cam.up).normalized();
  const Vec3 up = right.cross(f);
  const double t = std::tan(0.5 * cam.vertical_fov);
  const double aspect = static_cast<double>(width) / height;
  o << "// Our camera (right-handed, Z up) by explicit vectors: vertical fov "
    << num(cam.vertical_fov * 180 / kPi) << " deg, " << width << "x" << height << ".\n"
    << "camera {\n  perspective\n"
    << "  location " << pov(cam.position) << "\n"
    << "  direction " << pov(f) << "\n"
    << "  right " << pov(right * (2 * t * aspect)) << "\n"
    << "  up " << pov(up * (2 * t)) << "\n"
    << "}\n\n";
}

void write_sky(std::ostringstream& o, const EnvironmentSpec& env, const std::string& sky) {
  o << "// The residual map (Blender's convention) as map_type 1, bilinear as our lookup (interpolate 2): mirrored in x to turn\n"
    << "// u = 0.5 - atan2(y, x)/2pi into POV's atan2(y, x)/2pi; the environment's rotation about +Z\n"
    << "// is about POV's +Y with the opposite sign; the intensity is the emission.\n"
    << "sky_sphere {\n"
    << "  pigment {\n"
    << "    image_map { exr \"" << sky << "\" gamma 1.0 map_type 1 interpolate 2 }\n"
    << "    scale <-1, 1, 1>\n"
    << "    rotate <0, " << num(-env.rotation * 180 / kPi) << ", 0>\n"
    << "  }\n"
    << "  emission rgb " << num(env.intensity) << "\n"
    << "}\n\n";
}

void write_sun(std::ostringstream& o, const DiskLight& sun_map, const EnvironmentSpec& env,
               const PovExportSettings& s) {
  if (!finite(sun_map.direction) || sun_map.direction.length() == 0) fail("the sun's direction is not a finite non-zero vector");
  if (!(sun_map.half_angle >= 0) || !(sun_map.half_angle < kPi / 2)) fail("the sun's half-angle must be in [0, 90) degrees");
  const Vec3 d = rotate_z(sun_map.direction.normalized(), env.rotation);
  const Rgb e = scaled(sun_map.irradiance, env.intensity);
  const double dist = s.sun_distance;
  const Vec3 at = d * dist;
  o << "// The sun split off the map: toward " << pov(d) << " (POV frame), half-angle "
    << num(sun_map.half_angle * 180 / kPi) << " deg, E_sun " << rgb(e) << ";\n"
    << "// a parallel light of colour E_sun / pi (DESIGN.md section 6).\n"
    << "light_source {\n"
    << "  " << pov(at) << "\n"
    << "  color " << rgb(scaled(e, 1 / kPi)) << "\n"
    << "  parallel\n  point_at <0, 0, 0>\n";
  if (sun_map.half_angle > 0) {
    const Frame fr = make_frame(d);
    const double size = 2 * dist * std::tan(sun_map.half_angle);
    o << "  // The sun's disk: " << s.area_light_size << "x" << s.area_light_size
      << " elements, circular, facing the scene.\n"
      << "  area_light " << pov(fr.t * size) << ", " << pov(fr.b * size) << ", " << s.area_light_size
      << ", " << s.area_light_size << "\n"
      << "  adaptive 1\n  circular\n  orient\n";
  }
  o << "}\n";
  if (s.sun_disc && sun_map.half_angle > 0) {
    const double extent = sun_map.extent > 0 ? sun_map.extent : extent_of_half_angle(sun_map.half_angle);
    const Rgb radiance = scaled(e, 1 / (kTwoPi * extent));
    o << "// What the camera and mirrors see of the sun: the uniform disk of the same energy,\n"
      << "// radiance E_sun / (2 pi extent); no shadow, not seen by radiosity (the light does that).\n"
      << "disc {\n"
      << "  " << pov(at) << ", " << pov(-d) << ", " << num(dist * std::tan(sun_map.half_angle)) << "\n"
      << "  texture { pigment { rgb 0 } finish { ambient 0 diffuse 0 emission " << rgb(radiance) << " } }\n"
      << "  no_shadow\n  no_radiosity\n"
      << "}\n";
  }
  o << "\n";
}

// A Principled material in POV-Ray 3.7's finish, which has no microfacet lobe: the diffuse
// as (1 - metallic) base (1 - F0_d) (the layering at normal incidence), the residual's lobe as
// a mirror reflection (a metal: its F0 = base colour; a dielectric: Fresnel's from the
// interior's IOR, `fresnel on`), and the sun's highlight as `phong` of the reflection-vector
// exponent of the same width (lobe.h phong_exponent_for_roughness), tinted by the pigment on
// a metal (`metallic`). Metallic is two-valued here: 0.5 and above is a metal (with a diffuse
// of (1 - metallic) base), below it a dielectric.
std::string principled_texture(const Material& m, std::string* comment) {
  std::ostringstream o;
  const double q = (m.ior - 1) / (m.ior + 1);
  const double f0_d = q * q;
  const Rgb f0 = m.albedo * static_cast<float>(m.metallic) + Rgb(1, 1, 1) * static_cast<float>(f0_d * (1 - m.metallic));
  const Rgb diffuse = m.albedo * static_cast<float>((1 - m.metallic) * (1 - f0_d));
  const bool metal = m.metallic >= 0.5;
  o << "texture {\n"
    << "    pigment { " << rgb(metal ? m.albedo : diffuse) << " }\n"
    << "    finish {\n"
    << "      ambient 0 emission 0\n"
    << "      diffuse " << (m.metallic < 1 ? "albedo " + num(metal ? 1 - m.metallic : 1.0) : std::string("0")) << "\n";
  if (metal) {
    o << "      reflection { " << rgb(f0) << " metallic 1 }\n";
  } else {
    o << "      reflection { " << rgb(f0) << ", rgb 1 fresnel on }\n      conserve_energy\n";
  }
  if (!m.is_mirror()) {
    const double n = std::min(kMirrorExponent, phong_exponent_for_roughness(m.roughness));
    o << "      phong " << num(luminance(f0) * (n + 1) / 2) << (metal ? " metallic" : "") << "\n"
      << "      phong_size " << num(n) << "\n";
  }
  o << "    }\n  }";
  if (!metal) o << "\n  interior { ior " << num(m.ior) << " }";
  *comment = "APPROXIMATION: Principled (GGX) roughness " + num(m.roughness) + ", metallic " + num(m.metallic) +
             " as a mirror reflection of the residual" + (metal ? "" : " with Fresnel's weight") +
             (m.is_mirror() ? "" : " + a phong highlight of the sun of n = " +
                                       num(std::min(kMirrorExponent, phong_exponent_for_roughness(m.roughness))));
  return o.str();
}

std::string material_texture(const Material& m, std::string* comment) {
  if (m.is_principled()) return principled_texture(m, comment);
  std::ostringstream o;
  const double diffuse = 1 - m.mix;
  o << "texture {\n"
    << "    pigment { " << rgb(scaled(m.albedo, diffuse)) << " }\n"
    << "    finish {\n"
    << "      ambient 0 emission 0\n"
    << "      diffuse " << (diffuse > 0 ? "albedo 1" : "0") << "\n";
  if (m.mix > 0) {
    o << "      reflection { " << rgb(scaled(m.specular, m.mix)) << " }\n";
    if (!m.is_mirror()) {
      // POV's highlight: amount * C * (r.l)^n; ours: mix spec E_sun (n+1)/2pi (r.w)^n, C = E/pi.
      o << "      phong " << num(m.mix * luminance(m.specular) * (m.exponent + 1) / 2) << "\n"
        << "      phong_size " << num(m.exponent) << "\n";
      *comment = "APPROXIMATION: Phong n = " + num(m.exponent) +
                 " as a mirror reflection of the residual + a phong highlight of the sun";
    }
  }
  o << "    }\n  }";
  return o.str();
}

}  // namespace

std::string export_povray(const Scene& scene, const DiskLight* sun, const std::string& sky_map_path,
                          const PovExportSettings& settings, std::vector<std::string>* notes) {
  scene.validate();
  check_settings(settings, sky_map_path);
  const int width = settings.width > 0 ? settings.width : scene.camera.width;
  const int height = settings.height > 0 ? settings.height : scene.camera.height;

  std::ostringstream o;
  o << "// Generated by ibl (pov_export.cpp) for POV-Ray 3.7. Our frame is right-handed, Z up;\n"
    << "// every vector here went through blender_to_povray (x, z, y).\n";
  if (!settings.comment.empty()) o << "// " << settings.comment << "\n";
  o << "// Render: povray -D -A +FE +W" << width << " +H" << height << " +Oout.exr this.pov\n"
    << "#version 3.7;\n\n"
    << "global_settings {\n  assumed_gamma 1.0\n  ambient_light 0\n  max_trace_level 8\n";
  if (settings.radiosity.enabled) write_radiosity(o, settings.radiosity);
  o << "}\n\n";

  write_camera(o, scene.camera, width, height);
  write_sky(o, scene.environment, sky_map_path);
  if (sun != nullptr) write_sun(o, *sun, scene.environment, settings);

  if (settings.floor && scene.floor.enabled) {
    o << "// The floor for differential rendering: ratio = with objects / without. Objects do not\n"
      << "// see it (no reflection, no radiosity) and it casts no shadow, as our invisible floor.\n"
      << "plane {\n  <0, 1, 0>, " << num(scene.floor.height) << "\n"
      << "  texture { pigment { rgb " << num(settings.floor_albedo)
      << " } finish { diffuse albedo 1 ambient 0 emission 0 } }\n"
      << "  no_shadow\n  no_reflection\n  no_radiosity\n}\n\n";
  }

  if (!settings.objects) {
    o << "// Objects left out (the \"without\" render of the floor).\n";
    return o.str();
  }
  auto note = [&](const std::string& line) {
    if (notes != nullptr) notes->push_back(line);
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& obj = scene.objects[i];
    const std::string label = "objects[" + std::to_string(i) + "]" + (obj.name.empty() ? "" : " '" + obj.name + "'");
    const Material& mat = scene.materials[static_cast<std::size_t>(obj.material)];
    std::string comment;
    const std::string tex = settings.black_objects
                                ? "texture { pigment { rgb 0 } finish { ambient 0 emission 0 diffuse 0 } }"
                                : material_texture(mat, &comment);
    if (settings.black_objects) comment = "black: a pure occluder";
    const Shape& shape = *obj.shape;
    std::string geometry;
    switch (shape.kind()) {
      case ShapeKind::kSphere: {
        const Sphere& sp = static_cast<const SphereShape&>(shape).sphere();
        geometry = "sphere {\n  " + pov(sp.center) + ", " + num(sp.radius);
        break;
      }
      case ShapeKind::kBox: {
        const Box& bx = static_cast<const BoxShape&>(shape).box();
        geometry = "box {\n  " + pov(bx.lo) + ", " + pov(bx.hi);
        break;
      }
      case ShapeKind::kPlane: {
        const auto& pl = static_cast<const PlaneShape&>(shape);
        if (std::isfinite(pl.half_size())) {
          // A square: a polygon of its four corners (closed by repeating the first).
          const double h = pl.half_size();
          const Vec3 c[4] = {pl.point() - pl.u() * h - pl.v() * h, pl.point() + pl.u() * h - pl.v() * h,
                             pl.point() + pl.u() * h + pl.v() * h, pl.point() - pl.u() * h + pl.v() * h};
          geometry = "polygon {\n  5, " + pov(c[0]) + ", " + pov(c[1]) + ", " + pov(c[2]) + ", " + pov(c[3]) + ", " + pov(c[0]);
        } else {
          // POV-Ray's plane is {normal, d} with normal . x = d.
          geometry = "plane {\n  " + pov(pl.normal()) + ", " + num(pl.normal().dot(pl.point()));
        }
        break;
      }
      case ShapeKind::kMesh: {
        // mesh2 with the same triangles (flat: the OBJ's normals are not carried over).
        const TriangleMesh& m = static_cast<const MeshShape&>(shape).mesh();
        std::ostringstream g;
        g << "mesh2 {\n  vertex_vectors { " << m.positions.size();
        for (const Vec3& p : m.positions) g << ",\n    " << pov(p);
        g << " }\n  face_indices { " << m.triangles.size();
        for (const auto& t : m.triangles) g << ",\n    <" << t[0] << ", " << t[1] << ", " << t[2] << ">";
        g << " }";
        geometry = g.str();
        if (!m.normals.empty()) note(label + ": mesh exported flat (its vertex normals are not carried over)");
        break;
      }
      case ShapeKind::kMandelbulb:
        o << "// " << label << ": a Mandelbulb: POV-Ray has no distance-estimated fractal primitive; skipped.\n\n";
        note(label + ": Mandelbulb skipped (no POV-Ray primitive)");
        continue;
      case ShapeKind::kOther:
        o << "// " << label << ": a shape of unknown type; skipped.\n\n";
        note(label + ": unknown shape skipped");
        continue;
    }
    o << "// " << label << ", material '" << mat.name << "'";
    if (!comment.empty()) o << ": " << comment;
    o << "\n" << geometry << "\n  " << tex << "\n}\n\n";
  }
  return o.str();
}

}  // namespace ibl
