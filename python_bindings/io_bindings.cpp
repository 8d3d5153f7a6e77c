// Python bindings of core/io: the HDF5 file wrapper, the H5MD writer and the VTK XML writers.
// IoError becomes OSError (module.cpp).

#include "bindings.hpp"

#include "io/h5md_writer.hpp"
#include "io/hdf5_file.hpp"
#include "io/vtk_writer.hpp"
#include "system/system.hpp"
#include "utils/errors.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;

namespace cortexflow::bindings {

namespace {

std::vector<std::uint64_t> shape_of(const py::array& a) {
  std::vector<std::uint64_t> shape;
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    shape.push_back(static_cast<std::uint64_t>(a.shape(k)));
  }
  return shape;
}

bool is_integer(const py::array& a) {
  return a.dtype().kind() == 'i' || a.dtype().kind() == 'u' || a.dtype().kind() == 'b';
}

/// Calls function(a) with `values` as a C-contiguous int64 array (integer or boolean dtypes)
/// or float64 array (everything else): the two types HDF5 datasets of core/io hold.
template <class Function> void with_typed_array(const py::array& values, Function&& function) {
  if (is_integer(values)) {
    function(py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(values));
  } else {
    function(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values));
  }
}

template <class T> py::array_t<T> to_array(const io::Array<T>& data) {
  std::vector<py::ssize_t> shape(data.shape.begin(), data.shape.end());
  py::array_t<T> out(shape);
  std::copy(data.values.begin(), data.values.end(), out.mutable_data());
  return out;
}

std::vector<io::VtkArray> vtk_arrays(const py::dict& arrays, py::ssize_t count, const char* what) {
  std::vector<io::VtkArray> result;
  for (const auto& [key, value] : arrays) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
    if (!a || a.ndim() < 1 || a.ndim() > 2 || a.shape(0) != count) {
      throw ParameterError(std::string("VTK ") + what + " array " +
                           py::str(key).cast<std::string>() +
                           ": allowed: a NumPy array of shape (" + std::to_string(count) +
                           ",) or (" + std::to_string(count) + ", k)");
    }
    io::VtkArray v;
    v.name = py::str(key).cast<std::string>();
    v.components = a.ndim() == 1 ? 1 : static_cast<int>(a.shape(1));
    v.values.assign(a.data(), a.data() + a.size());
    result.push_back(std::move(v));
  }
  return result;
}

} // namespace

void bind_io(py::module_& module) {
  py::enum_<io::Hdf5File::Mode>(module, "Hdf5Mode")
      .value("create", io::Hdf5File::Mode::create)
      .value("read", io::Hdf5File::Mode::read)
      .value("append", io::Hdf5File::Mode::append);
  py::class_<io::Hdf5File>(module, "Hdf5File")
      .def(py::init<std::string, io::Hdf5File::Mode>(), py::arg("path"), py::arg("mode"))
      .def_property_readonly("path", &io::Hdf5File::path)
      .def("exists", &io::Hdf5File::exists)
      .def("members", &io::Hdf5File::members)
      .def("require_group", &io::Hdf5File::require_group)
      .def(
          "write",
          [](io::Hdf5File& f, const std::string& dataset, const py::array& values) {
            with_typed_array(values,
                             [&](const auto& a) { f.write(dataset, shape_of(a), a.data()); });
          },
          py::arg("dataset"), py::arg("values"))
      .def(
          "append",
          [](io::Hdf5File& f, const std::string& dataset, const py::array& values) {
            with_typed_array(values,
                             [&](const auto& a) { f.append(dataset, shape_of(a), a.data()); });
          },
          py::arg("dataset"), py::arg("values"))
      .def("read_double",
           [](const io::Hdf5File& f, const std::string& d) { return to_array(f.read_double(d)); })
      .def("read_int",
           [](const io::Hdf5File& f, const std::string& d) { return to_array(f.read_int(d)); })
      .def("set_attribute",
           py::overload_cast<const std::string&, const std::string&, const std::string&>(
               &io::Hdf5File::set_attribute))
      .def("set_attribute",
           py::overload_cast<const std::string&, const std::string&,
                             const std::vector<std::int64_t>&>(&io::Hdf5File::set_attribute))
      .def("set_attribute", py::overload_cast<const std::string&, const std::string&, double>(
                                &io::Hdf5File::set_attribute))
      .def("has_attribute", &io::Hdf5File::has_attribute)
      .def("string_attribute", &io::Hdf5File::string_attribute)
      .def("int_attribute", &io::Hdf5File::int_attribute)
      .def("flush", &io::Hdf5File::flush)
      .def("close", &io::Hdf5File::close)
      .def_property_readonly("is_open", &io::Hdf5File::is_open);

  py::class_<io::H5mdWriter>(module, "H5mdWriter")
      .def(py::init([](const std::string& path, const std::string& author, const std::string& scene,
                       const std::string& units, const std::array<double, 3>& box,
                       const std::array<bool, 3>& periodic, const std::string& group) {
             io::H5mdMetadata metadata;
             metadata.author = author;
             metadata.scene = scene;
             metadata.units = units;
             return std::make_unique<io::H5mdWriter>(path, metadata, box, periodic, group);
           }),
           py::kw_only(), py::arg("path"), py::arg("author"), py::arg("scene"), py::arg("units"),
           py::arg("box"), py::arg("periodic"), py::arg("group"))
      .def(py::init([](const std::string& path, const std::string& scene, std::int64_t after_step,
                       const std::string& group) {
             io::H5mdMetadata metadata;
             metadata.scene = scene;
             return std::make_unique<io::H5mdWriter>(path, metadata, after_step, group);
           }),
           py::kw_only(), py::arg("path"), py::arg("scene"), py::arg("after_step"),
           py::arg("group"))
      .def("write_cells",
           [](io::H5mdWriter& w, const system::System& s) {
             w.write_cells(s.cells(), s.step(), s.time());
           })
      .def(
          "write_observable",
          [](io::H5mdWriter& w, const std::string& name, std::int64_t step, double time,
             const py::array& values) {
            const auto a =
                py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(values);
            w.write_observable(name, step, time, std::vector<double>(a.data(), a.data() + a.size()),
                               shape_of(a));
          },
          py::arg("name"), py::arg("step"), py::arg("time"), py::arg("values"))
      .def_property_readonly("frames", &io::H5mdWriter::frames)
      .def_property_readonly("path", &io::H5mdWriter::path)
      .def("flush", &io::H5mdWriter::flush)
      .def("close", &io::H5mdWriter::close);

  module.def(
      "write_vtk_polydata",
      [](const std::string& path, const py::array& points, const py::array& triangles,
         const py::dict& point_data, const py::dict& cell_data) {
        const auto p =
            py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
        const auto t =
            py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(triangles);
        if (!p || p.ndim() != 2 || p.shape(1) != 3 || !t || t.ndim() != 2 || t.shape(1) != 3) {
          throw ParameterError(
              "write_vtk_polydata: points and triangles must be arrays of shape (n, 3)");
        }
        io::write_vtk_polydata(path, std::vector<double>(p.data(), p.data() + p.size()),
                               std::vector<std::int64_t>(t.data(), t.data() + t.size()),
                               vtk_arrays(point_data, p.shape(0), "point"),
                               vtk_arrays(cell_data, t.shape(0), "cell"));
      },
      py::arg("path"), py::arg("points"), py::arg("triangles"), py::arg("point_data"),
      py::arg("cell_data"));
  module.def(
      "write_vtk_image",
      [](const std::string& path, const std::array<int, 3>& shape,
         const std::array<double, 3>& origin, const std::array<double, 3>& spacing,
         const py::dict& point_data) {
        io::write_vtk_image(path, shape, origin, spacing,
                            vtk_arrays(point_data,
                                       static_cast<py::ssize_t>(shape[0]) * shape[1] * shape[2],
                                       "point"));
      },
      py::arg("path"), py::arg("shape"), py::arg("origin"), py::arg("spacing"),
      py::arg("point_data"));
  module.def("write_pvd", &io::write_pvd, py::arg("path"), py::arg("times"), py::arg("files"));
}

} // namespace cortexflow::bindings
