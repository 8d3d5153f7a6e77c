#include "interactions/tether.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cortexflow::interactions {

namespace {
constexpr const char* owner = "Tether";
} // namespace

Tether::Tether(std::vector<int> nodes, double stiffness, std::vector<membrane::Vertex> anchors)
    : nodes_(std::move(nodes)), stiffness_(stiffness), anchors_(std::move(anchors)) {
  require_positive(owner, "stiffness", stiffness_);
  if (nodes_.empty()) {
    throw ParameterError("Tether: nodes is empty; allowed: at least one node index");
  }
  std::vector<int> sorted = nodes_;
  std::sort(sorted.begin(), sorted.end());
  if (sorted.front() < 0) {
    throw_parameter_error(owner, "node index", sorted.front(), "indices >= 0");
  }
  const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
  if (repeated != sorted.end()) {
    throw_parameter_error(owner, "node index", *repeated, "each node once");
  }
  if (!anchors_.empty() && anchors_.size() != nodes_.size()) {
    throw_parameter_error(owner, "anchors count", anchors_.size(),
                          "one point per node: " + std::to_string(nodes_.size()) +
                              " (or none: the nodes' positions when added)");
  }
  for (std::size_t i = 0; i < anchors_.size(); ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      require_finite(owner, "anchors[" + std::to_string(i) + "][" + std::to_string(a) + "]",
                     anchors_[i][a]);
    }
  }
}

void Tether::attach(const NodeArrays& positions) {
  for (int node : nodes_) {
    if (static_cast<std::size_t>(node) >= positions.size()) {
      throw_parameter_error(owner, "node index", node,
                            "0 <= index < " + std::to_string(positions.size()) +
                                " (the cell's node count)");
    }
  }
  if (anchors_.empty()) {
    for (int node : nodes_) {
      anchors_.push_back(positions.at(static_cast<std::size_t>(node)));
    }
  }
}

void Tether::prepare(const membrane::Mesh& mesh, const NodeArrays& /*reference*/) {
  for (int node : nodes_) {
    if (node >= mesh.vertex_count()) {
      throw_parameter_error(owner, "node index", node,
                            "0 <= index < " + std::to_string(mesh.vertex_count()) +
                                " (the cell's node count)");
    }
  }
  if (anchors_.empty()) {
    throw ParameterError("Tether: no anchors; add the tether to a cell (cell.add), which sets "
                         "them at the nodes' positions, or give anchors=");
  }
}

double Tether::add_forces(const membrane::Mesh& /*mesh*/, const NodeArrays& positions,
                          NodeArrays& forces) const {
  double energy = 0.0;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const auto i = static_cast<std::size_t>(nodes_[k]);
    const double dx = positions.x[i] - anchors_[k][0];
    const double dy = positions.y[i] - anchors_[k][1];
    const double dz = positions.z[i] - anchors_[k][2];
    forces.x[i] -= stiffness_ * dx;
    forces.y[i] -= stiffness_ * dy;
    forces.z[i] -= stiffness_ * dz;
    energy += 0.5 * stiffness_ * (dx * dx + dy * dy + dz * dz);
  }
  return energy;
}

double Tether::energy(const membrane::Mesh& mesh, const NodeArrays& positions) const {
  NodeArrays scratch(positions.size());
  return add_forces(mesh, positions, scratch);
}

void Tether::mark_pinned_nodes(std::vector<char>& pinned) const {
  for (int node : nodes_) {
    pinned.at(static_cast<std::size_t>(node)) = 1;
  }
}

std::string Tether::describe() const {
  std::ostringstream out;
  out << "Tether(nodes=" << nodes_.size() << ", stiffness=" << format_value(stiffness_) << ")";
  return out.str();
}

std::unique_ptr<Interaction> Tether::for_fragment(const membrane::Mesh& /*mesh*/,
                                                  const NodeArrays& /*reference*/,
                                                  const NodeArrays& /*positions*/,
                                                  const FragmentOrigin& origin) const {
  std::vector<int> where(static_cast<std::size_t>(origin.parent_mesh.vertex_count()), -1);
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    where[static_cast<std::size_t>(nodes_[k])] = static_cast<int>(k);
  }
  std::vector<int> nodes;
  std::vector<membrane::Vertex> anchors;
  for (std::size_t j = 0; j < origin.parent_node.size(); ++j) {
    if (origin.new_node[j] != 0) {
      continue;
    }
    const int k = where[static_cast<std::size_t>(origin.parent_node[j])];
    if (k >= 0) {
      nodes.push_back(static_cast<int>(j));
      anchors.push_back(anchors_[static_cast<std::size_t>(k)]);
    }
  }
  if (nodes.empty()) {
    return nullptr;
  }
  return std::make_unique<Tether>(std::move(nodes), stiffness_, std::move(anchors));
}

} // namespace cortexflow::interactions
