#include "interactions/thinshell_elasticity.hpp"

#include "interactions/strain_energy.hpp"
#include "thinshell/parabolic_fit.hpp"
#include "thinshell/surface_divergence.hpp"
#include "utils/errors.hpp"

#include <cmath>
#include <sstream>

namespace cortexflow::interactions {

namespace {

using thinshell::Vec3;

template <class Law> class ThinShellElasticity : public Interaction {
public:
  ThinShellElasticity(Law law, std::string name, std::string description)
      : law_(law), name_(std::move(name)), description_(std::move(description)) {}
  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] std::unique_ptr<Interaction> clone() const override {
    return std::make_unique<ThinShellElasticity>(law_, name_, description_);
  }
  [[nodiscard]] std::string describe() const override { return description_; }

  void prepare(const membrane::Mesh& mesh, const NodeArrays& reference) override {
    stencils_ = thinshell::FitStencils(mesh, thinshell::Stencil::automatic, 2, description_);
    thinshell::fit_geometry(mesh, reference, stencils_, thinshell::FitOptions{}, reference_);
  }

  double add_forces(const membrane::Mesh& mesh, const NodeArrays& positions,
                    NodeArrays& forces) const override {
    return evaluate(mesh, positions, &forces);
  }
  [[nodiscard]] double energy(const membrane::Mesh& mesh,
                              const NodeArrays& positions) const override {
    return evaluate(mesh, positions, nullptr);
  }

private:
  double evaluate(const membrane::Mesh& mesh, const NodeArrays& x, NodeArrays* forces) const {
    const auto& period = mesh.period();
    const auto& r = reference_;
    const std::size_t n = r.size();
    if (forces != nullptr) {
      thinshell::fit_geometry(mesh, x, stencils_, thinshell::FitOptions{}, current_);
      tension_.resize(n);
    }
    double energy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      // A = [dx/dX, dx/dY]: the current positions fitted over the reference stencil.
      Vec3 a1{};
      Vec3 a2{};
      for (int k = r.offsets[i]; k < r.offsets[i + 1]; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const auto j = static_cast<std::size_t>(r.nodes[kk]);
        const Vec3 d = {membrane::minimum_image(x.x[j] - x.x[i], period[0]),
                        membrane::minimum_image(x.y[j] - x.y[i], period[1]),
                        membrane::minimum_image(x.z[j] - x.z[i], period[2])};
        for (std::size_t m = 0; m < 3; ++m) {
          a1[m] += r.weight_d[kk] * d[m];
          a2[m] += r.weight_e[kk] * d[m];
        }
      }
      const double c11 = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2];
      const double c22 = a2[0] * a2[0] + a2[1] * a2[1] + a2[2] * a2[2];
      const double c12 = a1[0] * a2[0] + a1[1] * a2[1] + a1[2] * a2[2];
      const double det = c11 * c22 - c12 * c12;
      const double i1 = c11 + c22 - 2.0;
      const double i2 = det - 1.0;
      const StrainEnergyValue w = law_(i1, i2);
      energy += r.area[i] * w.w;
      if (forces == nullptr) {
        continue;
      }
      const double j = std::sqrt(det);
      // tau = (2/J) W_1 A A^T + 2 J W_2 P, P the current tangential projector.
      const Vec3& normal = current_.normal[i];
      const double s = 2.0 * w.w1 / j;
      const double p = 2.0 * j * w.w2;
      auto entry = [&](std::size_t u, std::size_t v) {
        const double projector = (u == v ? 1.0 : 0.0) - normal[u] * normal[v];
        return s * (a1[u] * a1[v] + a2[u] * a2[v]) + p * projector;
      };
      tension_.set(i,
                   {entry(0, 0), entry(1, 1), entry(2, 2), entry(0, 1), entry(0, 2), entry(1, 2)});
    }
    if (forces == nullptr) {
      return energy;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 tangential = thinshell::tangential_divergence(current_, i, tension_);
      thinshell::SymmetricTensor t{};
      for (std::size_t c = 0; c < 6; ++c) {
        t[c] = tension_.components[c][i];
      }
      const double normal_part = -thinshell::contract_with_curvature(current_, i, t);
      const double area = current_.area[i];
      const Vec3& normal = current_.normal[i];
      forces->x[i] += (tangential[0] + normal_part * normal[0]) * area;
      forces->y[i] += (tangential[1] + normal_part * normal[1]) * area;
      forces->z[i] += (tangential[2] + normal_part * normal[2]) * area;
    }
    return energy;
  }

  Law law_;
  std::string name_;
  std::string description_;
  thinshell::FitStencils stencils_;
  thinshell::SurfaceGeometry reference_;
  mutable thinshell::SurfaceGeometry current_;
  mutable thinshell::TensorField tension_;
};

} // namespace

std::unique_ptr<Interaction> make_thinshell_skalak(double shear_modulus, double area_dilation) {
  require_positive("Skalak", "shear_modulus", shear_modulus);
  require_finite("Skalak", "area_dilation", area_dilation);
  if (area_dilation < 0.0) {
    throw_parameter_error("Skalak", "area_dilation", area_dilation, "a finite number >= 0");
  }
  std::ostringstream out;
  out << "Skalak(shear_modulus=" << shear_modulus << ", area_dilation=" << area_dilation
      << ", method='thinshell')";
  return std::make_unique<ThinShellElasticity<SkalakLaw>>(SkalakLaw{shear_modulus, area_dilation},
                                                          "skalak", out.str());
}

std::unique_ptr<Interaction> make_thinshell_neo_hookean(double shear_modulus) {
  require_positive("NeoHookean", "shear_modulus", shear_modulus);
  std::ostringstream out;
  out << "NeoHookean(shear_modulus=" << shear_modulus << ", method='thinshell')";
  return std::make_unique<ThinShellElasticity<NeoHookeanLaw>>(NeoHookeanLaw{shear_modulus},
                                                              "neo_hookean", out.str());
}

} // namespace cortexflow::interactions
