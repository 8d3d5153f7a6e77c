#include "membrane/mesh_remeshing.hpp"

#include "membrane/mesh_redistribution.hpp"
#include "utils/errors.hpp"
#include "utils/vector3.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <utility>

namespace cortexflow::membrane {

namespace {

using Vec = vector3::Vec3;
using vector3::add_scaled;
using vector3::cross;
using vector3::dot;
using vector3::norm;
using vector3::sub;

/// Below this a remaining triangle of a collapse is too poor, and a collapse may turn no
/// triangle's normal by more than 60 degrees (cos = 0.5): the surface keeps its orientation.
constexpr double minimum_quality = 0.3;
constexpr double minimum_normal_cosine = 0.5;

Vec twice_area_normal(const Vec& a, const Vec& b, const Vec& c) {
  return cross(sub(b, a), sub(c, a));
}

double quality(const Vec& a, const Vec& b, const Vec& c) {
  return triangle_quality(sub(b, a), sub(c, a));
}

/// The angle of triangle (a, b, c) at a.
double angle_at(const Vec& a, const Vec& b, const Vec& c) {
  const Vec u = sub(b, a);
  const Vec v = sub(c, a);
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

double cosine(const Vec& a, const Vec& b) {
  const double scale = norm(a) * norm(b);
  return scale > 0.0 ? dot(a, b) / scale : -1.0;
}

/// One pass's working copy of the mesh: triangles that die are marked, nodes that merge away
/// are marked; the adjacency is the pass's starting mesh's, valid for the nodes an operation has
/// not blocked.
struct Pass {
  const Mesh& mesh;
  std::vector<Vec>& x;   // current positions
  std::vector<Vec>& ref; // reference positions
  const std::vector<char>& pinned;
  std::vector<Triangle> triangles;
  std::vector<char> triangle_alive;
  std::vector<char> removed;
  std::vector<char> blocked;
  std::vector<int> valence;
  RemeshReport& report;

  Pass(const Mesh& m, std::vector<Vec>& positions, std::vector<Vec>& reference,
       const std::vector<char>& pinned_nodes, RemeshReport& r)
      : mesh(m), x(positions), ref(reference), pinned(pinned_nodes), triangles(m.triangles()),
        triangle_alive(triangles.size(), 1), removed(positions.size(), 0),
        blocked(positions.size(), 0), valence(positions.size(), 0), report(r) {
    const auto& offsets = mesh.one_ring_offsets();
    for (std::size_t v = 0; v < positions.size(); ++v) {
      valence[v] = offsets[v + 1] - offsets[v];
    }
  }

  [[nodiscard]] bool is_pinned(int v) const {
    return !pinned.empty() && pinned[static_cast<std::size_t>(v)] != 0;
  }

  /// Blocks the closed two-ring of v for the rest of the pass.
  void block_around(int v) {
    const auto& offsets = mesh.one_ring_offsets();
    const auto& ring = mesh.one_ring_vertices();
    blocked[static_cast<std::size_t>(v)] = 1;
    for (int k = offsets[static_cast<std::size_t>(v)]; k < offsets[static_cast<std::size_t>(v) + 1];
         ++k) {
      const int w = ring[static_cast<std::size_t>(k)];
      blocked[static_cast<std::size_t>(w)] = 1;
      for (int q = offsets[static_cast<std::size_t>(w)];
           q < offsets[static_cast<std::size_t>(w) + 1]; ++q) {
        blocked[static_cast<std::size_t>(ring[static_cast<std::size_t>(q)])] = 1;
      }
    }
  }

  [[nodiscard]] const Vec& at(int v) const { return x[static_cast<std::size_t>(v)]; }

  /// Tries to flip edge e of the pass's mesh; true if it did.
  bool try_flip(std::size_t e, double flip_cosine) {
    const auto& flap = mesh.dihedrals()[e]; // (c, a, b, d): left (a, b, c), right (b, a, d)
    const int c = flap[0];
    const int a = flap[1];
    const int b = flap[2];
    const int d = flap[3];
    for (int v : {a, b, c, d}) {
      if (blocked[static_cast<std::size_t>(v)] != 0) {
        return false;
      }
    }
    if (is_pinned(a) && is_pinned(b)) {
      return false; // the material between two pinned nodes is held by index: its mesh stays
    }
    if (c == d || valence[static_cast<std::size_t>(a)] < 5 ||
        valence[static_cast<std::size_t>(b)] < 5) {
      return false;
    }
    // c and d must not be neighbours already (the new edge would be doubled).
    const auto& offsets = mesh.one_ring_offsets();
    const auto& ring = mesh.one_ring_vertices();
    for (int k = offsets[static_cast<std::size_t>(c)]; k < offsets[static_cast<std::size_t>(c) + 1];
         ++k) {
      if (ring[static_cast<std::size_t>(k)] == d) {
        return false;
      }
    }
    const Vec& pa = at(a);
    const Vec& pb = at(b);
    const Vec& pc = at(c);
    const Vec& pd = at(d);
    if (angle_at(pc, pa, pb) + angle_at(pd, pb, pa) <= std::numbers::pi + 1e-9) {
      return false; // Delaunay already
    }
    const Vec left = twice_area_normal(pa, pb, pc);
    const Vec right = twice_area_normal(pb, pa, pd);
    if (cosine(left, right) < flip_cosine) {
      return false; // a fold or a ridge: flipping it would change the shape
    }
    // New triangles (a, d, c) and (d, b, c) (the quad's boundary a -> d -> b -> c).
    const Vec first = twice_area_normal(pa, pd, pc);
    const Vec second = twice_area_normal(pd, pb, pc);
    if (cosine(first, second) < flip_cosine || cosine(first, left) < flip_cosine ||
        cosine(second, left) < flip_cosine) {
      return false;
    }
    const double old_worst = std::min(quality(pa, pb, pc), quality(pb, pa, pd));
    const double new_worst = std::min(quality(pa, pd, pc), quality(pd, pb, pc));
    if (!(new_worst > old_worst)) {
      return false;
    }
    const auto& sides = mesh.edge_triangles()[e];
    triangles[static_cast<std::size_t>(sides[0])] = {a, d, c};
    triangles[static_cast<std::size_t>(sides[1])] = {d, b, c};
    --valence[static_cast<std::size_t>(a)];
    --valence[static_cast<std::size_t>(b)];
    ++valence[static_cast<std::size_t>(c)];
    ++valence[static_cast<std::size_t>(d)];
    for (int v : {a, b, c, d}) {
      block_around(v);
    }
    ++report.flips;
    return true;
  }

  /// Tries to collapse edge e of the pass's mesh; true if it did.
  bool try_collapse(std::size_t e, int max_valence) {
    const auto& flap = mesh.dihedrals()[e];
    const int c = flap[0];
    int keep = flap[1];
    int gone = flap[2];
    const int d = flap[3];
    for (int v : {keep, gone, c, d}) {
      if (blocked[static_cast<std::size_t>(v)] != 0) {
        return false;
      }
    }
    if (is_pinned(keep) && is_pinned(gone)) {
      return false;
    }
    if (is_pinned(gone)) {
      std::swap(keep, gone);
    }
    const auto k = static_cast<std::size_t>(keep);
    const auto g = static_cast<std::size_t>(gone);
    // Link condition: keep and gone share exactly the neighbours c and d.
    const auto& offsets = mesh.one_ring_offsets();
    const auto& ring = mesh.one_ring_vertices();
    const auto& ring_triangles = mesh.one_ring_triangles();
    int shared = 0;
    for (int p = offsets[k]; p < offsets[k + 1]; ++p) {
      const int w = ring[static_cast<std::size_t>(p)];
      for (int q = offsets[g]; q < offsets[g + 1]; ++q) {
        if (ring[static_cast<std::size_t>(q)] == w) {
          ++shared;
        }
      }
    }
    if (shared != 2 || valence[static_cast<std::size_t>(c)] < 5 ||
        valence[static_cast<std::size_t>(d)] < 5 || valence[k] + valence[g] - 4 > max_valence ||
        valence[k] + valence[g] - 4 < 4 || mesh.vertex_count() - 1 < 6) {
      return false;
    }
    const auto& sides = mesh.edge_triangles()[e];
    // The triangles around keep and gone (each once), and those of them that stay, with `gone`
    // replaced by `keep`.
    std::vector<int> around;
    for (std::size_t v : {k, g}) {
      for (int p = offsets[v]; p < offsets[v + 1]; ++p) {
        const int t = ring_triangles[static_cast<std::size_t>(p)];
        if (std::find(around.begin(), around.end(), t) == around.end()) {
          around.push_back(t);
        }
      }
    }
    std::vector<std::pair<int, Triangle>> changed;
    for (int t : around) {
      if (t == sides[0] || t == sides[1]) {
        continue;
      }
      Triangle tri = triangles[static_cast<std::size_t>(t)];
      std::replace(tri.begin(), tri.end(), gone, keep);
      changed.emplace_back(t, tri);
    }
    // The merged node's place: a pinned node's own; otherwise on the line through the midpoint
    // along the mean normal of the triangles around, where the enclosed volume stays. Six times
    // the volume is the sum of det(p, q, r) over the triangles (tetrahedra with the origin), and
    // those around change; with the merged corner at midpoint + s normal it is linear in s.
    Vec place = at(keep);
    if (!is_pinned(keep)) {
      const Vec midpoint = add_scaled(at(keep), sub(at(gone), at(keep)), 0.5);
      Vec normal{0.0, 0.0, 0.0};
      double before = 0.0;
      for (int t : around) {
        const auto& tri = triangles[static_cast<std::size_t>(t)];
        normal = add_scaled(normal, twice_area_normal(at(tri[0]), at(tri[1]), at(tri[2])), 1.0);
        before += dot(at(tri[0]), cross(at(tri[1]), at(tri[2])));
      }
      double constant = 0.0;
      double slope = 0.0;
      for (const auto& entry : changed) {
        const Triangle& tri = entry.second;
        // det(p, q, r) is invariant under cyclic shifts: start it at the merged corner.
        const auto which =
            static_cast<std::size_t>(std::find(tri.begin(), tri.end(), keep) - tri.begin());
        const Vec qr = cross(at(tri[(which + 1) % 3]), at(tri[(which + 2) % 3]));
        constant += dot(midpoint, qr);
        slope += dot(normal, qr);
      }
      place = midpoint;
      if (std::abs(slope) > 0.0) {
        const double s = (before - constant) / slope;
        // Only a small correction (at most a quarter of the edge): a volume that the line
        // cannot keep without a spike is left to the volume conservation.
        const double limit = 0.25 * norm(sub(at(gone), at(keep))) / std::max(norm(normal), 1e-300);
        place = add_scaled(midpoint, normal, std::clamp(s, -limit, limit));
      }
    }
    // No remaining triangle may turn over or become a sliver.
    for (const auto& [t, tri] : changed) {
      const auto& old_tri = triangles[static_cast<std::size_t>(t)];
      const Vec old_normal = twice_area_normal(at(old_tri[0]), at(old_tri[1]), at(old_tri[2]));
      std::array<Vec, 3> corner{};
      for (std::size_t j = 0; j < 3; ++j) {
        corner[j] = tri[j] == keep ? place : at(tri[j]);
      }
      const Vec new_normal = twice_area_normal(corner[0], corner[1], corner[2]);
      if (cosine(new_normal, old_normal) < minimum_normal_cosine ||
          quality(corner[0], corner[1], corner[2]) < minimum_quality) {
        return false;
      }
    }
    for (const auto& [t, tri] : changed) {
      triangles[static_cast<std::size_t>(t)] = tri;
    }
    triangle_alive[static_cast<std::size_t>(sides[0])] = 0;
    triangle_alive[static_cast<std::size_t>(sides[1])] = 0;
    if (!is_pinned(keep)) {
      ref[k] = add_scaled(ref[k], sub(ref[g], ref[k]), 0.5);
    }
    x[k] = place;
    removed[g] = 1;
    valence[k] += valence[g] - 4;
    --valence[static_cast<std::size_t>(c)];
    --valence[static_cast<std::size_t>(d)];
    block_around(keep);
    block_around(gone);
    ++report.collapses;
    return true;
  }
};

} // namespace

void validate(const RemeshOptions& options) {
  if (!(options.collapse_ratio >= 0.0 && options.collapse_ratio <= 0.8)) {
    throw_parameter_error(
        "Remeshing", "collapse_ratio", options.collapse_ratio,
        "0 <= collapse_ratio <= 0.8 (times the mean edge length; 0: no collapses)");
  }
  if (!(options.flip_angle > 0.0 && options.flip_angle <= 0.5 * std::numbers::pi)) {
    throw_parameter_error("Remeshing", "flip_angle", options.flip_angle,
                          "0 < flip_angle <= pi/2 (radians)");
  }
  if (options.max_valence < 6 || options.max_valence > 12) {
    throw_parameter_error("Remeshing", "max_valence", options.max_valence,
                          "6 <= max_valence <= 12");
  }
  if (options.passes < 1 || options.passes > 20) {
    throw_parameter_error("Remeshing", "passes", options.passes, "an integer from 1 to 20");
  }
}

void RemeshReport::merge(const RemeshReport& other) {
  flips += other.flips;
  collapses += other.collapses;
  worst_quality_before = std::min(worst_quality_before, other.worst_quality_before);
  worst_quality_after = std::min(worst_quality_after, other.worst_quality_after);
}

RemeshResult remesh(const Mesh& mesh, const NodeArrays& positions, const NodeArrays& reference,
                    const std::vector<char>& pinned, const RemeshOptions& options) {
  validate(options);
  require_node_entries("Remeshing", mesh, positions, reference, pinned);
  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  RemeshResult result;
  result.report.worst_quality_before = worst_triangle_quality(mesh, positions);
  result.report.worst_quality_after = result.report.worst_quality_before;
  const auto& period = mesh.period();
  if (period[0] > 0.0 || period[1] > 0.0 || period[2] > 0.0) {
    return result;
  }
  std::vector<Vec> x = positions.to_vertices();
  std::vector<Vec> ref = reference.to_vertices();
  std::vector<char> pins = pinned;
  std::vector<int> parent(n);
  for (std::size_t i = 0; i < n; ++i) {
    parent[i] = static_cast<int>(i);
  }
  // The collapse length is fixed by the mesh as it came: later passes judge the same edges.
  double mean_length = 0.0;
  for (const auto& edge : mesh.edges()) {
    mean_length +=
        norm(sub(x[static_cast<std::size_t>(edge[1])], x[static_cast<std::size_t>(edge[0])]));
  }
  mean_length /= static_cast<double>(std::max(mesh.edge_count(), 1));
  const double collapse_length = options.collapse_ratio * mean_length;
  const double flip_cosine = std::cos(options.flip_angle);

  std::shared_ptr<const Mesh> current;
  const Mesh* working = &mesh;
  for (int pass = 0; pass < options.passes; ++pass) {
    const int done_before = result.report.flips + result.report.collapses;
    Pass step(*working, x, ref, pins, result.report);
    // Collapses, shortest edge first.
    std::vector<std::pair<double, std::size_t>> short_edges;
    const auto& edges = working->edges();
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const double length = norm(
          sub(x[static_cast<std::size_t>(edges[e][1])], x[static_cast<std::size_t>(edges[e][0])]));
      if (length < collapse_length) {
        short_edges.emplace_back(length, e);
      }
    }
    std::sort(short_edges.begin(), short_edges.end());
    for (const auto& entry : short_edges) {
      step.try_collapse(entry.second, options.max_valence);
    }
    if (options.flip) {
      for (std::size_t e = 0; e < edges.size(); ++e) {
        step.try_flip(e, flip_cosine);
      }
    }
    if (result.report.flips + result.report.collapses == done_before) {
      break;
    }
    // Compact: drop the merged-away nodes and the dead triangles, renumber.
    std::vector<int> index(x.size(), -1);
    std::vector<Vec> kept_x;
    std::vector<Vec> kept_ref;
    std::vector<char> kept_pins;
    std::vector<int> kept_parent;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (step.removed[i] != 0) {
        continue;
      }
      index[i] = static_cast<int>(kept_x.size());
      kept_x.push_back(x[i]);
      kept_ref.push_back(ref[i]);
      kept_parent.push_back(parent[i]);
      if (!pins.empty()) {
        kept_pins.push_back(pins[i]);
      }
    }
    std::vector<Triangle> kept_triangles;
    for (std::size_t t = 0; t < step.triangles.size(); ++t) {
      if (step.triangle_alive[t] == 0) {
        continue;
      }
      Triangle tri = step.triangles[t];
      for (int& corner : tri) {
        corner = index[static_cast<std::size_t>(corner)];
      }
      kept_triangles.push_back(tri);
    }
    x = std::move(kept_x);
    ref = std::move(kept_ref);
    pins = std::move(kept_pins);
    parent = std::move(kept_parent);
    try {
      current = std::make_shared<const Mesh>(ref, std::move(kept_triangles));
    } catch (const ParameterError& error) {
      throw SimulationError(std::string("Remeshing: the changed mesh is not a closed surface (") +
                            error.what() + ")");
    }
    working = current.get();
  }
  if (!current) {
    return result;
  }
  result.mesh = current;
  result.positions = NodeArrays::from_vertices(x);
  result.reference = NodeArrays::from_vertices(ref);
  result.parent_node = std::move(parent);
  result.report.worst_quality_after = worst_triangle_quality(*current, result.positions);
  return result;
}

} // namespace cortexflow::membrane
