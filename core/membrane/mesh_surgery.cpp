#include "membrane/mesh_surgery.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

namespace cortexflow::membrane {

namespace {

/// Loops of kept triangles around each vertex: how many separate fans the vertex has (0: no
/// kept triangle). `next` maps a directed boundary edge's start to its end.
struct Boundary {
  std::map<int, std::vector<int>> next; ///< boundary edges a -> b of the kept triangles
};

/// The boundary edges (a -> b) of the triangles `kept` of `triangles`: the directed edges whose
/// reverse is not in a kept triangle.
Boundary boundary_of(const std::vector<Triangle>& triangles, const std::vector<char>& kept) {
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (kept[t] == 0) {
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      ++directed[{triangles[t][static_cast<std::size_t>(k)],
                  triangles[t][static_cast<std::size_t>((k + 1) % 3)]}];
    }
  }
  Boundary boundary;
  for (const auto& [edge, count] : directed) {
    if (directed.find({edge.second, edge.first}) == directed.end()) {
      boundary.next[edge.first].push_back(edge.second);
    }
  }
  return boundary;
}

} // namespace

std::array<MeshPiece, 2> cut_mesh(const Mesh& mesh, const std::vector<char>& side_in) {
  const auto& period = mesh.period();
  if (period[0] > 0.0 || period[1] > 0.0 || period[2] > 0.0) {
    throw SimulationError("mesh surgery: a mesh closed through a periodic axis cannot be cut "
                          "into two pieces");
  }
  const auto& triangles = mesh.triangles();
  const auto n = static_cast<std::size_t>(mesh.vertex_count());
  if (side_in.size() != n) {
    throw ParameterError("mesh surgery: one side per vertex needed");
  }
  std::vector<char> side = side_in;
  std::array<MeshPiece, 2> pieces;
  constexpr int max_rounds = 8;
  for (int round = 0;; ++round) {
    bool moved = false;
    std::array<std::vector<char>, 2> kept;
    std::array<Boundary, 2> boundary;
    for (int s = 0; s < 2; ++s) {
      kept[static_cast<std::size_t>(s)].assign(triangles.size(), 0);
      for (std::size_t t = 0; t < triangles.size(); ++t) {
        const auto& tri = triangles[t];
        kept[static_cast<std::size_t>(s)][t] =
            static_cast<char>(side[static_cast<std::size_t>(tri[0])] == s &&
                              side[static_cast<std::size_t>(tri[1])] == s &&
                              side[static_cast<std::size_t>(tri[2])] == s);
      }
      boundary[static_cast<std::size_t>(s)] =
          boundary_of(triangles, kept[static_cast<std::size_t>(s)]);
      for (const auto& [vertex, ends] : boundary[static_cast<std::size_t>(s)].next) {
        if (ends.size() > 1) { // a bow-tie on the rim: hand the vertex to the other side
          side[static_cast<std::size_t>(vertex)] = static_cast<char>(1 - s);
          moved = true;
        }
      }
    }
    if (moved) {
      if (round + 1 >= max_rounds) {
        throw SimulationError("mesh surgery: the cut leaves vertices where the surface touches "
                              "itself in a point (bow-ties) after " +
                              std::to_string(max_rounds) + " corrections");
      }
      continue;
    }
    for (std::size_t s = 0; s < 2; ++s) {
      MeshPiece& piece = pieces[s];
      std::vector<int> index(n, -1);
      for (std::size_t t = 0; t < triangles.size(); ++t) {
        if (kept[s][t] == 0) {
          continue;
        }
        Triangle tri{};
        for (std::size_t k = 0; k < 3; ++k) {
          const int v = triangles[t][k];
          if (index[static_cast<std::size_t>(v)] < 0) {
            index[static_cast<std::size_t>(v)] = static_cast<int>(piece.parent_vertex.size());
            piece.parent_vertex.push_back(v);
            piece.new_vertex.push_back(0);
          }
          tri[k] = index[static_cast<std::size_t>(v)];
        }
        piece.triangles.push_back(tri);
      }
      if (piece.triangles.empty()) {
        throw SimulationError("mesh surgery: side " + std::to_string(s) +
                              " of the cut keeps no triangle");
      }
      const auto& next = boundary[s].next;
      if (next.empty()) {
        throw SimulationError("mesh surgery: side " + std::to_string(s) +
                              " of the cut has no opening (the cut misses the surface)");
      }
      // Follow the rim from its first vertex; it must come back having used every edge.
      const int start = next.begin()->first;
      int v = start;
      std::vector<int> rim;
      do {
        rim.push_back(index[static_cast<std::size_t>(v)]);
        const auto it = next.find(v);
        if (it == next.end() || rim.size() > next.size()) {
          throw SimulationError("mesh surgery: the opening of side " + std::to_string(s) +
                                " is not a closed loop");
        }
        v = it->second.front();
      } while (v != start);
      if (rim.size() != next.size()) {
        throw SimulationError("mesh surgery: side " + std::to_string(s) + " has " +
                              std::to_string(next.size() - rim.size()) +
                              " boundary edges besides its rim of " + std::to_string(rim.size()) +
                              " (the cut crosses the surface more than once)");
      }
      if (rim.size() < 3) {
        throw SimulationError("mesh surgery: the opening of side " + std::to_string(s) +
                              " has fewer than 3 vertices");
      }
      piece.rim = std::move(rim);
    }
    return pieces;
  }
}

double enclosed_volume(const std::vector<Triangle>& triangles, const std::vector<Vertex>& x) {
  double volume = 0.0;
  for (const auto& t : triangles) {
    const Vertex& a = x[static_cast<std::size_t>(t[0])];
    const Vertex& b = x[static_cast<std::size_t>(t[1])];
    const Vertex& c = x[static_cast<std::size_t>(t[2])];
    volume += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
              a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return volume / 6.0;
}

double surface_area(const std::vector<Triangle>& triangles, const std::vector<Vertex>& x) {
  double area = 0.0;
  for (const auto& t : triangles) {
    const Vertex& a = x[static_cast<std::size_t>(t[0])];
    const Vertex& b = x[static_cast<std::size_t>(t[1])];
    const Vertex& c = x[static_cast<std::size_t>(t[2])];
    const Vertex u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const Vertex v = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double nx = u[1] * v[2] - u[2] * v[1];
    const double ny = u[2] * v[0] - u[0] * v[2];
    const double nz = u[0] * v[1] - u[1] * v[0];
    area += 0.5 * std::sqrt(nx * nx + ny * ny + nz * nz);
  }
  return area;
}

std::pair<Vertex, Vertex> loop_centre_and_area(const std::vector<int>& loop,
                                               const std::vector<Vertex>& positions) {
  Vertex centre{};
  for (int v : loop) {
    for (std::size_t a = 0; a < 3; ++a) {
      centre[a] += positions[static_cast<std::size_t>(v)][a] / static_cast<double>(loop.size());
    }
  }
  Vertex area{};
  for (std::size_t j = 0; j < loop.size(); ++j) {
    const Vertex& p = positions[static_cast<std::size_t>(loop[j])];
    const Vertex& q = positions[static_cast<std::size_t>(loop[(j + 1) % loop.size()])];
    const Vertex a = {p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]};
    const Vertex b = {q[0] - centre[0], q[1] - centre[1], q[2] - centre[2]};
    area[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
    area[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
    area[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
  }
  return {centre, area};
}

void close_piece(MeshPiece& piece, std::vector<Vertex>& positions, double relative_height,
                 int collar_rings, double collar_length, double collar_taper) {
  if (collar_rings < 0 || !(collar_length >= 0.0) ||
      (collar_rings == 0) != (collar_length == 0.0)) {
    throw ParameterError("mesh surgery: a collar needs rings >= 1 and a length > 0 (or neither)");
  }
  if (!(collar_taper > 0.0 && collar_taper <= 1.0)) {
    throw ParameterError("mesh surgery: the collar's taper must lie in (0, 1]");
  }
  std::vector<int> rim = piece.rim;
  const std::size_t m = rim.size();
  std::vector<int> remade = rim;
  auto add_vertex = [&](const Vertex& x, int parent) {
    positions.push_back(x);
    piece.parent_vertex.push_back(piece.parent_vertex[static_cast<std::size_t>(parent)]);
    piece.new_vertex.push_back(1);
    return static_cast<int>(positions.size()) - 1;
  };
  if (collar_rings > 0) {
    // A collar: copies of the rim moved outwards along the opening's normal and drawn in
    // towards its centre (ring l of c by the factor 1 - (1 - taper) l / c), the dome on the
    // last one. The volume is linear in the length: the new vertices move along one direction
    // with it, which keeps the projected areas (untapered: a prism, exactly (projected rim
    // area) x collar_length).
    const auto [rim_centre, area] = loop_centre_and_area(rim, positions);
    const double norm = std::sqrt(area[0] * area[0] + area[1] * area[1] + area[2] * area[2]);
    if (!(norm > 0.0)) {
      throw SimulationError("mesh surgery: the opening has no area (its rim is degenerate)");
    }
    const double step = collar_length / static_cast<double>(collar_rings);
    const Vertex shift = {-area[0] / norm * step, -area[1] / norm * step, -area[2] / norm * step};
    const std::vector<int> base = rim;
    for (int ring = 1; ring <= collar_rings; ++ring) {
      const double l = static_cast<double>(ring);
      const double factor = 1.0 - (1.0 - collar_taper) * l / static_cast<double>(collar_rings);
      std::vector<int> next;
      next.reserve(m);
      for (std::size_t j = 0; j < m; ++j) {
        const Vertex x = positions[static_cast<std::size_t>(base[j])];
        Vertex y{};
        for (std::size_t a = 0; a < 3; ++a) {
          y[a] = rim_centre[a] + factor * (x[a] - rim_centre[a]) + l * shift[a];
        }
        next.push_back(add_vertex(y, rim[j]));
      }
      // The quads between the two rings, split in two: the lower ring traversed backwards (as
      // the piece's triangles leave it), the upper forwards (as the next layer expects).
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t k = (j + 1) % m;
        piece.triangles.push_back({rim[k], rim[j], next[j]});
        piece.triangles.push_back({rim[k], next[j], next[k]});
      }
      remade.insert(remade.end(), next.begin(), next.end());
      rim = std::move(next);
    }
  }
  // The rim runs as the piece's triangles traverse it; its vector area points into the
  // piece (a cylinder's lower rim runs counter-clockwise seen from above), so the cap's
  // outward direction is minus it.
  const auto [centre, area] = loop_centre_and_area(rim, positions);
  double radius = 0.0;
  for (int v : rim) {
    const Vertex& p = positions[static_cast<std::size_t>(v)];
    radius += std::sqrt((p[0] - centre[0]) * (p[0] - centre[0]) +
                        (p[1] - centre[1]) * (p[1] - centre[1]) +
                        (p[2] - centre[2]) * (p[2] - centre[2])) /
              static_cast<double>(m);
  }
  const double length = std::sqrt(area[0] * area[0] + area[1] * area[1] + area[2] * area[2]);
  if (!(length > 0.0) || !(radius > 0.0)) {
    throw SimulationError("mesh surgery: the opening has no area (its rim is degenerate)");
  }
  const Vertex out = {-area[0] / length, -area[1] / length, -area[2] / length};
  // An ellipsoidal dome: the inner ring at half the radius sits at sqrt(3)/2 of its height.
  const double height = relative_height * radius;
  piece.rim_radius = radius;
  piece.rim_area = length;
  piece.rise.clear();
  std::vector<int> inner;
  if (m >= 8) {
    const std::size_t k = m / 2;
    for (std::size_t l = 0; l < k; ++l) {
      // The rim point at the same fraction of the loop, halfway towards the centre.
      const double f = static_cast<double>(l) * static_cast<double>(m) / static_cast<double>(k);
      const auto j = static_cast<std::size_t>(f);
      const double w = f - static_cast<double>(j);
      const Vertex& p = positions[static_cast<std::size_t>(rim[j % m])];
      const Vertex& q = positions[static_cast<std::size_t>(rim[(j + 1) % m])];
      Vertex x{};
      for (std::size_t a = 0; a < 3; ++a) {
        const double on_rim = (1.0 - w) * p[a] + w * q[a];
        x[a] = centre[a] + 0.5 * (on_rim - centre[a]) + 0.5 * std::sqrt(3.0) * height * out[a];
      }
      inner.push_back(add_vertex(x, rim[j % m]));
      const double up = 0.5 * std::sqrt(3.0) * radius;
      piece.rise.emplace_back(inner.back(), Vertex{up * out[0], up * out[1], up * out[2]});
    }
  }
  const Vertex apex_position = {centre[0] + height * out[0], centre[1] + height * out[1],
                                centre[2] + height * out[2]};
  const int apex = add_vertex(apex_position, rim[0]);
  piece.rise.emplace_back(apex, Vertex{radius * out[0], radius * out[1], radius * out[2]});
  auto& triangles = piece.triangles;
  if (inner.empty()) {
    for (std::size_t j = 0; j < m; ++j) {
      triangles.push_back({rim[(j + 1) % m], rim[j], apex});
    }
  } else {
    // Zip the rim (traversed backwards by the cap) with the inner ring (forwards), advancing
    // on whichever ring's next vertex comes first along the loop.
    const std::size_t k = inner.size();
    std::size_t j = 0;
    std::size_t l = 0;
    while (j < m || l < k) {
      const double next_outer = static_cast<double>(j + 1) / static_cast<double>(m);
      const double next_inner = static_cast<double>(l + 1) / static_cast<double>(k);
      if (j < m && (l >= k || next_outer <= next_inner)) {
        triangles.push_back({rim[(j + 1) % m], rim[j], inner[l % k]});
        ++j;
      } else {
        triangles.push_back({inner[l], inner[(l + 1) % k], rim[j % m]});
        ++l;
      }
    }
    for (std::size_t l2 = 0; l2 < k; ++l2) {
      triangles.push_back({inner[(l2 + 1) % k], inner[l2], apex});
    }
    remade.insert(remade.end(), inner.begin(), inner.end());
  }
  remade.push_back(apex);
  piece.remade = std::move(remade);
  piece.rim.clear();
}

} // namespace cortexflow::membrane
