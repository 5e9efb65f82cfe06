#include "nlocsm/io/slam_state_io.hpp"

#include <zlib.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "nlocsm/io/slam_config_io.hpp"

namespace nlocsm::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the state format is little-endian, as is every machine this builds for");

constexpr char kMagic[8] = {'N', 'L', 'O', 'C', 'S', 'M', 'S', 'T'};
constexpr std::size_t kHeader = 32;
// More than any map a machine holds (a 2^30-cell submap is 1 GiB): a header asking more is
// corrupted, and is refused before memory is allocated for it.
constexpr std::uint64_t kMaxPayload = std::uint64_t{1} << 36;

class Writer {
 public:
  template <typename T>
  void put(T v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    out_.append(p, sizeof v);
  }
  void pose(const Pose2D& p) {
    put(p.x);
    put(p.y);
    put(p.theta);
  }
  void bytes(std::string_view s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_.append(s);
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

struct Malformed {
  std::string what;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  template <typename T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, in_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  double number(const char* what) {
    const double v = get<double>(what);
    if (!std::isfinite(v)) throw Malformed{std::string(what) + " is not finite"};
    return v;
  }
  Pose2D pose(const char* what) {
    const double x = number(what), y = number(what), t = number(what);
    return {x, y, t};
  }
  /// A count of elements of at least `min_bytes` each: never more than the bytes left hold.
  std::size_t count(std::size_t min_bytes, const char* what) {
    const auto n = get<std::uint64_t>(what);
    if (n > (in_.size() - at_) / std::max<std::size_t>(min_bytes, 1))
      throw Malformed{std::string(what) + ": " + std::to_string(n) + " do not fit in the file"};
    return static_cast<std::size_t>(n);
  }
  std::string_view bytes(const char* what) {
    const std::size_t n = count(1, what);
    const std::string_view s = in_.substr(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  void need(std::size_t n, const char* what) const {
    if (in_.size() - at_ < n) throw Malformed{std::string(what) + ": the payload ends early"};
  }
  std::string_view in_;
  std::size_t at_ = 0;
};

std::string payload(const slam::SlamState& s) {
  Writer w;
  w.bytes(dump_slam_config(s.config));
  w.pose(s.laser_mount);
  w.pose(s.last_pose);
  w.put(s.last_stamp);
  w.put(static_cast<std::uint64_t>(s.scans));
  w.put(static_cast<std::int64_t>(s.next_node_id));
  w.put(static_cast<std::int32_t>(s.next_submap_id));
  w.put(static_cast<std::uint64_t>(s.nodes.size()));
  for (const auto& n : s.nodes) {
    w.put(static_cast<std::int64_t>(n.id));
    w.put(n.stamp);
    w.pose(n.pose);
    w.put(static_cast<std::uint64_t>(n.robot_points.size()));
    for (const auto& p : n.robot_points) {
      w.put(p.x());
      w.put(p.y());
    }
    w.put(static_cast<std::uint64_t>(n.submaps.size()));
    for (int id : n.submaps) w.put(static_cast<std::int32_t>(id));
  }
  w.put(static_cast<std::uint64_t>(s.submaps.size()));
  for (const auto& m : s.submaps) {
    w.put(static_cast<std::int32_t>(m.id));
    w.pose(m.pose);
    w.pose(m.anchor);
    w.put(static_cast<std::int64_t>(m.first_node));
    w.put(static_cast<std::int64_t>(m.last_node));
    w.put(static_cast<std::int32_t>(m.scans));
    w.put(m.origin.x());
    w.put(m.origin.y());
    w.put(static_cast<std::int32_t>(m.width));
    w.put(static_cast<std::int32_t>(m.height));
    w.bytes(std::string_view(reinterpret_cast<const char*>(m.cells.data()), m.cells.size()));
  }
  w.put(static_cast<std::uint64_t>(s.edges.size()));
  for (const auto& e : s.edges) {
    w.put(static_cast<std::int32_t>(e.from));
    w.put(static_cast<std::int32_t>(e.to));
    w.pose(e.relative);
    for (int k = 0; k < 9; ++k) w.put(e.information(k / 3, k % 3));
    w.put(static_cast<std::uint8_t>(e.kind));
    w.put(static_cast<std::uint8_t>(e.robust ? 1 : 0));
  }
  return std::move(w.str());
}

slam::SlamState parse_payload(std::string_view bytes, const std::string& name) {
  Reader r(bytes);
  slam::SlamState s;
  const std::string_view yaml = r.bytes("the configuration");
  try {
    s.config = parse_slam_config(std::string(yaml), name + " (its configuration)");
  } catch (const std::exception& e) {
    throw Malformed{e.what()};
  }
  s.laser_mount = r.pose("the laser mount");
  s.last_pose = r.pose("the last pose");
  s.last_stamp = r.number("the last stamp");
  s.scans = static_cast<std::size_t>(r.get<std::uint64_t>("the scan count"));
  s.next_node_id = r.get<std::int64_t>("the next node id");
  s.next_submap_id = r.get<std::int32_t>("the next submap id");
  s.nodes.resize(r.count(8 + 8 + 24 + 8 + 8, "nodes"));
  for (auto& n : s.nodes) {
    n.id = r.get<std::int64_t>("a node id");
    n.stamp = r.number("a node stamp");
    n.pose = r.pose("a node pose");
    n.robot_points.resize(r.count(16, "a node's points"));
    for (auto& p : n.robot_points) {
      const double x = r.number("a point"), y = r.number("a point");
      p = {x, y};
    }
    n.submaps.resize(r.count(4, "a node's submaps"));
    for (int& id : n.submaps) id = r.get<std::int32_t>("a node's submap id");
  }
  s.submaps.resize(r.count(4 + 48 + 16 + 4 + 16 + 8 + 8, "submaps"));
  for (auto& m : s.submaps) {
    m.id = r.get<std::int32_t>("a submap id");
    m.pose = r.pose("a submap pose");
    m.anchor = r.pose("a submap anchor");
    m.first_node = r.get<std::int64_t>("a submap's first node");
    m.last_node = r.get<std::int64_t>("a submap's last node");
    m.scans = r.get<std::int32_t>("a submap's scan count");
    const double ox = r.number("a submap origin"), oy = r.number("a submap origin");
    m.origin = {ox, oy};
    m.width = r.get<std::int32_t>("a submap width");
    m.height = r.get<std::int32_t>("a submap height");
    const std::string_view cells = r.bytes("a submap's cells");
    m.cells.assign(cells.begin(), cells.end());
  }
  s.edges.resize(r.count(4 + 4 + 24 + 72 + 2, "edges"));
  for (auto& e : s.edges) {
    e.from = r.get<std::int32_t>("an edge");
    e.to = r.get<std::int32_t>("an edge");
    e.relative = r.pose("an edge's pose");
    for (int k = 0; k < 9; ++k) e.information(k / 3, k % 3) = r.number("an edge's information");
    const auto kind = r.get<std::uint8_t>("an edge kind");
    if (kind > static_cast<std::uint8_t>(slam::EdgeKind::kLoopClosure))
      throw Malformed{"unknown edge kind " + std::to_string(kind)};
    e.kind = static_cast<slam::EdgeKind>(kind);
    const auto robust = r.get<std::uint8_t>("an edge's robust flag");
    if (robust > 1) throw Malformed{"an edge's robust flag is " + std::to_string(robust)};
    e.robust = robust == 1;
  }
  if (!r.done()) throw Malformed{"bytes left after the edges"};
  return s;
}

template <typename T>
T read_le(std::string_view b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

}  // namespace

std::string frame_slam_state(std::string_view raw, unsigned version, int level) {
  uLongf stored = compressBound(static_cast<uLong>(raw.size()));
  std::string out(kHeader + stored, '\0');
  // Level 1 by default: the cells are mostly zero, and speed matters more than the last bytes.
  if (compress2(reinterpret_cast<Bytef*>(out.data() + kHeader), &stored,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                level) != Z_OK) {
    throw std::runtime_error("slam state: compression failed");
  }
  out.resize(kHeader + stored);
  std::memcpy(out.data(), kMagic, 8);
  const std::uint32_t v = version;
  const std::uint64_t raw_size = raw.size(), stored_size = stored;
  const auto crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(out.data() + kHeader), static_cast<uInt>(stored)));
  std::memcpy(out.data() + 8, &v, 4);
  std::memcpy(out.data() + 12, &raw_size, 8);
  std::memcpy(out.data() + 20, &stored_size, 8);
  std::memcpy(out.data() + 28, &crc, 4);
  return out;
}

std::string encode_slam_state(const slam::SlamState& state) {
  if (auto err = slam::validate(state)) throw std::invalid_argument("slam state: " + *err);
  return frame_slam_state(payload(state));
}

slam::SlamState decode_slam_state(std::string_view b, const std::string& name) {
  auto fail = [&](const std::string& why) { return std::runtime_error(name + ": " + why); };
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 8) != 0)
    throw fail("not an nlocsm SLAM state file (no NLOCSMST header)");
  if (b.size() < kHeader)
    throw fail("truncated: " + std::to_string(b.size()) + " bytes, the header alone is " +
               std::to_string(kHeader));
  const auto version = read_le<std::uint32_t>(b, 8);
  if (version > kSlamStateVersion)
    throw fail("written by a newer nlocsm (state format " + std::to_string(version) +
               "; this build reads up to " + std::to_string(kSlamStateVersion) + ")");
  if (version == 0) throw fail("corrupted: state format 0");
  const auto raw_size = read_le<std::uint64_t>(b, 12);
  const auto stored_size = read_le<std::uint64_t>(b, 20);
  const auto crc = read_le<std::uint32_t>(b, 28);
  if (raw_size > kMaxPayload || stored_size > kMaxPayload)
    throw fail("corrupted: the header states " + std::to_string(raw_size) + " bytes");
  if (b.size() - kHeader < stored_size)
    throw fail("truncated: " + std::to_string(b.size()) + " bytes of " +
               std::to_string(kHeader + stored_size));
  if (b.size() - kHeader > stored_size)
    throw fail("corrupted: " + std::to_string(b.size() - kHeader - stored_size) +
               " bytes after the payload");
  // The header is outside the checksum: deflate expands at most 1032:1, so a stated size past
  // that is corrupted, and is refused before memory is allocated for it.
  if (raw_size > 1032 * stored_size + 1024)
    throw fail("corrupted: the header states " + std::to_string(raw_size) + " bytes from " +
               std::to_string(stored_size) + " stored");
  const auto* stored = reinterpret_cast<const Bytef*>(b.data() + kHeader);
  std::uint32_t sum = 0;
  for (std::uint64_t at = 0; at < stored_size;) {  // crc32 takes at most 4 GiB a call
    const auto n = static_cast<uInt>(std::min<std::uint64_t>(stored_size - at, 1u << 30));
    sum = static_cast<std::uint32_t>(crc32(sum, stored + at, n));
    at += n;
  }
  if (sum != crc) throw fail("corrupted: the checksum does not match the contents");
  std::string raw(static_cast<std::size_t>(raw_size), '\0');
  uLongf out_size = static_cast<uLongf>(raw_size);
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &out_size, stored,
                 static_cast<uLong>(stored_size)) != Z_OK ||
      out_size != raw_size) {
    throw fail("corrupted: the payload does not decompress to its stated size");
  }
  slam::SlamState s;
  try {
    s = parse_payload(raw, name);
  } catch (const Malformed& m) {
    throw fail("malformed: " + m.what);
  }
  if (auto err = slam::validate(s)) throw fail("inconsistent: " + *err);
  return s;
}

void write_slam_state(const std::filesystem::path& path, const slam::SlamState& state) {
  const std::string bytes = encode_slam_state(state);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::error_code ec;
  // Whatever fails, the temporary file goes and an existing file at `path` stays as it was.
  auto fail = [&](const std::string& why) {
    std::filesystem::remove(tmp, ec);
    return std::runtime_error(why);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw fail(tmp.string() + ": cannot write");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw fail(tmp.string() + ": writing failed");
    out.close();
    if (!out) throw fail(tmp.string() + ": writing failed");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw fail(path.string() + ": cannot write (rename failed)");
}

slam::SlamState read_slam_state(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) throw std::runtime_error(path.string() + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw std::runtime_error(path.string() + ": cannot read");
  return decode_slam_state(bytes, path.string());
}

void save_slam(const slam::Slam& slam, const std::filesystem::path& path) {
  write_slam_state(path, slam.state());
}

std::unique_ptr<slam::Slam> load_slam(const std::filesystem::path& path,
                                      const std::optional<slam::SlamConfig>& config) {
  const slam::SlamState state = read_slam_state(path);
  try {
    return std::make_unique<slam::Slam>(state, config);
  } catch (const std::logic_error& e) {  // invalid_argument, length_error
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

}  // namespace nlocsm::io
