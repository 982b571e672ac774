#include "render/mesh.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "ibl/error.h"
#include "ibl/limits.h"

namespace ibl {

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

[[noreturn]] void obj_error(const std::string& path, int line, const std::string& what) {
  throw Error(ErrorCode::kInvalidArgument,
              "'" + path + "' line " + std::to_string(line) + ": " + what);
}

double parse_number(const std::string& token, const std::string& path, int line) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    obj_error(path, line, "bad number '" + token + "'");
  }
  return v;
}

// An OBJ index (1-based, or negative from the end) into a list of `count` items.
int resolve_index(const std::string& token, int count, const std::string& path, int line) {
  char* end = nullptr;
  errno = 0;
  const long i = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE) {
    obj_error(path, line, "bad index '" + token + "'");
  }
  const long r = i > 0 ? i - 1 : count + i;
  if (i == 0 || r < 0 || r >= count) {
    obj_error(path, line, "index " + token + " out of range (" + std::to_string(count) + " defined)");
  }
  return static_cast<int>(r);
}

// Moller and Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection", in double.
bool intersect_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Ray& ray,
                        double t_min, double t_max, double* t, double* u, double* v) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 pv = ray.direction.cross(e2);
  const double det = e1.dot(pv);
  if (det == 0 || !std::isfinite(det)) return false;
  const double inv = 1.0 / det;
  const Vec3 tv = ray.origin - p0;
  const double a = tv.dot(pv) * inv;
  if (a < 0 || a > 1) return false;
  const Vec3 qv = tv.cross(e1);
  const double b = ray.direction.dot(qv) * inv;
  if (b < 0 || a + b > 1) return false;
  const double tt = e2.dot(qv) * inv;
  if (!(tt > t_min && tt < t_max)) return false;
  *t = tt;
  *u = a;
  *v = b;
  return true;
}

}  // namespace

TriangleMesh load_obj(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw Error(ErrorCode::kFileNotFound, "'" + path + "': no such file");
  }
  if (!S_ISREG(st.st_mode)) {
    throw Error(ErrorCode::kFileUnreadable, "'" + path + "': not a regular file");
  }
  if (st.st_size > kMaxObjFileBytes) {
    throw Error(ErrorCode::kTooLarge, "'" + path + "': " + std::to_string(st.st_size) +
                                          " bytes, over the limit of " + std::to_string(kMaxObjFileBytes) +
                                          " bytes for an OBJ mesh");
  }
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::kFileUnreadable, "'" + path + "': cannot open");
  TriangleMesh mesh;
  std::string text;
  int line = 0;
  // Lines are read into a bounded buffer, never whole: one line of gigabytes is refused at
  // its first kMaxObjLineBytes bytes instead of being held in memory.
  std::vector<char> buffer(static_cast<std::size_t>(kMaxObjLineBytes) + 1);
  while (in.getline(buffer.data(), static_cast<std::streamsize>(buffer.size()))) {
    ++line;
    text.assign(buffer.data());
    std::istringstream ss(text);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    if (key == "v" || key == "vn") {
      std::string tok[3];
      if (!(ss >> tok[0] >> tok[1] >> tok[2])) obj_error(path, line, "expected 3 coordinates");
      const Vec3 p(parse_number(tok[0], path, line), parse_number(tok[1], path, line),
                   parse_number(tok[2], path, line));
      if (key == "v") {
        mesh.positions.push_back(p);
      } else {
        if (p.length() == 0) obj_error(path, line, "zero normal");
        mesh.normals.push_back(p.normalized());
      }
    } else if (key == "f") {
      std::vector<int> pos, nrm;
      std::string corner;
      while (ss >> corner) {
        const std::size_t s1 = corner.find('/');
        pos.push_back(resolve_index(corner.substr(0, s1), static_cast<int>(mesh.positions.size()),
                                    path, line));
        int n = -1;
        if (s1 != std::string::npos) {
          const std::size_t s2 = corner.find('/', s1 + 1);
          if (s2 != std::string::npos && s2 + 1 < corner.size()) {
            n = resolve_index(corner.substr(s2 + 1), static_cast<int>(mesh.normals.size()), path,
                              line);
          }
        }
        nrm.push_back(n);
      }
      if (pos.size() < 3) obj_error(path, line, "a face needs at least 3 vertices");
      for (std::size_t k = 1; k + 1 < pos.size(); ++k) {  // fan triangulation
        mesh.triangles.push_back({pos[0], pos[k], pos[k + 1]});
        mesh.normal_ids.push_back({nrm[0], nrm[k], nrm[k + 1]});
      }
    }
  }
  if (in.bad()) throw Error(ErrorCode::kFileUnreadable, "'" + path + "': read error");
  if (!in.eof()) {
    // getline stopped without reaching the end: the line did not fit the buffer.
    obj_error(path, line + 1, "line longer than " + std::to_string(kMaxObjLineBytes) + " bytes");
  }
  if (mesh.triangles.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "'" + path + "': no faces");
  }
  return mesh;
}

void transform_mesh(TriangleMesh* mesh, double scale, const Vec3& translate) {
  for (Vec3& p : mesh->positions) p = p * scale + translate;
}

double MeshShape::ray_cost() const {
  return 4.0 + 2.0 * std::log2(static_cast<double>(order_.size()) + 1.0);
}

MeshShape::MeshShape(TriangleMesh mesh, MeshSource source)
    : mesh_(std::move(mesh)), source_(std::move(source)) {
  const int nv = static_cast<int>(mesh_.positions.size());
  const int nn = static_cast<int>(mesh_.normals.size());
  if (mesh_.normal_ids.size() != mesh_.triangles.size()) {
    mesh_.normal_ids.assign(mesh_.triangles.size(), {-1, -1, -1});
  }
  std::vector<Bounds> tri_bounds(mesh_.triangles.size());
  std::vector<Vec3> centroids(mesh_.triangles.size());
  for (std::size_t i = 0; i < mesh_.triangles.size(); ++i) {
    const auto& tri = mesh_.triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= nv) {
        throw Error(ErrorCode::kInvalidArgument, "mesh: vertex index out of range");
      }
      const int n = mesh_.normal_ids[i][k];
      if (n < -1 || n >= nn) throw Error(ErrorCode::kInvalidArgument, "mesh: normal index out of range");
    }
    const Vec3 &a = mesh_.positions[tri[0]], &b = mesh_.positions[tri[1]], &c = mesh_.positions[tri[2]];
    if (!finite(a) || !finite(b) || !finite(c)) {
      throw Error(ErrorCode::kInvalidArgument, "mesh: non-finite vertex");
    }
    for (const Vec3* p : {&a, &b, &c}) {
      if (std::max({std::fabs(p->x), std::fabs(p->y), std::fabs(p->z)}) > kMaxCoordinate) {
        throw Error(ErrorCode::kInvalidArgument,
                    "mesh: a vertex lies beyond 1e12 from the origin (check its scale and translate)");
      }
    }
    if ((b - a).cross(c - a).length() == 0) continue;  // degenerate: can never be hit
    tri_bounds[i].extend(a);
    tri_bounds[i].extend(b);
    tri_bounds[i].extend(c);
    centroids[i] = (a + b + c) / 3.0;
    order_.push_back(static_cast<int>(i));
  }
  if (order_.empty()) throw Error(ErrorCode::kInvalidArgument, "mesh: no non-degenerate triangles");
  nodes_.reserve(2 * order_.size());
  nodes_.emplace_back();
  build(0, static_cast<int>(order_.size()), tri_bounds, centroids);
}

// Builds the tree over order_[begin, end) from the root (nodes_[0]) down, with an explicit
// stack of ranges. Returns the root's index.
int MeshShape::build(int begin, int end, std::vector<Bounds>& tri_bounds,
                     std::vector<Vec3>& centroids) {
  struct Task { int node, begin, end, depth; };
  std::vector<Task> stack{{0, begin, end, 0}};
  // Depth is capped below the traversal stack's size (128 entries, 2 per level).
  constexpr int kBins = 12;
  constexpr int kLeafSize = 4;
  while (!stack.empty()) {
    const Task task = stack.back();
    stack.pop_back();
    Bounds box, cbox;
    for (int i = task.begin; i < task.end; ++i) {
      box.extend(tri_bounds[order_[i]]);
      cbox.extend(centroids[order_[i]]);
    }
    nodes_[task.node].bounds = box;
    const int count = task.end - task.begin;
    auto make_leaf = [&] {
      nodes_[task.node].first = task.begin;
      nodes_[task.node].count = count;
    };
    if (count <= kLeafSize || task.depth >= 60) { make_leaf(); continue; }
    // Binned SAH over the centroid bounds on every axis: cost of a split = A_l N_l + A_r N_r
    // (relative to the parent; traversal cost 1 triangle test).
    double best_cost = std::numeric_limits<double>::infinity();
    int best_axis = -1, best_split = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = cbox.lo[axis], hi = cbox.hi[axis];
      if (!(hi > lo)) continue;
      Bounds bin_box[kBins];
      int bin_count[kBins] = {};
      const double scale = kBins / (hi - lo);
      for (int i = task.begin; i < task.end; ++i) {
        const int t = order_[i];
        const int b = std::min(kBins - 1, static_cast<int>((centroids[t][axis] - lo) * scale));
        bin_box[b].extend(tri_bounds[t]);
        ++bin_count[b];
      }
      double right_area[kBins];
      int right_count[kBins];
      Bounds acc;
      int n = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.extend(bin_box[b]);
        n += bin_count[b];
        right_area[b] = acc.surface_area();
        right_count[b] = n;
      }
      acc = Bounds{};
      n = 0;
      for (int b = 0; b < kBins - 1; ++b) {
        acc.extend(bin_box[b]);
        n += bin_count[b];
        if (n == 0 || right_count[b + 1] == 0) continue;
        const double cost = acc.surface_area() * n + right_area[b + 1] * right_count[b + 1];
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = axis;
          best_split = b + 1;
        }
      }
    }
    int mid;
    if (best_axis < 0) {
      // All centroids coincide: split the range in half so the tree stays bounded.
      mid = task.begin + count / 2;
    } else {
      if (best_cost / box.surface_area() >= count && count <= 16) { make_leaf(); continue; }
      const double lo = cbox.lo[best_axis];
      const double scale = kBins / (cbox.hi[best_axis] - lo);
      int* split = std::partition(order_.data() + task.begin, order_.data() + task.end, [&](int t) {
        return std::min(kBins - 1, static_cast<int>((centroids[t][best_axis] - lo) * scale)) < best_split;
      });
      mid = static_cast<int>(split - order_.data());
      if (mid == task.begin || mid == task.end) mid = task.begin + count / 2;
    }
    const int left = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[task.node].first = left;
    nodes_[task.node].count = 0;
    stack.push_back({left + 1, mid, task.end, task.depth + 1});
    stack.push_back({left, task.begin, mid, task.depth + 1});
  }
  return 0;
}

template <bool kAnyHit>
bool MeshShape::traverse(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  const Vec3 inv(1.0 / ray.direction.x, 1.0 / ray.direction.y, 1.0 / ray.direction.z);
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  double closest = t_max;
  int hit_tri = -1;
  double hit_u = 0, hit_v = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    double t0, t1;
    if (!ray_bounds(node.bounds, ray, inv, t_min, closest, &t0, &t1)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const auto& tri = mesh_.triangles[order_[i]];
        double t, u, v;
        if (intersect_triangle(mesh_.positions[tri[0]], mesh_.positions[tri[1]],
                               mesh_.positions[tri[2]], ray, t_min, closest, &t, &u, &v)) {
          if (kAnyHit) return true;
          closest = t;
          hit_tri = order_[i];
          hit_u = u;
          hit_v = v;
        }
      }
    } else {
      // Visit the nearer child first so `closest` shrinks early.
      const int l = node.first, r = node.first + 1;
      const double dl = nodes_[l].bounds.center()[0] * ray.direction.x +
                        nodes_[l].bounds.center()[1] * ray.direction.y +
                        nodes_[l].bounds.center()[2] * ray.direction.z;
      const double dr = nodes_[r].bounds.center()[0] * ray.direction.x +
                        nodes_[r].bounds.center()[1] * ray.direction.y +
                        nodes_[r].bounds.center()[2] * ray.direction.z;
      if (dl < dr) {
        stack[top++] = r;
        stack[top++] = l;
      } else {
        stack[top++] = l;
        stack[top++] = r;
      }
    }
  }
  if (hit_tri < 0) return false;
  const auto& tri = mesh_.triangles[hit_tri];
  const Vec3 &a = mesh_.positions[tri[0]], &b = mesh_.positions[tri[1]], &c = mesh_.positions[tri[2]];
  Vec3 geometric = (b - a).cross(c - a).normalized();
  Vec3 n = geometric;
  const auto& ni = mesh_.normal_ids[hit_tri];
  if (ni[0] >= 0 && ni[1] >= 0 && ni[2] >= 0) {
    const Vec3 s = mesh_.normals[ni[0]] * (1 - hit_u - hit_v) + mesh_.normals[ni[1]] * hit_u +
                   mesh_.normals[ni[2]] * hit_v;
    if (s.length() > 0) n = s.normalized();
  }
  // Shade the side the ray came from; a smooth normal is flipped with the geometric one.
  if (geometric.dot(ray.direction) > 0) {
    geometric = -geometric;
    n = -n;
  }
  hit->t = closest;
  hit->normal = n;
  hit->offset = position_offset(ray.origin + ray.direction * closest) * 10.0;
  return true;
}

bool MeshShape::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  return traverse<false>(ray, t_min, t_max, hit);
}

bool MeshShape::occludes(const Ray& ray, double t_min, double t_max) const {
  SurfaceHit h;
  return traverse<true>(ray, t_min, t_max, &h);
}

}  // namespace ibl
