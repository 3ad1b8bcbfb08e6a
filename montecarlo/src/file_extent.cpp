// Superblock end-of-file address versus the file's size (file_extent.hpp).
#include "navmc/montecarlo/file_extent.hpp"

#include <fmt/format.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace navmc::mc {
namespace {

constexpr std::array<unsigned char, 8> kSignature = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

std::uint64_t little_endian(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// Fields of the superblock at `at` (the signature already matched) from `b`, the bytes there.
void parse_superblock(const std::vector<unsigned char>& b, std::uint64_t at, Hdf5Extent& e) {
  if (b.size() < 16) return;
  e.superblock_version = b[8];
  int offsets = 0, base_at = 0;
  if (e.superblock_version == 0 || e.superblock_version == 1) {
    offsets = b[13];
    base_at = e.superblock_version == 0 ? 24 : 28;
  } else if (e.superblock_version == 2 || e.superblock_version == 3) {
    offsets = b[9];
    base_at = 12;
    e.open_for_writing = (b[11] & 0x05) != 0;  // bit 0 write access, bit 2 SWMR write access
  } else {
    return;
  }
  if (offsets != 2 && offsets != 4 && offsets != 8) return;
  const std::size_t eof_at = static_cast<std::size_t>(base_at + 2 * offsets);
  if (b.size() < eof_at + static_cast<std::size_t>(offsets)) return;
  const std::uint64_t base = little_endian(&b[static_cast<std::size_t>(base_at)], offsets);
  const std::uint64_t eof = little_endian(&b[eof_at], offsets);
  e.complete_superblock = true;
  // The end-of-file address is relative to the base address, which is the superblock's own
  // position unless a user block says otherwise (then `base` is absolute and equals `at`).
  e.stored_end = (base != 0 ? base : at) + eof;
}

}  // namespace

Hdf5Extent hdf5_extent(const std::string& path) {
  Hdf5Extent e;
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return e;
  e.size = size;
  std::ifstream in(path, std::ios::binary);
  // The superblock is at 0 or at a power of two from 512 on (after a user block).
  for (std::uint64_t at = 0; at < e.size && in; at = at == 0 ? 512 : at * 2) {
    std::vector<unsigned char> b(64);
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
    b.resize(static_cast<std::size_t>(in.gcount()));
    in.clear();
    if (b.size() < kSignature.size() || std::memcmp(b.data(), kSignature.data(), kSignature.size()) != 0) continue;
    e.signature = true;
    parse_superblock(b, at, e);
    break;
  }
  if (!e.signature && e.size > 0 && e.size < kSignature.size()) {
    // Shorter than the signature: cut inside it if its bytes are the signature's first ones.
    in.seekg(0);
    std::vector<unsigned char> b(static_cast<std::size_t>(e.size));
    in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()));
    e.signature = in.gcount() == static_cast<std::streamsize>(b.size()) &&
                  std::memcmp(b.data(), kSignature.data(), b.size()) == 0;
  }
  return e;
}

std::optional<std::string> truncation_problem(const std::string& path) {
  const Hdf5Extent e = hdf5_extent(path);
  if (!e.signature) {
    if (e.size == 0 && std::filesystem::exists(path))
      return fmt::format("{}: the file is empty (0 bytes): nothing can be recovered from it; copy it again, or "
                         "rerun the campaign (`navmc run CAMPAIGN -o {} --force`)",
                         path, path);
    return std::nullopt;
  }
  if (!e.complete_superblock)
    return fmt::format("{}: the file is truncated or damaged: it is {} bytes long and ends inside its HDF5 {}, so "
                       "HDF5 cannot open it and nothing can be recovered from it; copy it again, or rerun the "
                       "campaign (`navmc run CAMPAIGN -o {} --force`)",
                       path, e.size,
                       e.superblock_version < 0 ? std::string("signature")
                                                : fmt::format("superblock (version {})", e.superblock_version),
                       path);
  if (e.size >= e.stored_end || e.open_for_writing) return std::nullopt;
  return fmt::format("{}: the file is truncated or damaged: it is {} of the {} bytes its HDF5 superblock records ({:.1f} %; "
                     "superblock end-of-file address), so part of its data is missing and HDF5 cannot open it. The copy was probably interrupted: copy the complete "
                     "file again. If the original is gone, nothing in this copy can be trusted; rerun the campaign "
                     "(`navmc run CAMPAIGN -o {} --force`)",
                     path, e.size, e.stored_end, 100.0 * static_cast<double>(e.size) / static_cast<double>(e.stored_end),
                     path);
}

}  // namespace navmc::mc
