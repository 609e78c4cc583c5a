#include "planemap/common/map_layout.hpp"

#include <cctype>
#include <sstream>

namespace planemap {

extern const char* const kMapLayoutV1Text;  // generated from schemas/pmap_v1.layout

const char* toString(LayoutDtype dtype) {
  switch (dtype) {
    case LayoutDtype::kNone: return "-";
    case LayoutDtype::kString: return "string";
    case LayoutDtype::kInt32: return "int32";
    case LayoutDtype::kUint8: return "uint8";
    case LayoutDtype::kFloat32: return "float32";
    case LayoutDtype::kFloat64: return "float64";
  }
  return "?";
}

namespace {

bool parseDtype(const std::string& s, LayoutDtype* d) {
  for (LayoutDtype c : {LayoutDtype::kNone, LayoutDtype::kString, LayoutDtype::kInt32, LayoutDtype::kUint8,
                        LayoutDtype::kFloat32, LayoutDtype::kFloat64}) {
    if (s == toString(c)) {
      *d = c;
      return true;
    }
  }
  return false;
}

bool parseShape(const std::string& s, LayoutEntry* e) {
  if (s == "scalar" || s == "-") {
    e->scalar = true;
    return true;
  }
  if (s.size() < 3 || s.front() != '[' || s.back() != ']') return false;
  e->scalar = false;
  if (s[s.size() - 2] == ',') return false;
  std::stringstream ss(s.substr(1, s.size() - 2));
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    if (tok.empty()) return false;
    for (char c : tok) {
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    }
    e->shape.push_back(tok);
  }
  return !e->shape.empty();
}

}  // namespace

Status parseLayout(const std::string& text, std::vector<LayoutEntry>* entries) {
  entries->clear();
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string kind, path, dtype, shape, unit, frame;
    if (!(fields >> kind)) continue;
    auto bad = [&](const std::string& why) {
      return Status(StatusCode::kBadFormat, "layout line " + std::to_string(line_no) + ": " + why);
    };
    if (!(fields >> path >> dtype >> shape >> unit >> frame)) return bad("expected 6 columns");
    LayoutEntry e;
    e.line = line_no;
    if (kind == "attribute") e.kind = LayoutKind::kAttribute;
    else if (kind == "group") e.kind = LayoutKind::kGroup;
    else if (kind == "dataset") e.kind = LayoutKind::kDataset;
    else return bad("unknown kind '" + kind + "'");
    if (path.empty() || path.front() != '/') return bad("path must start with '/'");
    if (e.kind == LayoutKind::kAttribute) {
      const auto colon = path.find(':');
      if (colon == std::string::npos || colon + 1 == path.size()) return bad("attribute path needs ':name'");
      e.path = path.substr(0, colon);
      e.name = path.substr(colon + 1);
    } else {
      e.path = path;
    }
    if (!parseDtype(dtype, &e.dtype)) return bad("unknown dtype '" + dtype + "'");
    if ((e.kind == LayoutKind::kGroup) != (e.dtype == LayoutDtype::kNone)) {
      return bad("groups and only groups have dtype '-'");
    }
    if (!parseShape(shape, &e)) return bad("bad shape '" + shape + "'");
    e.unit = unit;
    e.frame = frame;
    std::string extra;
    if (fields >> extra) {
      if (extra != "optional") return bad("the seventh column may only be 'optional'");
      e.optional = true;
    }
    entries->push_back(e);
  }
  if (entries->empty()) return Status(StatusCode::kBadFormat, "layout has no entries");
  return Status::Ok();
}

const std::string& mapLayoutV1Text() {
  static const std::string text(kMapLayoutV1Text);
  return text;
}

const std::vector<LayoutEntry>& mapLayoutV1() {
  static const std::vector<LayoutEntry> layout = [] {
    std::vector<LayoutEntry> entries;
    const Status s = parseLayout(mapLayoutV1Text(), &entries);
    if (!s.ok()) throw Error(s);  // the shipped schema is malformed: a build defect
    return entries;
  }();
  return layout;
}

}  // namespace planemap
