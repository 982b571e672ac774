// Orthonormal frames around a direction.
#pragma once

#include "ibl/types.h"

namespace ibl {

struct Frame {
  Vec3 t;  // tangent
  Vec3 b;  // bitangent
  Vec3 n;  // the axis
  Vec3 to_world(const Vec3& local) const { return t * local.x + b * local.y + n * local.z; }
  Vec3 to_local(const Vec3& w) const { return Vec3(w.dot(t), w.dot(b), w.dot(n)); }
};

// The branchless basis of Duff, Burgess, Christensen, Hery, Kensler, Liani, Villemin 2017,
// "Building an Orthonormal Basis, Revisited" (JCGT 6(1)), listing 3. Orthonormal to about
// 6e-8 in float for every unit n, including n = (+-1, 0, 0) and n near -Z, where the seed's
// frame normalize(0, -n.z, n.y) divides by zero. n must be unit length.
Frame make_frame(const Vec3& n);

}  // namespace ibl
