#include "blas_kernel.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "blas_check.hpp"
#include "nn/float_kernels.hpp"

extern "C" char* openblas_get_corename(void);  // from OpenBLAS

namespace lc::agent {

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr ? std::string(value) : std::string(fallback);
}

// True when the CPU runs AVX-512 F, CD, BW, DQ and VL (what OpenBLAS's SkylakeX kernels use).
bool cpu_has_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
}

}  // namespace

std::string blas_core_name() {
  const char* name = openblas_get_corename();
  return name != nullptr ? std::string(name) : std::string();
}

std::string preferred_blas_core() {
  const std::string choice = env_or("LC_BLAS_CORE", "auto");
  const std::string running = blas_core_name();
  if (choice == "keep" || choice.empty()) return "";
  if (choice != "auto") return choice == running ? "" : choice;
  const bool avx2_set = running == "Haswell" || running == "Zen";
  return avx2_set && cpu_has_avx512() ? "SkylakeX" : "";
}

std::string blas_core_description() {
  return "OpenBLAS kernels " + blas_core_name() + " (LC_BLAS_CORE=" + env_or("LC_BLAS_CORE", "auto") +
         ", OPENBLAS_CORETYPE=" + env_or("OPENBLAS_CORETYPE", "unset") +
         (env_or("LC_BLAS_REEXEC", "") == "1" ? ", set by the agent" : "") + ")" +
         (std::getenv("LC_BLAS_CHECK") != nullptr ? "; " + env_or("LC_BLAS_CHECK", "") : "") +
         "; other loops: " + nn::kernels::instruction_set();
}

void reexec_with_preferred_blas_core(char** argv) {
  const std::string stage = env_or("LC_BLAS_REEXEC", "");
  if (stage.empty()) {
    const std::string core = preferred_blas_core();
    if (core.empty()) return;
    // Remember the machine's setting, to go back to it if the chosen kernels fail their check.
    const char* machine = std::getenv("OPENBLAS_CORETYPE");
    if (setenv("LC_BLAS_MACHINE_CORETYPE", machine != nullptr ? machine : "", 1) != 0 ||
        setenv("LC_BLAS_MACHINE_CORETYPE_SET", machine != nullptr ? "1" : "0", 1) != 0 ||
        setenv("OPENBLAS_CORETYPE", core.c_str(), 1) != 0 || setenv("LC_BLAS_REEXEC", "1", 1) != 0)
      return;
    execv("/proc/self/exe", argv);
    std::fprintf(stderr, "warning: could not re-execute with OPENBLAS_CORETYPE=%s; running OpenBLAS's %s kernels\n",
                 core.c_str(), blas_core_name().c_str());
    return;
  }
  if (stage != "1") return;  // already back on the machine's kernels
  // Running kernels the agent chose: check them before any training step uses them.
  const BlasCheckResult check = blas_self_check();
  char text[256];
  if (check.ok) {
    std::snprintf(text, sizeof(text), "%s kernels checked against plain loops: max relative error %.1e (%s)",
                  blas_core_name().c_str(), check.max_rel_error, check.worst.c_str());
    setenv("LC_BLAS_CHECK", text, 1);
    return;
  }
  std::snprintf(text, sizeof(text),
                "%s kernels FAILED the check against plain loops (relative error %.3g in %s): went back to the "
                "machine's kernels",
                blas_core_name().c_str(), check.max_rel_error, check.worst.c_str());
  std::fprintf(stderr, "warning: OpenBLAS %s\n", text);
  setenv("LC_BLAS_CHECK", text, 1);
  setenv("LC_BLAS_REEXEC", "2", 1);
  if (env_or("LC_BLAS_MACHINE_CORETYPE_SET", "0") == "1")
    setenv("OPENBLAS_CORETYPE", env_or("LC_BLAS_MACHINE_CORETYPE", "").c_str(), 1);
  else
    unsetenv("OPENBLAS_CORETYPE");
  execv("/proc/self/exe", argv);
  std::fprintf(stderr, "warning: could not re-execute with the machine's OpenBLAS kernels; running %s\n",
               blas_core_name().c_str());
}

}  // namespace lc::agent
