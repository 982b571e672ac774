// The scene exporter to POV-Ray 3.7 (DESIGN.md section 6): the same scene as the tracer
// renders, for POV-Ray as an independent reference.
//
// What the .pov text holds:
//  - `#version 3.7`, `assumed_gamma 1.0`, `ambient_light 0` and, unless disabled, the
//    radiosity block of DESIGN.md section 6 (every number settable, so a chart can vary the
//    count).
//  - Every position and direction through blender_to_povray (convention.h): POV-Ray is
//    left-handed and Y up; swapping Y and Z is the whole frame change.
//  - The camera by explicit vectors (no `look_at`, no `angle`, so no handedness rule of
//    POV-Ray's is involved): `direction` = the unit view direction, `right` = the image's
//    right (forward x up of our camera, shadow_catcher.h camera_ray) of length
//    2 tan(fov/2) W/H, `up` = the image's up of length 2 tan(fov/2). POV-Ray shoots
//    direction + (s - 1/2) right + (1/2 - t) up, which is camera_ray: same vertical fov, same
//    aspect, not mirrored.
//  - The residual map as `sky_sphere { pigment { image_map { exr "..." gamma 1.0 map_type 1
//    interpolate 2 } scale <-1, 1, 1> rotate <0, -rotation, 0> } emission rgb intensity }`:
//    bilinear, which matches EnvMap::lookup to 1e-4 (measured on the mirror sphere). The file is in
//    Blender's convention (u = 0.5 - atan2(y, x)/2pi), map_type 1 reads
//    s = atan2(y, x)/2pi after the frame change: the mirror x -> -x turns one into the other
//    (same rows, t = acos(z)/pi in both). The rotation about world +Z is a rotation about POV's
//    +Y with the opposite sign (left-handed). The intensity is the sky_sphere's `emission`.
//  - The sun (if given) as a `parallel` light_source of colour intensity E_sun / pi (DESIGN.md
//    section 6), far along the sun's direction (rotated as the map), pointing at the origin;
//    with half-angle > 0 an `area_light` of `area_light_size` x `area_light_size` elements,
//    `circular orient`, spanning the sun's disk (soft shadows); a point source when the
//    half-angle is 0. Lights are not seen by the camera or by mirrors, so the sun is also a
//    disc of radiance E_sun / (2 pi extent) (the uniform disk of the same energy) at the same
//    distance with `no_shadow no_radiosity`: the background and mirrors see it as our tracer
//    sees the input map, and radiosity does not count it twice.
//  - Materials: diffuse (mix 0) is `pigment rgb albedo` with `finish { diffuse albedo 1
//    ambient 0 emission 0 }` (`albedo`: the value is the total reflectance; with brilliance 1
//    it equals plain `diffuse 1`, POV-Ray 3.7 changelog). A mirror adds
//    `reflection { rgb mix specular }` to the diffuse part (1 - mix) albedo. A glossy Phong lobe
//    cannot be expressed exactly (radiosity gathers only diffuse light); it is exported as an
//    approximation marked by a comment: the residual's lobe as a mirror reflection of
//    mix specular (exact as the exponent grows) plus the sun's highlight as
//    `phong mix specular (n+1)/2 phong_size n` (POV-Ray's highlight is
//    amount C (r.l)^n; with C = E_sun/pi this is our normalised lobe). A Principled material
//    has no POV-Ray equivalent either (no microfacet lobe): the diffuse (1 - metallic) base
//    (1 - F0_d), the residual's lobe as a mirror reflection of F0 (a metal, `metallic`) or of
//    Fresnel's weight from `interior { ior }` (a dielectric, `fresnel on`, `conserve_energy`),
//    and the sun's highlight as `phong` of the exponent phong_exponent_for_roughness(r) (lobe.h),
//    marked by an APPROXIMATION comment.
//  - Shapes, from the parsed scene (Shape::kind and the concrete classes' accessors): sphere,
//    box; a square plane as a `polygon` of its four corners, an infinite one as `plane`; a mesh
//    as `mesh2` of the tracer's triangles, flat (vertex normals are not carried over: listed in
//    `notes`). The Mandelbulb has no POV-Ray primitive (an isosurface function cannot
//    iterate): skipped with a comment and listed in `notes`, as is a shape of kind kOther.
//  - The floor, for differential rendering (DESIGN.md section 3): when `floor` is set and the
//    scene's floor is enabled, a visible white (floor_albedo) diffuse `plane { y, height }`
//    with `no_shadow no_reflection no_radiosity`: the objects neither see it in mirrors nor
//    get light from it, as our invisible floor. Export the scene twice (with and without
//    objects); ratio = render_with / render_without on the floor pixels. With lit objects the
//    floor also gets the light they reflect (Debevec 1998); with `black_objects` only their
//    occlusion counts, as in our catcher and Cycles'.
#pragma once

#include <string>
#include <vector>

#include "ibl/light.h"
#include "ibl/scene.h"

namespace ibl {

// POV-Ray 3.7's radiosity block; the defaults are the reference settings of DESIGN.md
// section 6.
struct PovRadiosity {
  bool enabled = true;
  int count = 10000;
  double error_bound = 0.01;
  int nearest_count = 20;
  double pretrace_start = 0.08;
  double pretrace_end = 0.002;
  double minimum_reuse = 0.001;
  double maximum_reuse = 0.2;
  int recursion_limit = 1;
  double gray_threshold = 0;
  double low_error_factor = 0.7;
  double adc_bailout = 0.0001;
};

struct PovExportSettings {
  int width = 0;   // > 0 overrides the scene camera's width (only the aspect enters the .pov)
  int height = 0;  // > 0 overrides its height
  bool objects = true;       // false: leave every object out (the "without" render of the floor)
  // Every object black (no diffuse, no reflection): pure occluders. The floor's ratio with
  // them over the empty scene is the shadow catcher's ratio exactly (occlusion only, no light
  // bounced from the objects onto the floor), which the full differential render includes.
  bool black_objects = false;
  bool floor = true;         // a visible diffuse plane at the floor height, if the floor is enabled
  double floor_albedo = 1;   // its grey albedo
  bool sun_disc = true;      // the sun's disc seen by the camera and mirrors
  int area_light_size = 9;   // elements per side of the sun's area light (>= 2), if it has a size
  double sun_distance = 1e5; // how far away the light and its disc are placed
  PovRadiosity radiosity;
  std::string comment;       // a line for the header comment (no newlines)
};

// Returns the .pov text of `scene` (see above). `sun` is the split-off sun in the map's own
// frame (Lighting::sun, SunAnalysis::sun), or nullptr for none; `sky_map_path` the residual map
// as POV-Ray should find it (an EXR in Blender's convention), written into the text as is.
// `notes` (optional) receives one line per object that could not be exported. Throws
// Error(kInvalidArgument) for a scene that fails validate(), an empty sky path or one with a
// quote or newline, or settings out of range.
std::string export_povray(const Scene& scene, const DiskLight* sun, const std::string& sky_map_path,
                          const PovExportSettings& settings = {},
                          std::vector<std::string>* notes = nullptr);

}  // namespace ibl
