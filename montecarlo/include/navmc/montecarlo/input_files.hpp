#pragma once
/// @file
/// The files a campaign reads besides its own text (scenario file, IMU grade files, trajectory
/// profiles, almanacs, RINEX navigation files) with a content digest of each, stored in the
/// results file (root `input_files`, `input_digests`) so `--resume` can refuse to mix runs of two
/// models and a reader can tell which inputs produced the file.
///
/// The digest is SHA-256 (FIPS 180-4): a user can check it with any standard tool (`sha256sum`),
/// and a deliberate or accidental collision is out of reach, which a 64-bit hash cannot promise
/// for a stored provenance record; its cost is negligible beside a campaign (inputs are KB to MB).

#include <string>
#include <string_view>
#include <vector>

namespace navmc::mc {

struct Campaign;

struct InputFile {
  std::string path;    ///< as resolved by the parser (relative to the working directory or absolute)
  std::string sha256;  ///< 64 lower-case hex digits of the file's bytes
};

/// SHA-256 of `data` as 64 lower-case hex digits.
std::string sha256_hex(std::string_view data);
/// SHA-256 of the file's bytes. @throws ConfigError naming the file if it cannot be read
std::string sha256_of_file(const std::string& path);

/// Every file the campaign's scenarios reference, in first-use order without repeats: the
/// scenario file, then per scenario (base, then each cell) the truth IMU grade file, the
/// trajectory profile, the almanac and the RINEX navigation file. Built-in grade names and the
/// built-in trajectory are not files and are not listed.
std::vector<std::string> campaign_input_paths(const Campaign& campaign);

/// campaign_input_paths() with the digest of each file. @throws ConfigError naming a file that
/// cannot be read
std::vector<InputFile> digest_input_files(const Campaign& campaign);

}  // namespace navmc::mc
