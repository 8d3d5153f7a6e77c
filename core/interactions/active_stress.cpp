#include "interactions/active_stress.hpp"

#include "membrane/node_areas.hpp"
#include "utils/errors.hpp"
#include "utils/vector3.hpp"

#include <cmath>
#include <sstream>

namespace cortexflow::interactions {

using thinshell::Vec3;

namespace {

constexpr const char* owner = "ActiveStress";

/// Below this |P d| / |d| the director is taken as normal to the surface (p undefined).
constexpr double degenerate_projection = 1e-8;

void validate(const TensionSpec& spec, const char* name) {
  if (spec.kind == TensionSpec::Kind::constant) {
    require_finite(owner, name, spec.value);
  } else if (spec.kind == TensionSpec::Kind::per_node) {
    for (std::size_t i = 0; i < spec.values.size(); ++i) {
      if (!std::isfinite(spec.values[i])) {
        throw_parameter_error(owner, std::string(name) + "[" + std::to_string(i) + "]",
                              spec.values[i], "finite numbers (negative: extensile)");
      }
    }
  } else if (!spec.profile) {
    throw ParameterError(std::string(owner) + ": " + name + " profile is empty");
  }
}

/// The spec's value at every node of `reference`; per-node values of a fragment's node i are
/// those of node origin[i] of the cell the interaction was added to (empty: the identity).
std::vector<double> resolve(const TensionSpec& spec, const char* name, const NodeArrays& reference,
                            const std::vector<int>& origin = {}) {
  const std::size_t n = reference.size();
  switch (spec.kind) {
  case TensionSpec::Kind::constant:
    return std::vector<double>(n, spec.value);
  case TensionSpec::Kind::per_node:
    if (!origin.empty()) {
      std::vector<double> values(n);
      for (std::size_t i = 0; i < n; ++i) {
        values[i] = spec.values.at(static_cast<std::size_t>(origin[i]));
      }
      return values;
    }
    if (spec.values.size() != n) {
      throw_parameter_error(owner, std::string(name) + " length", spec.values.size(),
                            "one value per node of the cell: " + std::to_string(n));
    }
    return spec.values;
  case TensionSpec::Kind::profile:
    break;
  }
  std::vector<double> values = spec.profile(reference);
  if (values.size() != n) {
    throw_parameter_error(owner, std::string(name) + " profile result length", values.size(),
                          "one value per node: " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) {
      throw_parameter_error(owner,
                            std::string(name) + " profile result [" + std::to_string(i) + "]",
                            values[i], "finite numbers");
    }
  }
  return values;
}

using vector3::dot;

} // namespace

struct ActiveStress::State {
  TensionSpec axial, azimuthal;
  bool anisotropic = false;
  std::optional<Vec3> axis;
  std::vector<Vec3> director;
  thinshell::Stencil stencil = thinshell::Stencil::automatic;
  int order = 2;
  /// Profiles evaluated on the current positions at every force computation (else once, on
  /// the reference shape).
  bool profile_on_current = false;
  thinshell::FitOptions options;
  /// Per prepared cell: its reference shape and the tensions resolved on it.
  /// A fragment's target also has `origin`: for each of its nodes the node of the cell the
  /// interaction was added to whose per-node tension and director it takes.
  struct Target {
    NodeArrays reference;
    std::vector<double> axial, azimuthal;
    std::vector<int> origin;
    bool in_use = true;
  };
  std::vector<Target> targets;

  /// Stores `target` in a slot a destroyed cell's interaction left free, or a new one (cells
  /// remeshed or cut many times would otherwise leave one dead entry per change); its index.
  int add(Target target) {
    for (std::size_t k = 0; k < targets.size(); ++k) {
      if (!targets[k].in_use) {
        targets[k] = std::move(target);
        return static_cast<int>(k);
      }
    }
    targets.push_back(std::move(target));
    return static_cast<int>(targets.size()) - 1;
  }
  void release(int index) {
    targets[static_cast<std::size_t>(index)] = Target{{}, {}, {}, {}, false};
  }

  void resolve_target(Target& target) const {
    target.axial =
        resolve(axial, anisotropic ? "axial" : "tension", target.reference, target.origin);
    target.azimuthal = anisotropic
                           ? resolve(azimuthal, "azimuthal", target.reference, target.origin)
                           : target.axial;
  }
};

ActiveStress::ActiveStress(TensionSpec axial, TensionSpec azimuthal, bool anisotropic,
                           std::optional<Vec3> axis, std::vector<Vec3> director,
                           const std::string& stencil, int fit_order, const std::string& profile_on)
    : state_(std::make_shared<State>()) {
  if (profile_on != "reference" && profile_on != "current") {
    throw_parameter_error(owner, "profile_on", profile_on, "'reference' or 'current'");
  }
  state_->profile_on_current = profile_on == "current";
  validate(axial, anisotropic ? "axial" : "tension");
  if (anisotropic) {
    validate(azimuthal, "azimuthal");
    if (axis && !director.empty()) {
      throw ParameterError("ActiveStress: give either axis= or director=, not both");
    }
    if (!axis && director.empty()) {
      throw ParameterError("ActiveStress: axial/azimuthal tensions need axis= (a vector) or "
                           "director= (one tangent per node)");
    }
    if (axis) {
      const double length = std::sqrt(dot(*axis, *axis));
      if (!(length > 0.0) || !std::isfinite(length)) {
        throw_parameter_error(owner, "axis length", length, "a finite vector of length > 0");
      }
      axis = Vec3{(*axis)[0] / length, (*axis)[1] / length, (*axis)[2] / length};
    }
    for (std::size_t i = 0; i < director.size(); ++i) {
      const double length = std::sqrt(dot(director[i], director[i]));
      if (!(length > 0.0) || !std::isfinite(length)) {
        throw_parameter_error(owner, "director[" + std::to_string(i) + "] length", length,
                              "finite vectors of length > 0");
      }
    }
  } else if (axis || !director.empty()) {
    throw ParameterError("ActiveStress: axis= and director= belong to anisotropic tension "
                         "(axial=, azimuthal=); an isotropic tension= has no direction");
  }
  state_->stencil = thinshell::parse_stencil(owner, stencil);
  if (fit_order != 2 && fit_order != 4) {
    throw_parameter_error(owner, "fit_order", fit_order,
                          "2 (quadric on the one-ring) or 4 (quartic on the two-ring)");
  }
  if (fit_order == 4 && state_->stencil == thinshell::Stencil::one_ring) {
    throw ParameterError("ActiveStress: fit_order = 4 needs the two-ring; allowed: "
                         "stencil='auto' or 'two_ring'");
  }
  state_->order = fit_order;
  state_->axial = std::move(axial);
  state_->azimuthal = anisotropic ? std::move(azimuthal) : state_->axial;
  state_->anisotropic = anisotropic;
  state_->axis = axis;
  state_->director = std::move(director);
}

ActiveStress::ActiveStress(std::shared_ptr<State> state, int target)
    : state_(std::move(state)), target_(target) {}

ActiveStress::~ActiveStress() {
  if (target_ >= 0) {
    state_->release(target_);
  }
}

std::unique_ptr<Interaction> ActiveStress::clone() const {
  // Unprepared, but sharing the parameters: set_tension on the prototype reaches every cell.
  return std::unique_ptr<Interaction>(new ActiveStress(state_, -1));
}

bool ActiveStress::anisotropic() const {
  return state_->anisotropic;
}

void ActiveStress::prepare(const membrane::Mesh& mesh, const NodeArrays& reference) {
  if (!state_->director.empty() && state_->director.size() != reference.size()) {
    throw_parameter_error(owner, "director length", state_->director.size(),
                          "one vector per node of the cell: " + std::to_string(reference.size()));
  }
  stencils_ = thinshell::FitStencils(mesh, state_->stencil, state_->order, owner);
  State::Target target{reference, {}, {}, {}};
  state_->resolve_target(target);
  if (target_ >= 0) {
    state_->release(target_); // prepared again: its old entry goes
  }
  target_ = state_->add(std::move(target));
}

std::unique_ptr<Interaction> ActiveStress::for_fragment(const membrane::Mesh& mesh,
                                                        const NodeArrays& reference,
                                                        const NodeArrays& /*positions*/,
                                                        const FragmentOrigin& origin) const {
  if (target_ < 0) {
    throw ParameterError("ActiveStress: a fragment needs a prepared interaction");
  }
  const auto& parent = state_->targets[static_cast<std::size_t>(target_)];
  State::Target target{reference, {}, {}, std::vector<int>(reference.size())};
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const int p = origin.parent_node[i];
    target.origin[i] = parent.origin.empty() ? p : parent.origin[static_cast<std::size_t>(p)];
  }
  // The same parameters (set_tension reaches the fragments too); profiles are evaluated on
  // the fragment's reference, which is the parent's where the material came from.
  auto copy = std::unique_ptr<ActiveStress>(new ActiveStress(state_, -1));
  copy->stencils_ = thinshell::FitStencils(mesh, state_->stencil, state_->order, owner);
  state_->resolve_target(target);
  copy->target_ = state_->add(std::move(target));
  return copy;
}

void ActiveStress::rebase(const membrane::Mesh& /*mesh*/, const NodeArrays& reference) {
  if (target_ < 0) {
    throw ParameterError("ActiveStress: add it to a cell (cell.add) before rebasing it");
  }
  auto& target = state_->targets[static_cast<std::size_t>(target_)];
  State::Target trial{reference, {}, {}, target.origin};
  state_->resolve_target(trial);
  target = std::move(trial);
}

void ActiveStress::set_tension(TensionSpec axial, TensionSpec azimuthal) {
  validate(axial, state_->anisotropic ? "axial" : "tension");
  if (state_->anisotropic) {
    validate(azimuthal, "azimuthal");
  }
  // Resolve on every cell first, so that a bad value leaves the old tensions in place.
  State trial;
  trial.anisotropic = state_->anisotropic;
  trial.axial = std::move(axial);
  trial.azimuthal = state_->anisotropic ? std::move(azimuthal) : trial.axial;
  std::vector<State::Target> resolved = state_->targets;
  for (auto& target : resolved) {
    if (target.in_use) {
      trial.resolve_target(target);
    }
  }
  state_->axial = std::move(trial.axial);
  state_->azimuthal = std::move(trial.azimuthal);
  state_->targets = std::move(resolved);
}

double ActiveStress::add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                                NodeArrays& forces) const {
  if (target_ < 0) {
    throw ParameterError("ActiveStress: add it to a cell (cell.add) before computing forces");
  }
  const auto& target = state_->targets[static_cast<std::size_t>(target_)];
  thinshell::fit_geometry(mesh, positions, stencils_, state_->options, geometry_);
  const auto& g = geometry_;
  const std::size_t n = g.size();
  // Profiles on the current shape are evaluated here, every force computation.
  const bool current = state_->profile_on_current;
  const bool axial_now = current && state_->axial.kind == TensionSpec::Kind::profile;
  const bool azimuthal_now = current && state_->azimuthal.kind == TensionSpec::Kind::profile;
  if (axial_now) {
    scratch_axial_ = resolve(state_->axial, state_->anisotropic ? "axial" : "tension", positions);
  }
  if (azimuthal_now && state_->anisotropic) {
    scratch_azimuthal_ = resolve(state_->azimuthal, "azimuthal", positions);
  }
  const auto& zeta1 = axial_now ? scratch_axial_ : target.axial;
  const auto& zeta2 = !state_->anisotropic ? zeta1
                      : azimuthal_now      ? scratch_azimuthal_
                                           : target.azimuthal;
  double energy = 0.0;
  if (!state_->anisotropic) {
    for (std::size_t i = 0; i < n; ++i) {
      // f = grad_s zeta - 2 H zeta n (physics-reference.md 1.2, isotropic case).
      const auto [dxi, deta] = g.gradient(i, zeta1);
      const double normal_part = -2.0 * g.mean_curvature[i] * zeta1[i];
      const double area = g.area[i];
      for (std::size_t k = 0; k < 3; ++k) {
        const double f =
            dxi * g.tangent1[i][k] + deta * g.tangent2[i][k] + normal_part * g.normal[i][k];
        (k == 0 ? forces.x : k == 1 ? forces.y : forces.z)[i] += f * area;
      }
      energy += zeta1[i] * area;
    }
    return energy;
  }
  // Anisotropic part M = (zeta_1 - zeta_2) Q with Q = p (x) p (or P / 2 where p is undefined),
  // six Cartesian components per node, fitted like any nodal field.
  auto& difference = scratch_difference_;
  difference.resize(n);
  scratch_tensor_.resize(n);
  auto& q = scratch_q_;
  q.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& normal = g.normal[i];
    const Vec3 d = state_->axis ? *state_->axis
                   : target.origin.empty()
                       ? state_->director[i]
                       : state_->director[static_cast<std::size_t>(target.origin[i])];
    const double along = dot(d, normal);
    Vec3 p = {d[0] - along * normal[0], d[1] - along * normal[1], d[2] - along * normal[2]};
    const double length = std::sqrt(dot(p, p));
    thinshell::SymmetricTensor& qi = q[i];
    if (length > degenerate_projection * std::sqrt(dot(d, d))) {
      p = {p[0] / length, p[1] / length, p[2] / length};
      qi = {p[0] * p[0], p[1] * p[1], p[2] * p[2], p[0] * p[1], p[0] * p[2], p[1] * p[2]};
    } else {
      qi = {0.5 * (1.0 - normal[0] * normal[0]), 0.5 * (1.0 - normal[1] * normal[1]),
            0.5 * (1.0 - normal[2] * normal[2]), -0.5 * normal[0] * normal[1],
            -0.5 * normal[0] * normal[2],        -0.5 * normal[1] * normal[2]};
    }
    difference[i] = zeta1[i] - zeta2[i];
    thinshell::SymmetricTensor m{};
    for (std::size_t c = 0; c < 6; ++c) {
      m[c] = difference[i] * qi[c];
    }
    scratch_tensor_.set(i, m);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& t1 = g.tangent1[i];
    const Vec3& t2 = g.tangent2[i];
    const Vec3& normal = g.normal[i];
    const Vec3 divergence = thinshell::tangential_divergence(g, i, scratch_tensor_);
    const auto [dxi, deta] = g.gradient(i, zeta2);
    // Normal part -(zeta_2 (c11 + c22) + (zeta_1 - zeta_2) Q:c).
    const double normal_part = -(zeta2[i] * (g.c11[i] + g.c22[i]) +
                                 difference[i] * thinshell::contract_with_curvature(g, i, q[i]));
    const double area = g.area[i];
    for (std::size_t k = 0; k < 3; ++k) {
      const double f = dxi * t1[k] + deta * t2[k] + divergence[k] + normal_part * normal[k];
      (k == 0 ? forces.x : k == 1 ? forces.y : forces.z)[i] += f * area;
    }
    energy += 0.5 * (zeta1[i] + zeta2[i]) * area;
  }
  return energy;
}

double ActiveStress::energy(const membrane::Mesh& mesh, const NodeArrays& positions) const {
  if (target_ < 0) {
    return 0.0;
  }
  const auto& target = state_->targets[static_cast<std::size_t>(target_)];
  std::vector<double> area;
  membrane::mixed_voronoi_areas(mesh, positions, area);
  double total = 0.0;
  for (std::size_t i = 0; i < area.size(); ++i) {
    total += 0.5 * (target.axial[i] + target.azimuthal[i]) * area[i];
  }
  return total;
}

std::string ActiveStress::describe() const {
  std::ostringstream out;
  auto spec = [](const TensionSpec& s) {
    if (s.kind == TensionSpec::Kind::constant) {
      return format_value(s.value);
    }
    return s.description.empty()
               ? std::string(s.kind == TensionSpec::Kind::per_node ? "per-node" : "profile")
               : s.description;
  };
  if (state_->anisotropic) {
    out << "ActiveStress(axial=" << spec(state_->axial)
        << ", azimuthal=" << spec(state_->azimuthal);
    if (state_->axis) {
      out << ", axis=(" << (*state_->axis)[0] << ", " << (*state_->axis)[1] << ", "
          << (*state_->axis)[2] << ")";
    } else {
      out << ", director=per-node";
    }
    out << ")";
  } else {
    out << "ActiveStress(tension=" << spec(state_->axial) << ")";
  }
  return out.str();
}

} // namespace cortexflow::interactions
