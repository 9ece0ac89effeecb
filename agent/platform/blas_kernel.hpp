// Choice of OpenBLAS's compute kernels. Debian bookworm's OpenBLAS (0.3.21) takes AMD Zen 4/5 for Haswell, and
// machines may pin OPENBLAS_CORETYPE=Haswell; either way it runs its AVX2 kernels where the CPU has AVX-512,
// and its SkylakeX kernels would do single-precision GEMM about 1.7x faster (bench/agent). OpenBLAS reads
// OPENBLAS_CORETYPE only while it loads, so the choice is made by re-executing the program once.
//
// LC_BLAS_CORE selects: "auto" (default) switches AVX2 kernels to SkylakeX when the CPU has AVX-512
// F/CD/BW/DQ/VL; "keep" leaves OpenBLAS as the environment set it; any other value is passed on as
// OPENBLAS_CORETYPE. Without AVX-512, "auto" in `agent train` and `agent kernels` times the networks' GEMMs
// on the AVX2 kernels and on two others that run on every AVX2 CPU (Excavator, Sandybridge), each in a child
// process, and takes the fastest when it is at least 1.2x the machine's: on an AMD EPYC with Zen 1 cores,
// Debian's Zen/Haswell sgemm ran the networks' shapes 2.7x slower than its Excavator one (bench/README.md).
#pragma once

#include <string>

namespace lc::platform {

// Name of the kernel set OpenBLAS is running (e.g. "Haswell", "SkylakeX").
std::string blas_core_name();

// The OPENBLAS_CORETYPE this process should run with per LC_BLAS_CORE, or "" to keep the running kernels;
// probe allows timing other kernels in child processes (LC_BLAS_CORE=auto without AVX-512).
std::string preferred_blas_core(bool probe = false);

// Single-precision GEMM rate of the running kernels on the networks' shapes (256 x 256 x 256, each of the
// learner's transposes), GFLOP/s, timed for about 0.1 s on one thread.
double blas_gemm_gflops();

// One line saying which kernels run and why, and which instruction set the other loops use (for logs).
std::string blas_core_description();

// File in a training run's folder naming the OpenBLAS kernels it trained with (one line, e.g. "Excavator").
inline constexpr const char* kRunBlasCoreFile = "blas_kernels.txt";

// Makes a run that resumes from run_dir keep the kernels it trained with: when LC_BLAS_CORE is unset (any value,
// "auto" included, chooses as it says: "auto" to time the kernels anew on a faster machine) and
// run_dir/kRunBlasCoreFile names a kernel set OpenBLAS runs here (asked of a child process, as the timing does),
// sets LC_BLAS_CORE to it (the next reexec_with_preferred_blas_core then switches to it and checks it, as for any
// choice). A set it does not run leaves the choice as without the file, and blas_core_description() says so. Floats from
// other kernels round differently, so a resume on other kernels does not continue the run bit for bit.
void keep_run_blas_core(const std::string& run_dir);

// Writes run_dir/kRunBlasCoreFile with the running kernels unless it exists. Throws std::runtime_error naming the
// file when it cannot be written.
void record_run_blas_core(const std::string& run_dir);

// Re-executes this program (same pid, same arguments) with OPENBLAS_CORETYPE = preferred_blas_core() when
// that is set (LC_BLAS_REEXEC=1 marks the second run). The second run checks the kernels against plain
// loops (blas_check.hpp); on a mismatch it re-executes once more with the machine's OPENBLAS_CORETYPE
// (LC_BLAS_REEXEC=2) and says so on stderr and in blas_core_description(). If exec fails the program
// carries on with the kernels already loaded. With probe, times other kernels where LC_BLAS_CORE=auto does
// (about 0.5 s; for long runs); a probing child (LC_BLAS_PROBE=1) prints "<core> <GFLOP/s>" and exits here.
// Call first in main(), before any output.
void reexec_with_preferred_blas_core(char** argv, bool probe);

}  // namespace lc::platform
