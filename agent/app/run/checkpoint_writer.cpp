#include "checkpoint_writer.hpp"

#include <chrono>

#include "pasac_agent.hpp"

namespace lc::app {

CheckpointWriter::CheckpointWriter(std::function<void(const CheckpointWriteResult&)> on_done)
    : on_done_(std::move(on_done)), thread_([this] { run(); }) {}

CheckpointWriter::~CheckpointWriter() {
  {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return !busy_; });
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

double CheckpointWriter::submit(std::vector<CheckpointFile> files) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock lock(mu_);
  cv_.wait(lock, [&] { return !busy_; });
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  job_ = std::move(files);
  busy_ = true;
  cv_.notify_all();
  return waited;
}

void CheckpointWriter::wait_idle() {
  std::unique_lock lock(mu_);
  cv_.wait(lock, [&] { return !busy_; });
}

std::string CheckpointWriter::take_spare() {
  std::lock_guard lock(mu_);
  return std::move(spare_);
}

void CheckpointWriter::run() {
  while (true) {
    std::vector<CheckpointFile> job;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return quit_ || busy_; });
      if (!busy_ && quit_) return;
      job.swap(job_);
    }
    CheckpointWriteResult result;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& f : job) {
      try {
        agent::PasacAgent::write_checkpoint_file(f.path, f.payload);
        result.paths.push_back(f.path);
        result.bytes += f.payload.size();
      } catch (const std::exception& e) {
        result.error = e.what();
        break;
      }
    }
    result.write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string spare;
    for (auto& f : job)
      if (f.payload.capacity() > spare.capacity()) spare = std::move(f.payload);
    job.clear();
    if (on_done_) on_done_(result);
    {
      std::lock_guard lock(mu_);
      busy_ = false;
      spare_ = std::move(spare);
    }
    cv_.notify_all();
  }
}

}  // namespace lc::app
