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

// The sky the spheres block from a floor point, for the catcher's env_closed_form
// (shadow_catcher.h): each sphere within `occlusion_distance` blocks the cap of directions
// whose first hit on it is nearer than that distance, a cap about its centre (derived in the
// source): the union of those caps is exactly the blocked set, overlaps included, for spheres
// wholly above the floor. A point where another shape lies within the distance is left to the
// samples. Empty for a scene without spheres, where no point could use it (the caller then
// skips the tables it needs: ShadowCatcher::make_sky).
EnvBlockedCapsFn sky_blocked_by_spheres(const Scene& scene, double occlusion_distance, double floor_height,
                                        double rotation);

}  // namespace ibl
