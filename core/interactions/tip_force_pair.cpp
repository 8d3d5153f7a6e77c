#include "interactions/tip_force_pair.hpp"

#include "utils/errors.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace cortexflow::interactions {

namespace {

constexpr const char* owner = "TipForcePair";

void check_nodes(const std::vector<int>& nodes, const char* name) {
  if (nodes.empty()) {
    throw ParameterError(std::string(owner) + ": " + name +
                         " is empty; allowed: at least one node index");
  }
  std::vector<int> sorted = nodes;
  std::sort(sorted.begin(), sorted.end());
  if (sorted.front() < 0) {
    throw_parameter_error(owner, std::string(name) + " index", sorted.front(), "indices >= 0");
  }
  const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
  if (repeated != sorted.end()) {
    throw_parameter_error(owner, std::string(name) + " index", *repeated, "each node once");
  }
}

std::array<double, 3> mean_position(const std::vector<int>& nodes, const NodeArrays& p) {
  std::array<double, 3> c{};
  for (int node : nodes) {
    const auto i = static_cast<std::size_t>(node);
    c[0] += p.x[i];
    c[1] += p.y[i];
    c[2] += p.z[i];
  }
  for (double& v : c) {
    v /= static_cast<double>(nodes.size());
  }
  return c;
}

} // namespace

TipForcePair::TipForcePair(std::vector<int> tip_nodes, std::vector<int> base_nodes, double force)
    : tip_(std::move(tip_nodes)), base_(std::move(base_nodes)), force_(force) {
  require_finite(owner, "force", force_);
  check_nodes(tip_, "tip_nodes");
  check_nodes(base_, "base_nodes");
  for (int node : tip_) {
    if (std::find(base_.begin(), base_.end(), node) != base_.end()) {
      throw_parameter_error(owner, "node in tip_nodes and base_nodes", node,
                            "two separate node sets");
    }
  }
}

void TipForcePair::prepare(const membrane::Mesh& mesh, const NodeArrays& /*reference*/) {
  for (const auto* set : {&tip_, &base_}) {
    for (int node : *set) {
      if (node >= mesh.vertex_count()) {
        throw_parameter_error(owner, "node index", node,
                              "0 <= index < " + std::to_string(mesh.vertex_count()) +
                                  " (the cell's node count)");
      }
    }
  }
}

void TipForcePair::mark_pinned_nodes(std::vector<char>& pinned) const {
  for (const auto* set : {&tip_, &base_}) {
    for (int node : *set) {
      pinned.at(static_cast<std::size_t>(node)) = 1;
    }
  }
}

double TipForcePair::add_forces(const membrane::Mesh& /*mesh*/, const NodeArrays& positions,
                                NodeArrays& forces) const {
  const auto tip = mean_position(tip_, positions);
  const auto base = mean_position(base_, positions);
  const std::array<double, 3> d = {tip[0] - base[0], tip[1] - base[1], tip[2] - base[2]};
  const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(length > 0.0)) {
    return 0.0; // tip and base coincide: the direction is undefined, no force
  }
  const double per_tip = force_ / (length * static_cast<double>(tip_.size()));
  const double per_base = force_ / (length * static_cast<double>(base_.size()));
  for (int node : tip_) {
    const auto i = static_cast<std::size_t>(node);
    forces.x[i] += per_tip * d[0];
    forces.y[i] += per_tip * d[1];
    forces.z[i] += per_tip * d[2];
  }
  for (int node : base_) {
    const auto i = static_cast<std::size_t>(node);
    forces.x[i] -= per_base * d[0];
    forces.y[i] -= per_base * d[1];
    forces.z[i] -= per_base * d[2];
  }
  return -force_ * length;
}

double TipForcePair::energy(const membrane::Mesh& /*mesh*/, const NodeArrays& positions) const {
  const auto tip = mean_position(tip_, positions);
  const auto base = mean_position(base_, positions);
  return -force_ * std::hypot(tip[0] - base[0], tip[1] - base[1], tip[2] - base[2]);
}

std::string TipForcePair::describe() const {
  std::ostringstream out;
  out << "TipForcePair(tip_nodes=" << tip_.size() << ", base_nodes=" << base_.size()
      << ", force=" << format_value(force_) << ")";
  return out.str();
}

std::unique_ptr<Interaction> TipForcePair::for_fragment(const membrane::Mesh& /*mesh*/,
                                                        const NodeArrays& /*reference*/,
                                                        const NodeArrays& /*positions*/,
                                                        const FragmentOrigin& origin) const {
  // 1: tip, 2: base, per parent node.
  std::vector<char> role(static_cast<std::size_t>(origin.parent_mesh.vertex_count()), 0);
  for (int node : tip_) {
    role[static_cast<std::size_t>(node)] = 1;
  }
  for (int node : base_) {
    role[static_cast<std::size_t>(node)] = 2;
  }
  std::vector<int> tip, base;
  for (std::size_t j = 0; j < origin.parent_node.size(); ++j) {
    if (origin.new_node[j] != 0) {
      continue;
    }
    const char r = role[static_cast<std::size_t>(origin.parent_node[j])];
    if (r == 1) {
      tip.push_back(static_cast<int>(j));
    } else if (r == 2) {
      base.push_back(static_cast<int>(j));
    }
  }
  if (tip.empty() || base.empty()) {
    return nullptr;
  }
  return std::make_unique<TipForcePair>(std::move(tip), std::move(base), force_);
}

} // namespace cortexflow::interactions
