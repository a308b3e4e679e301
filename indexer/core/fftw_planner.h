#pragma once

namespace textile {

// FFTW's planner (every fftw_plan_* and fftw_mpi_plan_* call, fftw_destroy_plan, wisdom) is
// process-global and not thread-safe; executing distinct plans is (FFTW manual, "Thread safety").
// Since FFTW 3.3.5, fftw_make_planner_thread_safe (libfftw3_threads; Debian 12 ships 3.3.10)
// installs one lock around all of them through the planner hooks of api/apiplan.c, for every
// caller in the process, including code that is not ours and FFTW-MPI's collective planning.
// That is the process's one planner lock: there is no second mutex to forget or to miss.
//
// Call this before creating or destroying a plan (it is cheap after the first call and safe to
// call from any thread); programs that plan call it once at startup as well, before they start
// threads, so that no plan can race the installation of the hooks.
void MakeFftwPlannerThreadSafe();

}  // namespace textile
