#include "binary_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <fstream>
#include <iterator>

namespace lc::agent {

std::uint64_t fnv1a64(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    hash ^= p[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

namespace {
constexpr std::size_t kHeaderBytes = 8 + 4 + 8 + 8;  // magic, version, length, checksum
}

namespace {
// Writes all n bytes to fd; false on an error (errno set).
bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, data, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// fsync of the folder holding path, so a rename in it survives a crash (best effort).
void sync_parent_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}
}  // namespace

void write_container_atomic(const std::string& path, const char (&magic)[9], std::uint32_t version,
                            const std::string& payload) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + tmp + " for writing: " + std::strerror(errno));
  const std::uint64_t length = payload.size();
  const std::uint64_t checksum = fnv1a64(payload.data(), payload.size());
  char header[kHeaderBytes];
  std::memcpy(header, magic, 8);
  std::memcpy(header + 8, &version, sizeof version);
  std::memcpy(header + 12, &length, sizeof length);
  std::memcpy(header + 20, &checksum, sizeof checksum);
  const bool ok = write_all(fd, header, kHeaderBytes) && write_all(fd, payload.data(), payload.size()) && ::fsync(fd) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("writing " + tmp + " failed: " + std::strerror(saved_errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(e));
  }
  sync_parent_dir(path);
}

std::string read_container(const std::string& path, const char (&magic)[9], std::uint32_t oldest, std::uint32_t newest,
                           std::uint32_t& found_version) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot open file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes)
    throw CheckpointError(path + ": truncated header (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data(), magic, 8) != 0)
    throw CheckpointError(path + ": wrong magic (expected '" + std::string(magic, 8) + "', found '" +
                          std::string(bytes.data(), 8) + "')");
  std::uint32_t file_version;
  std::uint64_t length, checksum;
  std::memcpy(&file_version, bytes.data() + 8, 4);
  std::memcpy(&length, bytes.data() + 12, 8);
  std::memcpy(&checksum, bytes.data() + 20, 8);
  if (file_version < oldest || file_version > newest)
    throw CheckpointError(path + ": unsupported version " + std::to_string(file_version) + " (this build reads version " +
                          (oldest == newest ? std::to_string(newest)
                                            : std::to_string(oldest) + " to " + std::to_string(newest)) + ")");
  found_version = file_version;
  const std::size_t have = bytes.size() - kHeaderBytes;
  if (have < length)
    throw CheckpointError(path + ": truncated (payload " + std::to_string(have) + " of " + std::to_string(length) + " bytes)");
  if (have > length)
    throw CheckpointError(path + ": " + std::to_string(have - length) + " unexpected trailing bytes");
  const std::uint64_t actual = fnv1a64(bytes.data() + kHeaderBytes, length);
  if (actual != checksum) throw CheckpointError(path + ": checksum mismatch (file is corrupt)");
  bytes.erase(0, kHeaderBytes);
  return bytes;
}

}  // namespace lc::agent
