#include "system/build_info.hpp"

#include "parallel/communicator.hpp"

#include <Eigen/Core>
#include <Random123/philox.h>
#include <boost/version.hpp>
#include <fftw3.h>
#include <hdf5.h>
#include <omp.h>

#include <algorithm>
#include <sstream>

namespace cortexflow::system {

std::map<std::string, std::string> build_info() {
  std::map<std::string, std::string> info;
  info["version"] = CORTEXFLOW_VERSION;
  info["compiler"] = __VERSION__;
  std::ostringstream eigen;
  eigen << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION;
  info["eigen"] = eigen.str();
  std::ostringstream boost;
  boost << BOOST_VERSION / 100000 << "." << BOOST_VERSION / 100 % 1000 << "."
        << BOOST_VERSION % 100;
  info["boost"] = boost.str();
  info["fftw"] = fftw_version;
  unsigned major = 0;
  unsigned minor = 0;
  unsigned release = 0;
  H5get_libversion(&major, &minor, &release);
  std::ostringstream hdf5;
#ifdef H5_HAVE_PARALLEL
  hdf5 << major << "." << minor << "." << release << " (parallel)";
#else
  hdf5 << major << "." << minor << "." << release << " (serial)";
#endif
  info["hdf5"] = hdf5.str();
  // MPI_Get_library_version counts the terminating NUL in its length: keep the text only.
  std::string mpi = parallel::library_version().substr(0, parallel::library_version().find('\n'));
  mpi.erase(std::find(mpi.begin(), mpi.end(), '\0'), mpi.end());
  info["mpi"] = mpi;
  info["random123"] = "philox4x32-10";
  info["openmp_max_threads"] = std::to_string(omp_get_max_threads());
  return info;
}

} // namespace cortexflow::system
