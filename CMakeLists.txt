cmake_minimum_required(VERSION 3.25)
project(cortexflow VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: this is a simulation engine, a debug build is asked for explicitly.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CORTEXFLOW_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(CORTEXFLOW_NATIVE "Compile for the instruction set of this machine (-march=native)" ON)
option(CORTEXFLOW_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(CORTEXFLOW_BUILD_TESTS "Build the C++ unit tests" ON)
option(CORTEXFLOW_BUILD_BENCHMARKS "Build the benchmarks in maintainer/benchmarks" ON)
option(CORTEXFLOW_BUILD_DOCS "Add the Sphinx documentation build to the test suite" ON)

# Debian's interpreter is the one with NumPy, SciPy and h5py-mpi; the python3 first on PATH
# may be another one, so we never let CMake search PATH for it.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter (Debian's, with NumPy)")
find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module NumPy)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(MPI REQUIRED COMPONENTS CXX)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "cortexflow needs the Open MPI flavour of HDF5 (libhdf5-openmpi-dev); found a serial one")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(CORTEXFLOW_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(CORTEXFLOW_WERROR)
  list(APPEND CORTEXFLOW_WARNING_FLAGS -Werror)
endif()

add_library(cortexflow_options INTERFACE)
# -fno-math-errno: sqrt and friends need not set errno (nothing reads it), so loops calling
# them vectorize.
# -fno-semantic-interposition: the engine is linked into the Python module (a shared object);
# without it GCC may neither inline nor call directly a non-static function of the same
# translation unit (each could be interposed), and small per-node helpers become PLT calls.
target_compile_options(cortexflow_options INTERFACE ${CORTEXFLOW_WARNING_FLAGS} -fno-math-errno
                                                    -fno-semantic-interposition)
if(CORTEXFLOW_NATIVE)
  target_compile_options(cortexflow_options INTERFACE -march=native)
  # GCC 12 tunes newer AVX-512 CPUs (AMD Zen 4) as older ones and then prefers 256-bit vectors;
  # the LB kernel runs about 1.5x faster per core with 512-bit vectors there.
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-march=native -mprefer-vector-width=512")
  check_cxx_source_compiles("
    #ifndef __AVX512F__
    #error no AVX-512
    #endif
    int main() { return 0; }" CORTEXFLOW_HAVE_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
  if(CORTEXFLOW_HAVE_AVX512)
    target_compile_options(cortexflow_options INTERFACE -mprefer-vector-width=512)
  endif()
endif()
if(CORTEXFLOW_SANITIZE)
  target_compile_options(cortexflow_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(cortexflow_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(python_bindings)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(testsuite)
endif()
if(CORTEXFLOW_BUILD_BENCHMARKS)
  add_subdirectory(maintainer/benchmarks)
endif()
if(CORTEXFLOW_BUILD_DOCS AND BUILD_TESTING)
  add_subdirectory(doc)
endif()
