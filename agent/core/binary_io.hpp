// Little-endian binary serialisation and the checksummed file container used by checkpoints and
// exported policies:  magic (8 bytes) | version (u32) | payload length (u64) | FNV-1a 64 of payload (u64) | payload.
// Files are written atomically: to "<path>.tmp", fsync'ed, renamed over <path>, then the folder is fsync'ed:
// a reader sees the old file or the new one, never a part of one, even after a crash or SIGKILL.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <string>
#include <vector>

namespace lc::agent {

// A checkpoint or policy file that cannot be used; the message says why.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// FNV-1a 64-bit hash of n bytes.
std::uint64_t fnv1a64(const void* data, std::size_t n);

// Appends values to a byte string.
class BinaryWriter {
 public:
  BinaryWriter() = default;
  // Writes into reuse's storage (cleared; its capacity is kept, so a large payload needs no new pages).
  explicit BinaryWriter(std::string reuse) : bytes_(std::move(reuse)) { bytes_.clear(); }
  // Appends the raw bytes of a trivially copyable value.
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&value, sizeof(T));
  }
  // Appends n values from data, preceded by nothing (the caller writes the count).
  template <class T>
  void put_array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(data, n * sizeof(T));
  }
  // Appends a u32 length and the characters.
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    append(s.data(), s.size());
  }
  // Bytes written so far.
  const std::string& bytes() const { return bytes_; }
  // Moves the bytes out (the writer is empty afterwards).
  std::string take_bytes() { return std::move(bytes_); }
  // Reserves capacity for n more bytes.
  void reserve(std::size_t n) { bytes_.reserve(bytes_.size() + n); }

 private:
  void append(const void* data, std::size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  std::string bytes_;  // payload so far
};

// Reads values from a byte string; throws CheckpointError naming the field when data runs out.
class BinaryReader {
 public:
  // Reads from bytes (not copied; must outlive the reader).
  explicit BinaryReader(const std::string& bytes) : bytes_(bytes) {}
  // Reads one value; `what` names it in errors.
  template <class T>
  T get(const char* what) {
    T value;
    take(&value, sizeof(T), what);
    return value;
  }
  // Reads n values into out.
  template <class T>
  void get_array(T* out, std::size_t n, const char* what) {
    take(out, n * sizeof(T), what);
  }
  // Reads a u32 length and that many characters.
  std::string get_string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    std::string s(n, '\0');
    take(s.data(), n, what);
    return s;
  }
  // Bytes not yet read.
  std::size_t remaining() const { return bytes_.size() - offset_; }

 private:
  void take(void* out, std::size_t n, const char* what) {
    if (n > remaining())
      throw CheckpointError(std::string("payload ends early while reading ") + what + " (need " + std::to_string(n) +
                            " bytes at offset " + std::to_string(offset_) + ", " + std::to_string(remaining()) + " left)");
    std::memcpy(out, bytes_.data() + offset_, n);
    offset_ += n;
  }
  const std::string& bytes_;  // whole payload
  std::size_t offset_ = 0;    // read position
};

// Writes magic | version | length | checksum | payload to path atomically; throws std::runtime_error on I/O failure.
void write_container_atomic(const std::string& path, const char (&magic)[9], std::uint32_t version, const std::string& payload);

// Reads and verifies a container: refuses (CheckpointError, saying why) a missing file, wrong magic, a version
// outside [oldest, newest], a truncated or over-long file and a checksum mismatch. Returns the payload and
// writes the file's version to found_version.
std::string read_container(const std::string& path, const char (&magic)[9], std::uint32_t oldest, std::uint32_t newest,
                           std::uint32_t& found_version);

}  // namespace lc::agent
