// Mesh checks on construction (each bad input a ParameterError naming what is wrong) and the
// derived topology: edges, flaps, ordered one-rings; geometry of a cube and a tetrahedron.

#include "membrane/mesh.hpp"
#include "utils/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using cortexflow::ParameterError;
using cortexflow::membrane::Mesh;
using cortexflow::membrane::Triangle;
using cortexflow::membrane::Vertex;

// Unit cube [0, 1]^3, 12 triangles, counter-clockwise from outside.
std::vector<Vertex> cube_vertices() {
  return {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
}
std::vector<Triangle> cube_triangles() {
  return {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
          {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
}

std::string message_of(const std::vector<Vertex>& v, const std::vector<Triangle>& t,
                       bool reorient = false) {
  try {
    Mesh mesh(v, t, reorient);
  } catch (const ParameterError& error) {
    return error.what();
  }
  return "";
}

TEST(Mesh, CubeGeometryIsExact) {
  const Mesh mesh(cube_vertices(), cube_triangles());
  EXPECT_EQ(mesh.edge_count(), 18); // Euler: V - E + F = 8 - 18 + 12 = 2
  EXPECT_NEAR(mesh.volume(mesh.vertices()), 1.0, 1e-14);
  EXPECT_NEAR(mesh.area(mesh.vertices()), 6.0, 1e-14);
  const auto c = mesh.centroid(mesh.vertices());
  for (double x : c) {
    EXPECT_NEAR(x, 0.5, 1e-14);
  }
  EXPECT_FALSE(mesh.was_reoriented());
}

TEST(Mesh, FlapsAndOneRingsFollowTheOrientation) {
  const Mesh mesh(cube_vertices(), cube_triangles());
  const auto& tris = mesh.triangles();
  for (std::size_t e = 0; e < mesh.edges().size(); ++e) {
    const auto [a, b] = mesh.edges()[e];
    const auto [left, right] = mesh.edge_triangles()[e];
    const auto& flap = mesh.dihedrals()[e];
    EXPECT_EQ(flap[1], a);
    EXPECT_EQ(flap[2], b);
    // (a, b, c) is a cyclic rotation of the left triangle, (b, a, d) of the right one.
    auto cyclic = [](const Triangle& t, int x, int y, int z) {
      for (int k = 0; k < 3; ++k) {
        if (t[static_cast<std::size_t>(k)] == x && t[static_cast<std::size_t>((k + 1) % 3)] == y &&
            t[static_cast<std::size_t>((k + 2) % 3)] == z) {
          return true;
        }
      }
      return false;
    };
    EXPECT_TRUE(cyclic(tris[static_cast<std::size_t>(left)], a, b, flap[0]));
    EXPECT_TRUE(cyclic(tris[static_cast<std::size_t>(right)], b, a, flap[3]));
  }
  // Around vertex v, consecutive neighbours p, q and v form a triangle (v, p, q).
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const int begin = mesh.one_ring_offsets()[static_cast<std::size_t>(v)];
    const int end = mesh.one_ring_offsets()[static_cast<std::size_t>(v) + 1];
    for (int k = begin; k < end; ++k) {
      const int p = mesh.one_ring_vertices()[static_cast<std::size_t>(k)];
      const int q = mesh.one_ring_vertices()[static_cast<std::size_t>(k + 1 < end ? k + 1 : begin)];
      const auto& t =
          tris[static_cast<std::size_t>(mesh.one_ring_triangles()[static_cast<std::size_t>(k)])];
      const bool found = (t[0] == v && t[1] == p && t[2] == q) ||
                         (t[1] == v && t[2] == p && t[0] == q) ||
                         (t[2] == v && t[0] == p && t[1] == q);
      EXPECT_TRUE(found) << "vertex " << v << " ring position " << k - begin;
    }
  }
}

TEST(Mesh, OpenMeshNamesTheEdge) {
  auto t = cube_triangles();
  t.pop_back();
  const auto m = message_of(cube_vertices(), t);
  EXPECT_NE(m.find("belongs to 1 triangle only"), std::string::npos) << m;
  EXPECT_NE(m.find("open"), std::string::npos) << m;
}

TEST(Mesh, InconsistentOrientationNamesTheTriangleOrIsFixed) {
  auto t = cube_triangles();
  std::swap(t[5][1], t[5][2]);
  const auto m = message_of(cube_vertices(), t);
  EXPECT_NE(m.find("is oriented against its neighbour"), std::string::npos) << m;
  EXPECT_NE(m.find("reorient=True"), std::string::npos) << m;
  const Mesh fixed(cube_vertices(), t, true);
  EXPECT_TRUE(fixed.was_reoriented());
  EXPECT_NEAR(fixed.volume(fixed.vertices()), 1.0, 1e-14);
}

TEST(Mesh, InwardNormalsAreRefusedOrFlipped) {
  auto t = cube_triangles();
  for (auto& tri : t) {
    std::swap(tri[1], tri[2]);
  }
  const auto m = message_of(cube_vertices(), t);
  EXPECT_NE(m.find("point inwards"), std::string::npos) << m;
  const Mesh fixed(cube_vertices(), t, true);
  EXPECT_NEAR(fixed.volume(fixed.vertices()), 1.0, 1e-14);
}

TEST(Mesh, DegenerateDuplicateAndIsolatedAreRefused) {
  auto v = cube_vertices();
  auto repeated = cube_triangles();
  repeated[0] = {0, 0, 1};
  EXPECT_NE(message_of(v, repeated).find("repeats a vertex"), std::string::npos);
  auto out_of_range = cube_triangles();
  out_of_range[0][2] = 8;
  EXPECT_NE(message_of(v, out_of_range).find("vertex index outside 0 .. 7"), std::string::npos);
  auto isolated = cube_vertices();
  isolated.push_back({5, 5, 5});
  EXPECT_NE(message_of(isolated, cube_triangles()).find("vertex 8 belongs to no triangle"),
            std::string::npos);
  auto duplicate = cube_triangles();
  duplicate.push_back({2, 1, 0});
  EXPECT_NE(message_of(v, duplicate).find("duplicate"), std::string::npos);
  // A flattened cube: every triangle of the top face collapses onto the bottom.
  auto flat = cube_vertices();
  for (auto& p : flat) {
    p[2] = 0.0;
  }
  EXPECT_NE(message_of(flat, cube_triangles()).find("zero area"), std::string::npos);
}

TEST(Mesh, NonManifoldEdgeAndTwoPartsAreRefused) {
  // Two cubes sharing nothing: two parts.
  auto v = cube_vertices();
  auto t = cube_triangles();
  for (int k = 0; k < 8; ++k) {
    auto p = v[static_cast<std::size_t>(k)];
    p[0] += 3.0;
    v.push_back(p);
  }
  for (const auto& tri : cube_triangles()) {
    t.push_back({tri[0] + 8, tri[1] + 8, tri[2] + 8});
  }
  EXPECT_NE(message_of(v, t).find("more than one connected part"), std::string::npos);
  // A fin on an edge of the cube: edge (0, 1) in three triangles.
  auto fin_v = cube_vertices();
  fin_v.push_back({0.5, -1.0, -1.0});
  auto fin_t = cube_triangles();
  fin_t.push_back({0, 1, 8});
  EXPECT_NE(message_of(fin_v, fin_t).find("not a 2-manifold"), std::string::npos);
}

TEST(Mesh, PeriodicTubeClosesThroughThePeriod) {
  // A square tube of side 1 along z with 4 rings over a period of 4: closed via minimum image.
  std::vector<Vertex> v;
  const int rings = 4;
  for (int k = 0; k < rings; ++k) {
    for (const auto& [x, y] :
         std::array<std::array<double, 2>, 4>{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}}) {
      v.push_back({x, y, static_cast<double>(k)});
    }
  }
  std::vector<Triangle> t;
  for (int k = 0; k < rings; ++k) {
    const int lower = 4 * k;
    const int upper = 4 * ((k + 1) % rings);
    for (int s = 0; s < 4; ++s) {
      const int a = lower + s;
      const int b = lower + (s + 1) % 4;
      const int c = upper + (s + 1) % 4;
      const int d = upper + s;
      t.push_back({a, b, c});
      t.push_back({a, c, d});
    }
  }
  const Mesh mesh(v, t, false, {0.0, 0.0, 4.0});
  EXPECT_NEAR(mesh.volume(mesh.vertices()), 4.0, 1e-13); // side^2 x period
  EXPECT_NEAR(mesh.area(mesh.vertices()), 16.0, 1e-13);
  // Without the period the same triangles span the tube back and forth: refused.
  EXPECT_THROW(Mesh(v, t), ParameterError);
}

} // namespace
