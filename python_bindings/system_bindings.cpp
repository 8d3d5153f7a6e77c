// Bindings of core/system: the System and its pipeline (wrapped by cortexflow.System).

#include "bindings.hpp"

#include "interactions/interaction.hpp"
#include "membrane/cell.hpp"

#include "system/system.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;

namespace cortexflow::bindings {

void bind_system(py::module_& module) {
  py::class_<system::System>(module, "System")
      .def(py::init([](std::array<double, 3> box_l, double time_step, std::array<bool, 3> periodic,
                       std::uint64_t seed) {
             system::SystemParameters parameters;
             parameters.box_l = box_l;
             parameters.time_step = time_step;
             parameters.periodic = periodic;
             parameters.seed = seed;
             return std::make_unique<system::System>(parameters);
           }),
           py::kw_only(), py::arg("box_l"), py::arg("time_step"), py::arg("periodic"),
           py::arg("seed"))
      .def("set_lb", &system::System::set_lb, py::arg("fluid").none(true))
      .def_property_readonly("lb", &system::System::lb)
      .def("integrate", &system::System::integrate, py::arg("steps"),
           py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("step", &system::System::step)
      .def_property_readonly("time", &system::System::time)
      .def_property_readonly("time_step", &system::System::time_step)
      .def_property_readonly("seed", &system::System::seed)
      .def_property_readonly("box_l",
                             [](const system::System& s) {
                               const auto& l = s.box().lengths();
                               return std::array<double, 3>{l[0], l[1], l[2]};
                             })
      .def_property_readonly("periodic", [](const system::System& s) { return s.box().periodic(); })
      .def("effect_names", &system::System::effect_names)
      .def("timings", &system::System::timings)
      .def("call_counts", &system::System::call_counts)
      .def("reset_timings", &system::System::reset_timings)
      .def(
          "_add_cell",
          [](system::System& s, const std::shared_ptr<membrane::Mesh>& mesh,
             const py::array& positions, const py::array& reference) {
            return s.add_cell(mesh, node_arrays_from_numpy(positions, "cells.add", "positions"),
                              node_arrays_from_numpy(reference, "cells.add", "reference"));
          },
          py::arg("mesh"), py::arg("positions"), py::arg("reference"))
      .def_property_readonly("cells", &system::System::cells)
      .def("compute_forces", &system::System::compute_forces,
           "Evaluates the forces of every cell at its current positions, moving nothing.");
}

} // namespace cortexflow::bindings
