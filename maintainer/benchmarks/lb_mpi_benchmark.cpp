// MPI scaling of the LB step: MLUPS of a periodic cube run by however many ranks this program
// is started with (1 without mpiexec). The ranks advance in lockstep; the time of a step is
// the slowest rank's. maintainer/benchmarks/run_lb_mpi_benchmark.sh compares 2 ranks x 1
// thread with 1 rank x 2 threads on the same machine.
//
//   lb_mpi_benchmark [--size=128] [--steps=40] [--repetitions=3] [--collision=trt]

#include "lb/lb_fluid.hpp"
#include "parallel/communicator.hpp"
#include "system/system.hpp"

#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>

namespace {

using namespace cortexflow;

double wall_time_of_steps(system::System& sys, int steps) {
  if (parallel::world_size() > 1) {
    MPI_Barrier(MPI_COMM_WORLD);
  }
  const auto start = std::chrono::steady_clock::now();
  sys.integrate(steps);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (parallel::world_size() > 1) {
    MPI_Allreduce(MPI_IN_PLACE, &seconds, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  return seconds;
}

} // namespace

int main(int argc, char** argv) {
  int size = 128;
  int steps = 40;
  int repetitions = 3;
  std::string collision = "trt";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--size=", 7) == 0) {
      size = std::atoi(argv[i] + 7);
    } else if (std::strncmp(argv[i], "--steps=", 8) == 0) {
      steps = std::atoi(argv[i] + 8);
    } else if (std::strncmp(argv[i], "--repetitions=", 14) == 0) {
      repetitions = std::atoi(argv[i] + 14);
    } else if (std::strncmp(argv[i], "--collision=", 12) == 0) {
      collision = argv[i] + 12;
    } else {
      std::fprintf(stderr, "unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  system::SystemParameters sp;
  sp.box_l = {double(size), double(size), double(size)};
  system::System sys(sp);
  lb::LBParameters lp;
  lp.collision = collision;
  auto fluid = std::make_shared<lb::LBFluid>(lp);
  sys.set_lb(fluid);
  sys.integrate(3); // warm-up: first touch of both population buffers
  double best = 1e300;
  for (int r = 0; r < repetitions; ++r) {
    best = std::min(best, wall_time_of_steps(sys, steps) / steps);
  }
  // Share of the halo exchange in a step (rank 0's timers over all repetitions).
  sys.reset_timings();
  sys.integrate(steps);
  const auto timings = sys.timings();
  double total = 0.0;
  for (const auto& [name, seconds] : timings) {
    total += seconds;
  }
  const auto halo = timings.find("lb_halo_exchange");
  const double halo_share = halo == timings.end() || total == 0.0 ? 0.0 : halo->second / total;
  if (parallel::world_rank() == 0) {
    const double mlups = double(size) * size * size / best / 1e6;
    const auto& grid = fluid->decomposition().grid;
    std::printf("{\"collision\": \"%s\", \"size\": %d, \"ranks\": %d, \"threads_per_rank\": %d, "
                "\"grid\": [%d, %d, %d], \"mlups\": %.2f, \"halo_exchange_share\": %.4f}\n",
                collision.c_str(), size, parallel::world_size(), omp_get_max_threads(), grid[0],
                grid[1], grid[2], mlups, halo_share);
  }
  return 0;
}
