// The Blender exporter: a self-contained Python script for Blender 3.4 to 5.0 that builds a scene of
// the tracer (scene.h) for Cycles, as the independent reference of tests/reference/ (DESIGN.md
// sections 5 and 7).
//
// What the script builds, and where it differs from the tracer:
//  - camera: a perspective camera, sensor_fit VERTICAL and angle_y = the vertical fov, at the
//    scene's position looking at look_at with up; the scene's resolution (or the settings').
//  - world: Texture Coordinate > Generated -> Mapping (TEXTURE type, Z rotation = the scene's
//    rotation: a world direction w looks the map up at Rz(-rotation) w, as the tracer) ->
//    Environment Texture (the original map, Linear) -> Background (strength = intensity).
//    world.cycles.sampling_method AUTOMATIC: Cycles importance-samples the map and the sun in
//    it (no sun split; MANUAL at 1024 gave fireflies on sunrise.exr).
//  - spheres: by default exact (a one-vertex mesh turned into a point by Geometry Nodes Mesh to
//    Points: Cycles intersects a point as an analytic sphere, with the exact normal). The
//    other mode is a smooth-shaded UV sphere of segments x rings quads: its silhouette lies
//    inside the true one by at most r (1 - cos(pi / segments)) (3.0e-4 r at 128), its
//    interpolated normals err by up to about pi / (2 rings) rad at a face's centre.
//  - boxes, planes (square of half-side `size`, or settings.far_size if infinite) and OBJ
//    meshes built from the mesh data (the same triangles as the tracer, vn as custom normals).
//  - the Mandelbulb is skipped (named in a comment and in SKIPPED): it has no mesh.
//  - materials: mix 0 -> Diffuse BSDF (albedo); a mirror -> Glossy BSDF, Sharp (specular);
//    otherwise Mix Shader (fac = mix) of Diffuse and Glossy multiscatter GGX with roughness
//    (1 / (2n + 1))^(1/4), the inverse of the addon's n = (1 / r^4 - 1) / 2 (lobes.py):
//    approximate, a GGX lobe is not a Phong lobe. A Principled material -> a Principled BSDF
//    of its base colour, metallic, roughness and IOR (on 3.x Specular = F0 / 0.08, the IOR's
//    F0): exact on 4.x and 5.x, whose Principled BSDF the tracer models; 3.x's differs
//    (separable G, no compensation, Burley's diffuse beside the specular).
//  - the floor: a square at its height, `is_shadow_catcher`, seen by camera rays only (the
//    tracer's floor is invisible to objects and secondary rays); the view layer's Shadow
//    Catcher pass is its ratio. In the Combined pass Cycles leaves the catcher transparent
//    (black, alpha 0) even with Film Transparent off: background x ratio is the composite.
//    Unlike the tracer's ratio, Cycles' includes light the objects reflect onto the floor
//    (ratio > 1 near contacts); `black_objects` removes it (every object black: only
//    shadows and occlusion remain, the tracer's definition).
//  - render: Cycles on the CPU, fixed samples and seed, no adaptive sampling, no denoising
//    (Debian's Blender has no OpenImageDenoise), a 1-pixel box filter (the tracer averages
//    samples uniform over the pixel), no caustics, no clamping, Film Transparent off,
//    Standard view transform; a multilayer float EXR (Combined, Shadow Catcher).
// The script takes options after `--`: --output PATH.exr, --samples N, --seed S,
// --no-objects (the world and the floor only), --black-objects, --no-render,
// --save-blend PATH.
// The script is the scene's data as Python globals (CAMERA, WORLD, MATERIALS, OBJECTS, SKIPPED,
// FLOOR, RENDER) followed by core/src/export/blender_scene_template.py verbatim, which the
// build embeds (core/cmake/embed_text.cmake).
#pragma once

#include <cstdint>
#include <string>

#include "ibl/scene.h"

namespace ibl {

struct BlenderExportSettings {
  std::string map_path;     // the equirectangular file the script loads (required; not builtin:)
  std::string output;       // the EXR the script writes; "" = it must be given as --output
  int samples = 256;        // Cycles samples per pixel
  std::uint32_t seed = 1;
  int width = 0;            // 0: the scene camera's
  int height = 0;
  bool exact_spheres = true;  // point-cloud spheres; false: UV spheres
  int sphere_segments = 128;  // UV spheres
  int sphere_rings = 64;
  int max_bounces = 6;
  int diffuse_bounces = 3;
  int glossy_bounces = 6;
  double far_size = 500;    // half-side of the floor and of infinite planes, metres
  bool black_objects = false;  // every object's material black (the floor's ratio without bounce)
};

// The script's text, from the parsed scene alone (its shapes carry their parameters; meshes
// their triangles as the tracer has them). Throws Error(kInvalidArgument) for an invalid scene,
// a missing or builtin map path, settings out of range, or a shape of kind kOther.
std::string export_blender_script(const Scene& scene, const BlenderExportSettings& settings);

}  // namespace ibl
