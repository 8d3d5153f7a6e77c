#pragma once
// MPI environment. Under `mpiexec -n N` every rank runs the same script (SPMD, DESIGN.md
// section 5); started without mpiexec the program is a single rank and MPI is not initialised,
// so a plain `python3 script.py` needs no MPI runtime.

#include <string>

namespace cortexflow::parallel {

/// True when the process was started by an MPI launcher (Open MPI, MPICH, PMIx, Slurm PMI).
bool launched_by_mpi();
/// Initialises MPI (thread level funneled) once if launched by MPI; finalised at exit.
void ensure_initialized();
[[nodiscard]] int world_rank();
[[nodiscard]] int world_size();
/// The MPI library's version string (works without initialisation).
[[nodiscard]] std::string library_version();

} // namespace cortexflow::parallel
