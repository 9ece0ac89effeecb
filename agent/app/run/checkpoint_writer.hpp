// CheckpointWriter: writes checkpoint files on a thread of its own, so that training pauses only while the
// agent is serialised into memory, not while ~100 MB are written and fsync'ed. One job at a time.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace lc::app {

// One file of a job: where it goes and its payload (PasacAgent::checkpoint_payload).
struct CheckpointFile {
  std::string path;     // final name; written as path.tmp, then renamed
  std::string payload;  // checkpoint payload bytes
};

// What a finished job reports.
struct CheckpointWriteResult {
  std::vector<std::string> paths;  // files written, in order
  double write_s = 0.0;            // time spent writing and syncing them, s
  std::size_t bytes = 0;           // payload bytes written
  std::string error;               // empty on success, else what failed (earlier files of the job are kept)
};

class CheckpointWriter {
 public:
  // on_done runs on the writer's thread after each job.
  explicit CheckpointWriter(std::function<void(const CheckpointWriteResult&)> on_done);
  // Waits for the job in progress, then stops the thread.
  ~CheckpointWriter();
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;

  // Queues a job; first waits for the previous one to finish. Returns that wait, s.
  double submit(std::vector<CheckpointFile> files);
  // Blocks until no job is queued or in progress.
  void wait_idle();
  // The largest payload of the last finished job, emptied but with its storage, to serialise the next
  // checkpoint into (empty before the first job).
  std::string take_spare();

 private:
  void run();

  std::function<void(const CheckpointWriteResult&)> on_done_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<CheckpointFile> job_;  // queued job (empty: none)
  std::string spare_;                // storage of a written payload, for reuse
  bool busy_ = false;                // a job is queued or being written
  bool quit_ = false;                // the thread should end
  std::thread thread_;
};

}  // namespace lc::app
