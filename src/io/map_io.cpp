#include "nlocsm/io/map_io.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace nlocsm::io {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Header token of a PGM: skips whitespace and '#' comments.
bool next_token(const std::string& s, std::size_t& pos, std::string& tok) {
  tok.clear();
  while (pos < s.size()) {
    if (s[pos] == '#') {
      while (pos < s.size() && s[pos] != '\n') ++pos;
    } else if (std::isspace(static_cast<unsigned char>(s[pos]))) {
      ++pos;
    } else {
      break;
    }
  }
  while (pos < s.size() && !std::isspace(static_cast<unsigned char>(s[pos])) && s[pos] != '#') {
    tok += s[pos++];
  }
  return !tok.empty();
}

int header_int(const std::string& s, std::size_t& pos, const std::string& name, const char* field,
               long max_value) {
  std::string tok;
  if (!next_token(s, pos, tok)) fail(name, std::string("truncated header: missing ") + field);
  long v = 0;
  for (char ch : tok) {
    if (!std::isdigit(static_cast<unsigned char>(ch)))
      fail(name, std::string("bad ") + field + " '" + tok + "'");
    v = v * 10 + (ch - '0');
    if (v > max_value) fail(name, std::string(field) + " " + tok + " is out of range");
  }
  if (v <= 0) fail(name, std::string(field) + " must be positive");
  return static_cast<int>(v);
}

}  // namespace

PgmImage parse_pgm(const std::string& s, const std::string& name) {
  if (s.size() < 2 || s[0] != 'P' || (s[1] != '5' && s[1] != '2')) {
    fail(name, "not a PGM image (expected magic P5 or P2)");
  }
  const bool binary = s[1] == '5';
  std::size_t pos = 2;
  PgmImage img;
  img.width = header_int(s, pos, name, "width", 1 << 16);
  img.height = header_int(s, pos, name, "height", 1 << 16);
  img.maxval = header_int(s, pos, name, "maxval", 65535);
  const std::size_t count = static_cast<std::size_t>(img.width) * img.height;
  // The data must be there before the pixels are allocated: a header of a few bytes may ask
  // for 65536 x 65536 pixels (8 GB).
  const std::size_t bpp = img.maxval > 255 ? 2 : 1;
  const std::size_t left = s.size() - std::min(s.size(), pos + 1);
  // Binary: bpp bytes per pixel; ASCII: a digit and a separator per pixel, the last one's
  // separator optional.
  const std::size_t least = binary ? count * bpp : 2 * count - 1;
  if (left < least) {
    fail(name, "truncated pixel data: " + std::to_string(left) + " bytes for " +
                   std::to_string(count) + " pixels");
  }
  img.pixels.resize(count);
  if (binary) {
    ++pos;  // exactly one whitespace byte ends the header
    for (std::size_t k = 0; k < count; ++k) {
      const auto* p = reinterpret_cast<const unsigned char*>(s.data() + pos + k * bpp);
      img.pixels[k] = static_cast<std::uint16_t>(bpp == 2 ? (p[0] << 8) | p[1] : p[0]);
    }
  } else {
    std::string tok;
    for (std::size_t k = 0; k < count; ++k) {
      if (!next_token(s, pos, tok))
        fail(name, "truncated pixel data at pixel " + std::to_string(k));
      char* end = nullptr;
      const long v = std::strtol(tok.c_str(), &end, 10);
      if (*end != '\0' || v < 0) fail(name, "bad pixel value '" + tok + "'");
      img.pixels[k] = static_cast<std::uint16_t>(std::min<long>(v, 65535));
    }
  }
  for (auto& v : img.pixels) {
    if (v > img.maxval) fail(name, "pixel value " + std::to_string(v) + " above maxval");
  }
  return img;
}

PgmImage read_pgm(const std::filesystem::path& path) {
  return parse_pgm(read_file(path), path.string());
}

MapYaml parse_map_yaml(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(name, std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(name, "expected a mapping with image, resolution and origin");
  auto need = [&](const char* key) {
    if (!root[key]) fail(name, std::string("missing key '") + key + "'");
    return root[key];
  };
  MapYaml out;
  std::vector<double> origin;
  int negate = 0;
  try {
    out.image = need("image").as<std::string>();
    out.resolution = need("resolution").as<double>();
    origin = need("origin").as<std::vector<double>>();
    if (root["negate"]) negate = root["negate"].as<int>();
  } catch (const YAML::Exception& e) {
    fail(name, std::string("bad value: ") + e.what());
  }
  if (!std::isfinite(out.resolution) || out.resolution <= 0.0) {
    fail(name, "resolution must be positive");
  }
  if (origin.size() < 2 || origin.size() > 3) fail(name, "origin must be [x, y, yaw]");
  for (double v : origin) {
    if (!std::isfinite(v)) fail(name, "origin must be finite");
  }
  if (origin.size() == 3 && std::abs(origin[2]) > 1e-9) {
    fail(name, "rotated map origins (yaw != 0) are not supported");
  }
  if (negate != 0 && negate != 1) fail(name, "negate must be 0 or 1");
  out.origin = {origin[0], origin[1]};
  out.negate = negate == 1;
  return out;
}

ProbabilityGrid map_from_pgm(const MapYaml& yaml, const PgmImage& img, const std::string& name) {
  std::vector<std::uint8_t> cells(img.pixels.size());
  const double m = img.maxval;
  for (int r = 0; r < img.height; ++r) {
    const int j = img.height - 1 - r;  // image row 0 is the top of the map
    for (int i = 0; i < img.width; ++i) {
      const double v = img.pixels[static_cast<std::size_t>(r) * img.width + i];
      const double p = yaml.negate ? v / m : (m - v) / m;
      cells[static_cast<std::size_t>(j) * img.width + i] = probability_to_cell(p);
    }
  }
  try {
    return ProbabilityGrid(yaml.resolution, yaml.origin, img.width, img.height, std::move(cells));
  } catch (const std::invalid_argument& e) {
    fail(name, e.what());
  }
}

ProbabilityGrid load_map(const std::filesystem::path& yaml_path) {
  const MapYaml yaml = parse_map_yaml(read_file(yaml_path), yaml_path.string());
  std::filesystem::path img_path = yaml.image;
  if (img_path.is_relative()) img_path = yaml_path.parent_path() / img_path;
  return map_from_pgm(yaml, read_pgm(img_path), yaml_path.string());
}

void save_map(const ProbabilityGrid& grid, const std::filesystem::path& yaml_path) {
  std::filesystem::path pgm_path = yaml_path;
  pgm_path.replace_extension(".pgm");
  {
    std::ofstream out(pgm_path, std::ios::binary);
    out << "P5\n" << grid.width() << " " << grid.height() << "\n255\n";
    std::vector<char> row(static_cast<std::size_t>(grid.width()));
    for (int j = grid.height() - 1; j >= 0; --j) {  // top row first
      for (int i = 0; i < grid.width(); ++i) row[i] = static_cast<char>(255 - grid.raw({i, j}));
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
    if (!out) fail(pgm_path.string(), "cannot write");
  }
  std::ofstream out(yaml_path);
  out.precision(17);
  out << "image: " << pgm_path.filename().string()
      << "\nmode: scale\nresolution: " << grid.resolution() << "\norigin: [" << grid.origin().x()
      << ", " << grid.origin().y()
      << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!out) fail(yaml_path.string(), "cannot write");
}

}  // namespace nlocsm::io
