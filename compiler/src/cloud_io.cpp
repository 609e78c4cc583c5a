// Point-cloud readers. PCL 1.13's loadPCDFile refuses the WIDTH 0 / HEIGHT 0 header that
// LiDAR-SLAM tools write, so PCD is read here, with the same field model as PCL (FIELDS,
// SIZE, TYPE, COUNT; ascii, binary and LZF binary_compressed data). A test checks the
// reader against PCL's on every file PCL accepts.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "planemap/compiler/cloud_io.hpp"

namespace planemap::compiler {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

Status bad(const std::string& path, const std::string& why) { return Status(StatusCode::kBadFormat, path + ": " + why); }

/// a * b, false when it does not fit in a size_t (header counts are checked with this before
/// anything is sized from them).
bool mulFits(std::size_t a, std::size_t b, std::size_t* out) { return !__builtin_mul_overflow(a, b, out); }

/// Fewest bytes an ascii point of `values` numbers can take: one digit each and a separator
/// between them ("1 2 3").
std::size_t minAsciiBytes(std::size_t values) { return std::max<std::size_t>(1, 2 * values - 1); }

/// Refuses a point count the data bytes cannot hold, before memory is reserved for it.
Status checkCount(const std::string& path, const char* what, std::size_t count, std::size_t bytes_per_point,
                  std::size_t available) {
  std::size_t need = 0;
  if (!mulFits(count, bytes_per_point, &need) || need > available) {
    return bad(path, std::string(what) + " is truncated: the header says " + std::to_string(count) +
                         " points of at least " + std::to_string(bytes_per_point) + " bytes, the file has " +
                         std::to_string(available) + " bytes of data");
  }
  return Status::Ok();
}

/// Reads one scalar of the given PCD/PLY type from raw bytes as double.
double readScalar(const unsigned char* p, char type, int size, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, static_cast<std::size_t>(size));
  if (swap) std::reverse(b, b + size);
  switch (type) {
    case 'F':
      if (size == 4) { float v; std::memcpy(&v, b, 4); return v; }
      if (size == 8) { double v; std::memcpy(&v, b, 8); return v; }
      break;
    case 'I':
      if (size == 1) { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      if (size == 2) { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      if (size == 4) { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      if (size == 8) { std::int64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      break;
    case 'U':
      if (size == 1) return b[0];
      if (size == 2) { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      if (size == 4) { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      if (size == 8) { std::uint64_t v; std::memcpy(&v, b, 8); return static_cast<double>(v); }
      break;
  }
  return std::nan("");
}

/// LZF decompression (the format PCL uses for binary_compressed).
bool lzfDecompress(const unsigned char* in, std::size_t in_len, unsigned char* out, std::size_t out_len) {
  std::size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (ip + len > in_len || op + len > out_len) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // back reference
      std::size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_len) return false;
        len += in[ip++];
      }
      len += 2;
      if (ip >= in_len) return false;
      const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      if (back > op || op + len > out_len) return false;
      for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == out_len;
}

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  ///< byte offset within a point (binary) or value index (ascii)
};

void addPoint(double x, double y, double z, PointCloud* cloud, CloudLoadStats* stats) {
  ++stats->points_read;
  // Finite as stored: a value beyond float's range (1e81 in a text file) becomes infinite
  // (found by fuzz_cloud_reader).
  const Point3f p(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (!p.allFinite()) {
    ++stats->non_finite_dropped;
    return;
  }
  cloud->points.push_back(p);
}

Status readPcd(const std::string& path, const std::string& bytes, PointCloud* cloud, CloudLoadStats* stats) {
  std::vector<Field> fields;
  long width = -1, height = -1, points = -1;
  std::string data_kind;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) return bad(path, "PCD header has no DATA line");
    std::string line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    key = lower(key);
    std::vector<std::string> vals;
    for (std::string v; ls >> v;) vals.push_back(v);
    if (key == "version" || key == "viewpoint") continue;
    if (key == "fields") {
      fields.clear();
      for (const std::string& v : vals) fields.push_back(Field{v});
    } else if (key == "size" || key == "type" || key == "count") {
      if (vals.size() != fields.size()) return bad(path, "PCD " + key + " line does not match FIELDS");
      for (std::size_t i = 0; i < vals.size(); ++i) {
        try {
          if (key == "size") fields[i].size = std::stoi(vals[i]);
          else if (key == "count") fields[i].count = std::stoi(vals[i]);
          else fields[i].type = static_cast<char>(std::toupper(static_cast<unsigned char>(vals[i].at(0))));
        } catch (const std::exception&) {
          return bad(path, "PCD " + key + " value '" + vals[i] + "' is not valid");
        }
      }
    } else if (key == "width" || key == "height" || key == "points") {
      long v = 0;
      try {
        v = vals.empty() ? -1 : std::stol(vals[0]);
      } catch (const std::exception&) {
        return bad(path, "PCD " + key + " is not a number");
      }
      (key == "width" ? width : key == "height" ? height : points) = v;
    } else if (key == "data") {
      data_kind = vals.empty() ? "" : lower(vals[0]);
      break;
    } else {
      return bad(path, "PCD header has an unknown line '" + line + "'");
    }
  }
  if (data_kind.empty()) return bad(path, "PCD header has no DATA line");
  if (fields.empty()) return bad(path, "PCD header has no FIELDS");
  // WIDTH 0 / HEIGHT 0 with a correct POINTS line is common: trust POINTS then. Otherwise
  // WIDTH x HEIGHT, computed without overflow, must agree with POINTS.
  long wh = -1;
  if (width >= 0 && height >= 0 && __builtin_mul_overflow(width, height, &wh)) {
    return bad(path, "PCD WIDTH x HEIGHT (" + std::to_string(width) + " x " + std::to_string(height) + ") overflows");
  }
  if (points >= 0 && wh > 0 && wh != points) {
    return bad(path, "PCD POINTS " + std::to_string(points) + " disagrees with WIDTH x HEIGHT = " + std::to_string(wh));
  }
  const long n = points >= 0 ? points : wh;
  if (n < 0) return bad(path, "PCD header gives neither POINTS nor WIDTH and HEIGHT");
  std::size_t step = 0;
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Field& f = fields[i];
    if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8) return bad(path, "PCD field '" + f.name + "' has size " + std::to_string(f.size));
    if (f.type != 'F' && f.type != 'I' && f.type != 'U') return bad(path, "PCD field '" + f.name + "' has unknown TYPE");
    if (f.count < 1) return bad(path, "PCD field '" + f.name + "' has COUNT < 1");
    if ((f.name == "x" || f.name == "y" || f.name == "z") && f.count != 1) {
      return bad(path, "PCD field '" + f.name + "' has COUNT " + std::to_string(f.count) + " (x, y and z must have COUNT 1)");
    }
    std::size_t field_bytes = 0;
    if (!mulFits(static_cast<std::size_t>(f.size), static_cast<std::size_t>(f.count), &field_bytes) ||
        field_bytes > (1u << 20) || step + field_bytes > (1u << 20)) {
      return bad(path, "PCD field '" + f.name + "' makes a point larger than 1 MiB (SIZE x COUNT)");
    }
    f.offset = step;
    step += field_bytes;
    if (f.name == "x") ix = static_cast<int>(i);
    if (f.name == "y") iy = static_cast<int>(i);
    if (f.name == "z") iz = static_cast<int>(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) return bad(path, "PCD has no x, y and z fields");
  const Field& fx = fields[static_cast<std::size_t>(ix)];
  const Field& fy = fields[static_cast<std::size_t>(iy)];
  const Field& fz = fields[static_cast<std::size_t>(iz)];
  const std::size_t count = static_cast<std::size_t>(n);
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;
  const std::size_t available = bytes.size() - pos;
  std::size_t values = 0;
  for (const Field& f : fields) values += static_cast<std::size_t>(f.count);
  if (data_kind == "ascii" || data_kind == "binary") {
    const Status fits = checkCount(path, "PCD", count, data_kind == "ascii" ? minAsciiBytes(values) : step, available);
    if (!fits.ok()) return fits;
    cloud->points.reserve(cloud->points.size() + count);
  }

  if (data_kind == "ascii") {
    std::vector<std::size_t> value_index(fields.size());
    std::size_t values_per_point = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      value_index[i] = values_per_point;
      values_per_point += static_cast<std::size_t>(fields[i].count);
    }
    const char* p = reinterpret_cast<const char*>(data);
    const char* end = p + available;
    std::vector<double> vals(values_per_point);
    std::size_t read = 0;
    while (read < count && p < end) {
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!eol) eol = end;
      std::size_t k = 0;
      const char* q = p;
      while (k < values_per_point && q < eol) {
        while (q < eol && std::isspace(static_cast<unsigned char>(*q))) ++q;
        if (q >= eol) break;
        char* next = nullptr;
        vals[k++] = std::strtod(q, &next);
        if (next == q) {  // "nan" is parsed by strtod; anything else is an error
          return bad(path, "PCD ascii line " + std::to_string(read + 1) + " has a value that is not a number");
        }
        q = next;
      }
      p = eol + 1;
      if (k == 0) continue;  // blank line
      if (k < values_per_point) return bad(path, "PCD ascii point " + std::to_string(read + 1) + " has too few values (truncated?)");
      addPoint(vals[value_index[static_cast<std::size_t>(ix)]], vals[value_index[static_cast<std::size_t>(iy)]],
               vals[value_index[static_cast<std::size_t>(iz)]], cloud, stats);
      ++read;
    }
    if (read < count) return bad(path, "PCD is truncated: header says " + std::to_string(count) + " points, file has " + std::to_string(read));
    return Status::Ok();
  }
  if (data_kind == "binary") {
    for (std::size_t i = 0; i < count; ++i) {
      const unsigned char* pt = data + i * step;
      addPoint(readScalar(pt + fx.offset, fx.type, fx.size, false), readScalar(pt + fy.offset, fy.type, fy.size, false),
               readScalar(pt + fz.offset, fz.type, fz.size, false), cloud, stats);
    }
    return Status::Ok();
  }
  if (data_kind == "binary_compressed") {
    if (available < 8) return bad(path, "PCD is truncated: no compressed block");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, data, 4);
    std::memcpy(&uncompressed, data + 4, 4);
    if (available - 8 < compressed) return bad(path, "PCD is truncated: compressed block needs " + std::to_string(compressed) + " bytes");
    std::size_t expected = 0;
    if (!mulFits(count, step, &expected) || uncompressed != expected) {
      return bad(path, "PCD compressed block size does not match POINTS");
    }
    // LZF expands at most ~90:1 (a 3-byte back reference copies 264 bytes).
    if (static_cast<double>(uncompressed) > 100.0 * static_cast<double>(compressed) + 1024.0) {
      return bad(path, "PCD compressed block of " + std::to_string(compressed) + " bytes cannot hold " +
                           std::to_string(uncompressed) + " bytes");
    }
    cloud->points.reserve(cloud->points.size() + count);
    std::vector<unsigned char> raw(uncompressed);
    if (uncompressed > 0 && !lzfDecompress(data + 8, compressed, raw.data(), raw.size())) {
      return bad(path, "PCD compressed data is corrupt");
    }
    // Field-major layout: all values of field 0, then of field 1, ...
    auto column = [&](const Field& f) { return raw.data() + f.offset * count; };
    const unsigned char* cx = column(fx);
    const unsigned char* cy = column(fy);
    const unsigned char* cz = column(fz);
    for (std::size_t i = 0; i < count; ++i) {
      addPoint(readScalar(cx + i * static_cast<std::size_t>(fx.size * fx.count), fx.type, fx.size, false),
               readScalar(cy + i * static_cast<std::size_t>(fy.size * fy.count), fy.type, fy.size, false),
               readScalar(cz + i * static_cast<std::size_t>(fz.size * fz.count), fz.type, fz.size, false), cloud, stats);
    }
    return Status::Ok();
  }
  return bad(path, "PCD DATA '" + data_kind + "' is not ascii, binary or binary_compressed");
}

bool plyType(const std::string& t, char* type, int* size) {
  static const struct { const char* name; char type; int size; } kTypes[] = {
      {"char", 'I', 1}, {"int8", 'I', 1}, {"uchar", 'U', 1}, {"uint8", 'U', 1}, {"short", 'I', 2}, {"int16", 'I', 2},
      {"ushort", 'U', 2}, {"uint16", 'U', 2}, {"int", 'I', 4}, {"int32", 'I', 4}, {"uint", 'U', 4}, {"uint32", 'U', 4},
      {"float", 'F', 4}, {"float32", 'F', 4}, {"double", 'F', 8}, {"float64", 'F', 8}};
  for (const auto& k : kTypes) {
    if (t == k.name) {
      *type = k.type;
      *size = k.size;
      return true;
    }
  }
  return false;
}

Status readPly(const std::string& path, const std::string& bytes, PointCloud* cloud, CloudLoadStats* stats) {
  if (bytes.compare(0, 3, "ply") != 0) return bad(path, "not a PLY file (no 'ply' magic)");
  std::string format;
  struct Element {
    std::string name;
    std::size_t count = 0;
    std::vector<Field> props;
    bool has_list = false;
  };
  std::vector<Element> elements;
  std::size_t pos = 0;
  bool header_done = false;
  while (pos < bytes.size()) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      Element e;
      long c = -1;
      ls >> e.name >> c;
      if (c < 0) return bad(path, "PLY element line '" + line + "' has no count");
      std::string extra;
      if (ls >> extra) return bad(path, "PLY element line '" + line + "' has more than a name and a count");
      e.count = static_cast<std::size_t>(c);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) return bad(path, "PLY property before any element");
      std::string t;
      ls >> t;
      Field f;
      if (t == "list") {
        elements.back().has_list = true;
        continue;
      }
      ls >> f.name;
      if (!plyType(t, &f.type, &f.size)) return bad(path, "PLY property type '" + t + "' is unknown");
      elements.back().props.push_back(f);
    } else if (key == "end_header") {
      header_done = true;
      break;
    }
  }
  if (!header_done) return bad(path, "PLY header has no end_header");
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
    return bad(path, "PLY format '" + format + "' is not supported");
  }
  if (elements.empty() || elements[0].name != "vertex") return bad(path, "PLY has no vertex element first");
  Element& v = elements[0];
  if (v.has_list) return bad(path, "PLY vertex element has a list property (not supported)");
  int ix = -1, iy = -1, iz = -1;
  std::size_t step = 0;
  for (std::size_t i = 0; i < v.props.size(); ++i) {
    v.props[i].offset = step;
    step += static_cast<std::size_t>(v.props[i].size);
    if (v.props[i].name == "x") ix = static_cast<int>(i);
    if (v.props[i].name == "y") iy = static_cast<int>(i);
    if (v.props[i].name == "z") iz = static_cast<int>(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) return bad(path, "PLY vertex element has no x, y and z");
  const std::size_t available = bytes.size() - pos;
  const Status fits = checkCount(path, "PLY", v.count, format == "ascii" ? minAsciiBytes(v.props.size()) : step, available);
  if (!fits.ok()) return fits;
  cloud->points.reserve(cloud->points.size() + v.count);
  if (format == "ascii") {
    std::istringstream in(bytes.substr(pos));
    std::vector<double> vals(v.props.size());
    std::string token;
    for (std::size_t i = 0; i < v.count; ++i) {
      for (double& d : vals) {
        if (!(in >> token)) return bad(path, "PLY is truncated: vertex " + std::to_string(i + 1) + " of " + std::to_string(v.count));
        char* end = nullptr;
        d = std::strtod(token.c_str(), &end);  // also reads nan and inf
        if (end == token.c_str()) return bad(path, "PLY vertex " + std::to_string(i + 1) + " has a value that is not a number");
      }
      addPoint(vals[static_cast<std::size_t>(ix)], vals[static_cast<std::size_t>(iy)], vals[static_cast<std::size_t>(iz)], cloud, stats);
    }
    return Status::Ok();
  }
  const bool swap = format == "binary_big_endian";
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + pos;
  const Field& fx = v.props[static_cast<std::size_t>(ix)];
  const Field& fy = v.props[static_cast<std::size_t>(iy)];
  const Field& fz = v.props[static_cast<std::size_t>(iz)];
  for (std::size_t i = 0; i < v.count; ++i) {
    const unsigned char* p = data + i * step;
    addPoint(readScalar(p + fx.offset, fx.type, fx.size, swap), readScalar(p + fy.offset, fy.type, fy.size, swap),
             readScalar(p + fz.offset, fz.type, fz.size, swap), cloud, stats);
  }
  return Status::Ok();
}

Status readXyz(const std::string& path, const std::string& bytes, PointCloud* cloud, CloudLoadStats* stats) {
  std::istringstream in(bytes);
  std::string line;
  std::size_t line_no = 0, read = 0;
  while (std::getline(in, line)) {
    ++line_no;
    for (char& c : line) {
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    }
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#' || line[first] == '/') continue;
    const char* p = line.c_str();
    double xyz[3];
    int k = 0;
    for (; k < 3; ++k) {
      char* next = nullptr;
      xyz[k] = std::strtod(p, &next);
      if (next == p) break;
      p = next;
    }
    if (k < 3) {
      if (read == 0 && line_no == 1) continue;  // a header row such as "x,y,z"
      return bad(path, "line " + std::to_string(line_no) + " does not start with three numbers");
    }
    addPoint(xyz[0], xyz[1], xyz[2], cloud, stats);
    ++read;
  }
  return Status::Ok();
}

}  // namespace

Status loadCloudFile(const std::string& path, PointCloud* cloud, CloudLoadStats* stats) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status(StatusCode::kNotFound, path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) return Status(StatusCode::kIoError, path + ": is a folder, not a cloud file");
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext != ".pcd" && ext != ".ply" && ext != ".xyz" && ext != ".txt" && ext != ".csv") {
    return Status(StatusCode::kInvalidArgument,
                  path + ": unknown cloud extension '" + ext + "' (use .pcd, .ply, .xyz, .txt or .csv)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kIoError, path + ": cannot be read");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  stats->sha256.push_back(sha256Hex(bytes));
  const std::size_t before = cloud->points.size();
  Status s = ext == ".pcd" ? readPcd(path, bytes, cloud, stats)
             : ext == ".ply" ? readPly(path, bytes, cloud, stats)
                             : readXyz(path, bytes, cloud, stats);
  if (!s.ok()) {
    cloud->points.resize(before);
    return s;
  }
  return Status::Ok();
}

Status checkOutputNotInput(const std::vector<std::string>& inputs, const std::string& output) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool output_exists = fs::exists(output, ec);
  const fs::path out_canonical = fs::weakly_canonical(output, ec);
  for (const std::string& in : inputs) {
    std::error_code e1, e2;
    const bool same = (output_exists && fs::equivalent(in, output, e1)) ||
                      (!out_canonical.empty() && fs::weakly_canonical(in, e2) == out_canonical);
    if (same) {
      return Status(StatusCode::kInvalidArgument,
                    "the output '" + output + "' is the input '" + in + "': refusing to overwrite an input cloud");
    }
  }
  return Status::Ok();
}

Status loadClouds(const std::vector<std::string>& paths, PointCloud* cloud, CloudLoadStats* stats) {
  if (paths.empty()) return Status(StatusCode::kInvalidArgument, "no input clouds given");
  for (const std::string& p : paths) {
    const Status s = loadCloudFile(p, cloud, stats);
    if (!s.ok()) return s;
  }
  if (cloud->points.empty()) {
    if (stats->points_read > 0) {
      return Status(StatusCode::kEmptyInput, "all " + std::to_string(stats->points_read) + " input points are NaN or infinite");
    }
    return Status(StatusCode::kEmptyInput, "the input clouds hold no points");
  }
  return Status::Ok();
}

}  // namespace planemap::compiler
