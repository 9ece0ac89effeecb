#include "binary_io.hpp"

#include <cstdio>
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

void write_container_atomic(const std::string& path, const char (&magic)[9], std::uint32_t version,
                            const std::string& payload) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open " + tmp + " for writing");
    const std::uint64_t length = payload.size();
    const std::uint64_t checksum = fnv1a64(payload.data(), payload.size());
    out.write(magic, 8);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    out.write(reinterpret_cast<const char*>(&length), sizeof length);
    out.write(reinterpret_cast<const char*>(&checksum), sizeof checksum);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("write to " + tmp + " failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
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
