// The records and fields of ROS bag format 2.0, checked the way rosbag_storage 1.15 reads them
// (Bag::startReadingVersion200, decompressChunk, readMessageDataHeaderFromBuffer): every length
// it trusts must fit in what holds it. Integers are little-endian, as rosbag writes them on the
// hosts Debian ships it for.

#include "nlocsm/rosbag/bag_file_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <vector>

namespace nlocsm::bag {

namespace {

using Fields = std::map<std::string, std::string>;

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof kMagic - 1;
constexpr unsigned char kOpMessageDefinition = 0x01, kOpMessageData = 0x02, kOpFileHeader = 0x03,
                        kOpIndexData = 0x04, kOpChunk = 0x05, kOpChunkInfo = 0x06,
                        kOpConnection = 0x07;
// The messages nlocsm deserialises, by MD5 (what MessageInstance::instantiate checks).
constexpr char kLaserScanMd5[] = "90c7ef2dc6895d81024acba2ac42f369";
constexpr char kTfMessageMd5[] = "94810edda583a504dfda3829e70d7eec";  // also tf/tfMessage
constexpr char kOdometryMd5[] = "cd5e73d190d741a2f92e81eda573aca7";
// A chunk that claims to inflate more than this over its compressed size is garbled (LZ4's
// largest ratio is 255).
constexpr std::uint64_t kMaxInflation = 256;
constexpr std::uint64_t kMaxChunkBytes = 1ull << 31;

std::uint32_t u32_at(const char* p) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return v;
}

std::string at_byte(std::uint64_t pos) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "at byte %llu", static_cast<unsigned long long>(pos));
  return buf;
}

// A header's fields, each [len]["name=value"], filling `len` bytes; false when one runs past.
bool parse_fields(const char* p, std::size_t len, Fields& out) {
  out.clear();
  std::size_t at = 0;
  while (at < len) {
    if (len - at < 4) return false;
    const std::uint32_t n = u32_at(p + at);
    at += 4;
    if (n > len - at) return false;
    const char* f = p + at;
    const void* eq = std::memchr(f, '=', n);
    if (!eq) return false;
    const auto k = static_cast<std::size_t>(static_cast<const char*>(eq) - f);
    out[std::string(f, k)] = std::string(f + k + 1, n - k - 1);
    at += n;
  }
  return true;
}

// A fixed-size little-endian field.
template <typename T>
bool field(const Fields& fields, const char* name, T& value) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(&value, it->second.data(), sizeof(T));
  return true;
}

bool is_op(const Fields& fields, unsigned char op) {
  unsigned char v = 0xff;
  return field(fields, "op", v) && v == op;
}

// The bag file, read with every read checked against its size.
class BagBytes {
 public:
  explicit BagBytes(const std::string& path) : in_(path, std::ios::binary) {
    if (in_) {
      in_.seekg(0, std::ios::end);
      size_ = static_cast<std::uint64_t>(in_.tellg());
    }
  }
  bool ok() const { return static_cast<bool>(in_); }
  std::uint64_t size() const { return size_; }
  bool read(std::uint64_t pos, std::uint64_t n, char* out) {
    if (pos > size_ || n > size_ - pos) return false;
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(out, static_cast<std::streamsize>(n));
    return static_cast<bool>(in_);
  }

 private:
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

// A record of the file: [header_len][header][data_len][data].
struct FileRecord {
  Fields fields;
  std::uint64_t data_pos = 0;
  std::uint32_t data_len = 0;
  std::uint64_t end = 0;
};

std::string file_record(BagBytes& f, std::uint64_t pos, FileRecord& r) {
  char len[4];
  if (!f.read(pos, 4, len)) return "record " + at_byte(pos) + " past the end of the file";
  const std::uint32_t header_len = u32_at(len);
  if (header_len > f.size() - pos - 4 || f.size() - pos - 4 - header_len < 4) {
    return "record " + at_byte(pos) + ": a header of " + std::to_string(header_len) +
           " bytes runs past the end of the file";
  }
  std::vector<char> header(header_len);
  if (!f.read(pos + 4, header_len, header.data()) ||
      !parse_fields(header.data(), header_len, r.fields)) {
    return "record " + at_byte(pos) + ": malformed header";
  }
  if (!f.read(pos + 4 + header_len, 4, len)) return "record " + at_byte(pos) + ": cut short";
  r.data_len = u32_at(len);
  r.data_pos = pos + 8 + header_len;
  if (r.data_len > f.size() - r.data_pos) {
    return "record " + at_byte(pos) + ": " + std::to_string(r.data_len) +
           " bytes of data run past the end of the file";
  }
  r.end = r.data_pos + r.data_len;
  return {};
}

// Bounds-checked reading of a serialised message (ROS serialisation: little-endian, arrays
// and strings with a uint32 length first).
struct MessageBytes {
  const char* p;
  std::size_t n;
  std::size_t at = 0;
  bool skip(std::uint64_t k) {
    if (k > n - at) return false;
    at += static_cast<std::size_t>(k);
    return true;
  }
  bool count(std::uint32_t& v) {
    if (n - at < 4) return false;
    v = u32_at(p + at);
    at += 4;
    return true;
  }
  bool string() {
    std::uint32_t len = 0;
    return count(len) && skip(len);
  }
  // An array of fixed-size elements: the deserialiser allocates it before it checks its size.
  bool array(std::uint64_t element_bytes) {
    std::uint32_t len = 0;
    return count(len) && skip(len * element_bytes);
  }
  bool header() { return skip(12) && string(); }  // seq, stamp, frame_id
};

bool laser_scan_fits(MessageBytes m) {
  return m.header() && m.skip(7 * 4) && m.array(4) && m.array(4);
}

bool tf_message_fits(MessageBytes m) {
  std::uint32_t transforms = 0;
  if (!m.count(transforms)) return false;
  constexpr std::uint64_t kSmallest = 12 + 4 + 4 + 7 * 8;  // header, two empty strings, pose
  if (transforms > (m.n - m.at) / kSmallest) return false;
  for (std::uint32_t k = 0; k < transforms; ++k) {
    if (!m.header() || !m.string() || !m.skip(7 * 8)) return false;
  }
  return true;
}

bool odometry_fits(MessageBytes m) {
  // Pose with covariance (7 + 36 doubles), twist with covariance (6 + 36).
  return m.header() && m.string() && m.skip((7 + 36) * 8) && m.skip((6 + 36) * 8);
}

// The message record rosbag reads at `offset` of a decompressed chunk: definition and
// connection records before it are stepped over as rosbag steps them (header and data length).
std::string chunk_message(const std::vector<char>& chunk, std::uint64_t offset,
                          const std::map<std::uint32_t, std::string>& md5_of) {
  const std::uint64_t size = chunk.size();
  for (;;) {
    const std::string where = "record at offset " + std::to_string(offset);
    if (offset > size || size - offset < 4) return where + " past the chunk's end";
    const std::uint32_t header_len = u32_at(chunk.data() + offset);
    if (header_len > size - offset - 4 || size - offset - 4 - header_len < 4) {
      return where + ": a header of " + std::to_string(header_len) +
             " bytes runs past the chunk's end";
    }
    Fields fields;
    if (!parse_fields(chunk.data() + offset + 4, header_len, fields))
      return where + ": malformed header";
    unsigned char op = 0;
    if (!field(fields, "op", op)) return where + ": no op";
    const std::uint32_t data_len = u32_at(chunk.data() + offset + 4 + header_len);
    const std::uint64_t data_at = offset + 8 + header_len;
    if (op == kOpMessageDefinition || op == kOpConnection) {
      offset = data_at;
      continue;
    }
    if (op != kOpMessageData) return {};  // rosbag throws, and that is caught
    if (data_len > size - data_at) {
      return where + ": " + std::to_string(data_len) + " bytes of data run past the chunk's end";
    }
    std::uint32_t conn = 0;
    if (!field(fields, "conn", conn)) return {};  // rosbag throws
    const auto md5 = md5_of.find(conn);
    const MessageBytes m{chunk.data() + data_at, data_len};
    const bool fits = md5 == md5_of.end() || (md5->second == kLaserScanMd5   ? laser_scan_fits(m)
                                              : md5->second == kTfMessageMd5 ? tf_message_fits(m)
                                              : md5->second == kOdometryMd5  ? odometry_fits(m)
                                                                             : true);
    return fits ? std::string()
                : where + ": a message whose lengths run past its " + std::to_string(data_len) +
                      " bytes";
  }
}

std::string inflate(const std::string& compression, std::vector<char>& packed, std::uint32_t size,
                    std::vector<char>& out) {
  if (compression == "none") {
    out.swap(packed);  // rosbag's buffer is the compressed size then
    return {};
  }
  if (size > kMaxChunkBytes || size > kMaxInflation * packed.size() + 65536) {
    return "chunk claims " + std::to_string(size) + " bytes from " + std::to_string(packed.size());
  }
  out.assign(size, 0);
  unsigned int got = size;
  int ok = 0;
  if (compression == "bz2") {
    ok = BZ2_bzBuffToBuffDecompress(out.data(), &got, packed.data(),
                                    static_cast<unsigned int>(packed.size()), 0, 0) == BZ_OK;
  } else if (compression == "lz4") {
    ok = roslz4_buffToBuffDecompress(packed.data(), static_cast<unsigned int>(packed.size()),
                                     out.data(), &got) == ROSLZ4_OK;
  } else {
    return {};  // rosbag throws on an unknown compression
  }
  if (!ok) return compression + " data that does not decompress";
  if (got != size) {
    return compression + " data of " + std::to_string(got) + " bytes where the chunk says " +
           std::to_string(size);
  }
  return {};
}

}  // namespace

std::string bag_file_problem(const std::string& path) {
  BagBytes f(path);
  char magic[kMagicSize];
  if (!f.ok() || !f.read(0, kMagicSize, magic)) return {};  // rosbag says why
  if (std::memcmp(magic, kMagic, kMagicSize) != 0) {
    if (std::memcmp(magic, kMagic, 9) == 0) return "not a version 2.0 bag (only 2.0 is read)";
    return {};
  }
  FileRecord header;
  if (std::string p = file_record(f, kMagicSize, header); !p.empty()) return "file header: " + p;
  std::uint64_t index_pos = 0;
  std::uint32_t connections = 0, chunks = 0;
  if (!is_op(header.fields, kOpFileHeader) || !field(header.fields, "index_pos", index_pos) ||
      !field(header.fields, "conn_count", connections) ||
      !field(header.fields, "chunk_count", chunks)) {
    return "file header: malformed";
  }
  if (index_pos == 0) return {};  // unindexed: rosbag says so
  if (index_pos > f.size())
    return "index " + at_byte(index_pos) +
           " past the end of the file (cut short? `rosbag reindex` makes what is left readable)";

  std::uint64_t pos = index_pos;
  std::map<std::uint32_t, std::string> md5_of;  // by connection id
  for (std::uint32_t k = 0; k < connections; ++k) {
    FileRecord r;
    if (std::string p = file_record(f, pos, r); !p.empty()) return "index: " + p;
    std::uint32_t id = 0;
    if (!is_op(r.fields, kOpConnection) || !field(r.fields, "conn", id)) {
      return "index: connection record " + at_byte(pos) + " malformed";
    }
    std::vector<char> data(r.data_len);
    Fields connection;
    if (!f.read(r.data_pos, r.data_len, data.data()) ||
        !parse_fields(data.data(), data.size(), connection)) {
      return "index: connection record " + at_byte(pos) + " malformed";
    }
    md5_of[id] = connection["md5sum"];
    pos = r.end;
  }
  struct Chunk {
    std::uint64_t pos = 0;
    std::size_t connections = 0;  // index records after it
  };
  std::vector<Chunk> chunk_list;
  for (std::uint32_t k = 0; k < chunks; ++k) {
    FileRecord r;
    if (std::string p = file_record(f, pos, r); !p.empty()) return "index: " + p;
    std::uint32_t version = 0, count = 0;
    Chunk c;
    if (!is_op(r.fields, kOpChunkInfo) || !field(r.fields, "ver", version) || version != 1 ||
        !field(r.fields, "chunk_pos", c.pos) || !field(r.fields, "count", count) ||
        r.data_len != 8ull * count) {
      return "index: chunk info record " + at_byte(pos) + " malformed";
    }
    std::vector<char> pairs(r.data_len);
    if (!f.read(r.data_pos, r.data_len, pairs.data())) return "index: cut short";
    std::set<std::uint32_t> ids;
    for (std::uint32_t i = 0; i < count; ++i) ids.insert(u32_at(pairs.data() + 8 * i));
    c.connections = ids.size();
    chunk_list.push_back(c);
    pos = r.end;
  }

  std::vector<char> packed, chunk;
  for (const Chunk& c : chunk_list) {
    const std::string where = "chunk " + at_byte(c.pos) + ": ";
    FileRecord r;
    if (std::string p = file_record(f, c.pos, r); !p.empty()) return where + p;
    std::string compression;
    std::uint32_t size = 0;
    const auto comp = r.fields.find("compression");
    if (!is_op(r.fields, kOpChunk) || comp == r.fields.end() || !field(r.fields, "size", size)) {
      return where + "malformed chunk header";
    }
    compression = comp->second;
    // Its index records, which say where its messages are.
    std::vector<std::uint32_t> offsets;
    std::uint64_t at = r.end;
    for (std::size_t k = 0; k < c.connections; ++k) {
      FileRecord index;
      if (std::string p = file_record(f, at, index); !p.empty()) return where + "index: " + p;
      std::uint32_t version = 0, conn = 0, count = 0;
      if (!is_op(index.fields, kOpIndexData) || !field(index.fields, "ver", version) ||
          version != 1 || !field(index.fields, "conn", conn) ||
          !field(index.fields, "count", count) || index.data_len != 12ull * count ||
          md5_of.count(conn) == 0) {
        return where + "index record " + at_byte(at) + " malformed";
      }
      std::vector<char> entries(index.data_len);
      if (!f.read(index.data_pos, index.data_len, entries.data())) return where + "cut short";
      for (std::uint32_t i = 0; i < count; ++i)
        offsets.push_back(u32_at(entries.data() + 12 * i + 8));
      at = index.end;
    }
    if (offsets.empty()) continue;
    packed.resize(r.data_len);
    if (!f.read(r.data_pos, r.data_len, packed.data())) return where + "cut short";
    if (std::string p = inflate(compression, packed, size, chunk); !p.empty()) return where + p;
    for (const std::uint32_t offset : offsets) {
      if (std::string p = chunk_message(chunk, offset, md5_of); !p.empty()) return where + p;
    }
  }
  return {};
}

}  // namespace nlocsm::bag
