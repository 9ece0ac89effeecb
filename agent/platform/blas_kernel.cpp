#include "blas_kernel.hpp"

#include <limits.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "blas_check.hpp"
#include "nn/float_kernels.hpp"
#include "nn/gemm.hpp"

extern "C" char* openblas_get_corename(void);  // from OpenBLAS

namespace lc::platform {

namespace {

namespace nn = agent::nn;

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

// Kernel sets timed against the machine's AVX2 ones when the CPU has no AVX-512: both run on every CPU with
// AVX2 and FMA (the Excavator kernels use them; the Sandybridge ones use AVX only).
constexpr const char* kProbedCores[] = {"Excavator", "Sandybridge"};
constexpr double kProbeMinGain = 1.2;  // a probed kernel set replaces the machine's only when this much faster

// GEMM GFLOP/s of OpenBLAS's `core` kernels, from a child process of this program (LC_BLAS_PROBE=1, one
// thread), with the name of the kernels it ran; {"", 0} when the child failed or printed nothing.
std::pair<std::string, double> probe_core(const std::string& exe, const std::string& core) {
  const std::string command = "LC_BLAS_PROBE=1 OPENBLAS_NUM_THREADS=1 OPENBLAS_CORETYPE=" + core + " '" + exe +
                              "' </dev/null 2>/dev/null";
  FILE* child = popen(command.c_str(), "r");
  if (child == nullptr) return {"", 0.0};
  char name[64] = {0};
  double gflops = 0.0;
  const bool read = std::fscanf(child, "%63s %lf", name, &gflops) == 2;
  const int status = pclose(child);
  if (!read || status != 0) return {"", 0.0};
  return {name, gflops};
}

// This program's path for probe_core(), or "" when it cannot be read or quoted for the shell.
std::string probe_exe() {
  char exe[PATH_MAX];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (len <= 0) return "";
  exe[len] = '\0';
  return std::string(exe).find('\'') != std::string::npos ? "" : std::string(exe);
}

// True when OpenBLAS runs the kernel set `core` on this CPU: a probe_core() child with it reports that name (an
// unknown or unsupported set falls back to another, or the child fails).
// Names that are not a plain word (they would reach a shell) are refused without a probe.
bool openblas_runs_core(const std::string& core) {
  const bool word = !core.empty() && std::all_of(core.begin(), core.end(), [](unsigned char c) { return std::isalnum(c); });
  const std::string exe = word ? probe_exe() : "";
  return !exe.empty() && probe_core(exe, core).first == core;
}

// The fastest kernel set by probe_core(), if at least kProbeMinGain x the running one's rate; else "". Leaves
// the rates in LC_BLAS_PROBED for blas_core_description().
std::string fastest_probed_core(const std::string& running) {
  const std::string exe = probe_exe();
  if (exe.empty()) return "";
  const auto [running_name, running_gflops] = probe_core(exe, running);
  if (running_name != running || running_gflops <= 0) return "";
  std::string best;
  double best_gflops = running_gflops * kProbeMinGain;
  char text[64];
  std::snprintf(text, sizeof(text), "%s %.1f", running.c_str(), running_gflops);
  std::string probed = text;
  for (const char* core : kProbedCores) {
    const auto [name, gflops] = probe_core(exe, core);
    if (name != core) continue;  // OpenBLAS would not run that set here
    std::snprintf(text, sizeof(text), ", %s %.1f", core, gflops);
    probed += text;
    if (gflops >= best_gflops) {
      best = core;
      best_gflops = gflops;
    }
  }
  setenv("LC_BLAS_PROBED", (probed + " GFLOP/s").c_str(), 1);
  return best;
}

}  // namespace

double blas_gemm_gflops() {
  constexpr int n = 256;  // the layers' width and the batch
  std::vector<float> a(n * n), b(n * n), c(n * n);
  for (int i = 0; i < n * n; ++i) {
    a[i] = static_cast<float>(i % 97) / 97.0f - 0.5f;
    b[i] = static_cast<float>(i % 89) / 89.0f - 0.5f;
  }
  // The learner's products: forward W X, weight gradient dY X^T, input gradient W^T dY.
  auto products = [&] {
    nn::gemm(false, false, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, c.data(), n);
    nn::gemm(false, true, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, c.data(), n);
    nn::gemm(true, false, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, c.data(), n);
  };
  products();  // warm-up
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  int rounds = 0;
  double seconds = 0.0;
  do {
    products();
    ++rounds;
    seconds = std::chrono::duration<double>(Clock::now() - start).count();
  } while (seconds < 0.1);
  return rounds * 3 * 2.0 * n * n * n / seconds / 1e9;
}

std::string blas_core_name() {
  const char* name = openblas_get_corename();
  return name != nullptr ? std::string(name) : std::string();
}

std::string preferred_blas_core(bool probe) {
  const std::string choice = env_or("LC_BLAS_CORE", "auto");
  const std::string running = blas_core_name();
  if (choice == "keep" || choice.empty()) return "";
  if (choice != "auto") return choice == running ? "" : choice;
  const bool avx2_set = running == "Haswell" || running == "Zen";
  if (!avx2_set) return "";
  if (cpu_has_avx512()) return "SkylakeX";
  return probe ? fastest_probed_core(running) : "";
}

void keep_run_blas_core(const std::string& run_dir) {
  if (std::getenv("LC_BLAS_CORE") != nullptr) return;  // any setting, "auto" included, chooses as it says
  const std::filesystem::path path = std::filesystem::path(run_dir) / kRunBlasCoreFile;
  std::ifstream in(path);
  if (!in) return;  // a run from before the file: the choice stays LC_BLAS_CORE's, and the trainer writes the file
  std::string core;
  std::getline(in, core);
  if (openblas_runs_core(core)) {
    setenv("LC_BLAS_CORE", core.c_str(), 1);
    setenv("LC_BLAS_RUN_CORE", ("the run's kernels (" + path.string() + ")").c_str(), 1);
  } else {
    setenv("LC_BLAS_RUN_CORE", (path.string() + " names '" + core + "', which this CPU does not run: kernels chosen "
                                "anew, so the resumed run does not continue bit for bit").c_str(), 1);
  }
}

void record_run_blas_core(const std::string& run_dir) {
  const std::filesystem::path path = std::filesystem::path(run_dir) / kRunBlasCoreFile;
  if (std::filesystem::exists(path)) return;
  std::ofstream out(path, std::ios::trunc);
  out << blas_core_name() << "\n";
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write the run's OpenBLAS kernels");
}

std::string blas_core_description() {
  return "OpenBLAS kernels " + blas_core_name() + " (LC_BLAS_CORE=" + env_or("LC_BLAS_CORE", "auto") +
         ", OPENBLAS_CORETYPE=" + env_or("OPENBLAS_CORETYPE", "unset") +
         (env_or("LC_BLAS_REEXEC", "") == "1" ? ", set by the agent" : "") +
         (std::getenv("LC_BLAS_RUN_CORE") != nullptr ? "; " + env_or("LC_BLAS_RUN_CORE", "") : "") + ")" +
         (std::getenv("LC_BLAS_PROBED") != nullptr ? "; GEMM rates probed: " + env_or("LC_BLAS_PROBED", "") : "") +
         (std::getenv("LC_BLAS_CHECK") != nullptr ? "; " + env_or("LC_BLAS_CHECK", "") : "") +
         "; other loops: " + nn::kernels::instruction_set();
}

void reexec_with_preferred_blas_core(char** argv, bool probe) {
  if (std::getenv("LC_BLAS_PROBE") != nullptr) {  // a probing child of fastest_probed_core()
    std::printf("%s %.3f\n", blas_core_name().c_str(), blas_gemm_gflops());
    std::fflush(stdout);
    std::_Exit(0);
  }
  const std::string stage = env_or("LC_BLAS_REEXEC", "");
  if (stage.empty()) {
    const std::string core = preferred_blas_core(probe);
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

}  // namespace lc::platform
