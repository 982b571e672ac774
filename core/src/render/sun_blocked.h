// The shadow catcher's sun term in closed form (shadow_catcher.h, SunBlockedMomentFn), where
// only spheres can block the sun: from a floor point p, a sphere of centre c and radius R covers the cap about c - p of half-angle asin(R / |c - p|),
// and the blocked part of the sun's disk is the lens of the two caps (sphere/cap_moment.h).
// Exact for any number of spheres whose caps do not overlap one another on the disk; a point
// where two do, or where another shape's bounding sphere reaches the disk, or inside a
// sphere, is left to the catcher's cone samples. The catcher works in the map frame (the world
// turned by -rotation about +Z, tracer.h): p comes in rotated, the moment goes out rotated back.
// None (an empty function) for a point sun.
#pragma once

#include "ibl/light.h"
#include "ibl/scene.h"
#include "ibl/shadow_catcher.h"

namespace ibl {

SunBlockedMomentFn sun_blocked_by_spheres(const Scene& scene, const DiskLight& sun_map, double rotation);

}  // namespace ibl
