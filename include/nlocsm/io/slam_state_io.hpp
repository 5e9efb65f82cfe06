#pragma once
// The saved state of a SLAM session (slam::SlamState) as a file, for `nlocsm slam --save-state`
// and `--resume` and for io::save_slam / io::load_slam:
//
//   bytes 0-7    "NLOCSMST"
//   8-11         format version (little-endian u32; this build writes and reads 1)
//   12-19        payload bytes before compression (u64)
//   20-27        payload bytes as stored (u64)
//   28-31        CRC-32 of the stored payload (u32)
//   32-          the payload, zlib-compressed: the configuration as YAML (dump_slam_config),
//                then the nodes, submaps and edges (little-endian, lengths before arrays).
//
// A file is read whole and checked before anything is built: a foreign file, a newer version, a
// truncated or corrupted file, or contents that do not hold together (slam::validate) are
// refused with a message that says which, and nothing is half loaded.

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "nlocsm/slam/slam.hpp"
#include "nlocsm/slam/slam_state.hpp"

namespace nlocsm::io {

inline constexpr unsigned kSlamStateVersion = 1;

/// The file's bytes.
std::string encode_slam_state(const slam::SlamState& state);
/// A file around an uncompressed `payload` of format `version`: the header with its sizes and
/// CRC, the payload compressed (zlib level `level`). What encode_slam_state writes around its
/// payload; for tools and tests that make payloads of their own.
std::string frame_slam_state(std::string_view payload, unsigned version = kSlamStateVersion,
                             int level = 1);
/// Throws std::runtime_error "NAME: ..." saying what is wrong.
slam::SlamState decode_slam_state(std::string_view bytes, const std::string& name);

/// Writes to a temporary file beside `path`, then renames it: a crash never leaves half a file.
/// Throws std::runtime_error when it cannot.
void write_slam_state(const std::filesystem::path& path, const slam::SlamState& state);
/// Throws std::runtime_error naming the file and what is wrong.
slam::SlamState read_slam_state(const std::filesystem::path& path);

/// A session to a file (Slam::state(), which waits for the back end's queue).
void save_slam(const slam::Slam& slam, const std::filesystem::path& path);
/// A session from a file, continuing where it ended; `config` replaces the saved one.
std::unique_ptr<slam::Slam> load_slam(const std::filesystem::path& path,
                                      const std::optional<slam::SlamConfig>& config = std::nullopt);

}  // namespace nlocsm::io
