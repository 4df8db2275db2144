// Validation of YAML against a schema tree: types, ranges, choices, unknown and missing keys,
// every default filled in (the resolved map, in schema order). The resolved tree holds
// copies of the input's scalars, never the input's nodes: yaml-cpp merges the memory of a
// node's whole document into every tree it is put in, which made loading quadratic.
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "schema.hpp"

namespace baleka::schema {

// The file's text, refused past a size no scenario needs (so /dev/zero or a stray data file
// is an error at once, not a machine's memory).
std::string read_bounded(const std::string& path) {
  return read_bounded(path, kMaxScenarioBytes, "(file)",
                      "not a scenario (a scenario file is a few kilobytes)");
}

std::string read_bounded(const std::string& path, std::size_t limit, const std::string& key,
                         const std::string& what) {
  std::error_code ec;  // a directory opens, and reads as nothing: an empty file, it said
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path, 0, key, "a directory, not a file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ScenarioError(path, 0, key, "cannot open the file");
  // In 64 KiB pieces up to one byte past the limit (a few-kB file costs a few kB).
  std::string text;
  char buf[1 << 16];
  while (text.size() <= limit && f.read(buf, sizeof buf).gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(f.gcount()));
    if (!f) break;
  }
  if (text.size() > limit)
    throw ScenarioError(path, 0, key, "over " + std::to_string(limit >> 20) + " MiB: " + what);
  if (text.find('\0') != std::string::npos)
    throw ScenarioError(path, 0, key, "holds NUL bytes: not a text file");
  return text;
}

namespace {
// Counts what YAML aliases add to a document: an alias of a node stands for all of that node's
// nodes, so aliases of aliases multiply (a few hundred bytes can stand for millions).
class AliasCount : public YAML::EventHandler {
 public:
  AliasCount(const std::string& path, std::size_t limit) : path_(path), limit_(limit) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t a) override { leaf(a); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t a,
                const std::string&) override {
    leaf(a);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    // An alias inside the node it names makes a cycle, which no reader comes out of.
    for (const auto& o : open_)
      if (o.first == a && a != YAML::NullAnchor)
        throw ScenarioError(path_, m.line + 1, "(yaml)",
                            "a YAML alias inside the node it names (a cycle): write the "
                            "values out");
    const std::size_t n = a < size_.size() ? size_[a] : 1;
    added_ += n;
    if (added_ > limit_)
      throw ScenarioError(path_, m.line + 1, "(yaml)",
                          "YAML aliases here stand for over " + std::to_string(limit_) +
                              " nodes (aliases of aliases multiply): write the values out");
    add(n);
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    open_.push_back({a, 1});
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    open_.push_back({a, 1});
  }
  void OnMapEnd() override { close(); }

 private:
  void leaf(YAML::anchor_t a) {
    record(a, 1);
    add(1);
  }
  void add(std::size_t n) {
    if (!open_.empty()) open_.back().second += n;
  }
  void record(YAML::anchor_t a, std::size_t n) {
    if (a == YAML::NullAnchor) return;
    if (size_.size() <= a) size_.resize(a + 1, 1);
    size_[a] = n;
  }
  void close() {
    const auto [a, n] = open_.back();
    open_.pop_back();
    record(a, n);
    add(n);
  }
  std::string path_;
  std::size_t limit_, added_ = 0;
  std::vector<std::pair<YAML::anchor_t, std::size_t>> open_;
  std::vector<std::size_t> size_;
};
}  // namespace

bool is_output_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." &&
         s.find_first_not_of(
             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.+") ==
             std::string::npos;
}

std::string output_name_rule(const std::string& got) {
  return "must be one word of letters, digits, '_', '-', '.' or '+' (it names the output "
         "directory), got '" +
         got + "'";
}

YAML::Node load_document(const std::string& text, const std::string& path) {
  try {
    std::stringstream in(text);
    YAML::Parser parser(in);
    AliasCount count(path, kMaxAliasNodes);
    parser.HandleNextDocument(count);
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    // yaml-cpp reports its nesting limit as "bad file".
    throw ScenarioError(path, e.mark.line + 1, "(yaml)",
                        e.msg == YAML::ErrorMsg::BAD_FILE
                            ? "nested deeper than the YAML reader goes (brackets or indents)"
                            : "not valid YAML: " + e.msg);
  }
}

namespace {
// The document structure of a file's text, by its lines: whether any line holds more than a
// comment, whether the first document has content (more than markers and directives), and the line
// (1-based) where a second YAML document starts, or 0 (a "---" line once the first document has
// content, or content after a "..." line). Found here rather than by YAML::LoadAll, which in
// yaml-cpp 0.7 loops for ever, filling memory, on some invalid inputs (a lone ",":
// jbeder/yaml-cpp#1040, fixed after 0.7).
struct DocumentLines {
  bool any_text = false, content = false;
  int second_document = 0;
};

DocumentLines document_lines(const std::string& text) {
  DocumentLines d;
  bool& content = d.content;
  bool ended = false;
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto marker = [&](const char* m) {
      return line.compare(0, 3, m) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t');
    };
    const std::size_t first = line.find_first_not_of(" \t");
    const bool blank = first == std::string::npos || line[first] == '#';
    if (!blank) d.any_text = true;
    if (marker("---")) {
      if (content || ended) {
        d.second_document = n;
        return d;
      }
      const std::size_t rest = line.find_first_not_of(" \t", 3);
      if (rest != std::string::npos && line[rest] != '#') content = true;
    } else if (marker("...")) {
      ended = true;
    } else if (!blank && !(line[0] == '%' && !content)) {
      if (ended) {
        d.second_document = n;
        return d;
      }
      content = true;
    }
  }
  return d;
}
}  // namespace

YAML::Node load_map_document(const std::string& text, const std::string& path,
                             const std::string& what) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ScenarioError(path, 1, "(file)", "the file is empty");
  const DocumentLines doc = document_lines(text);
  if (doc.second_document)
    throw ScenarioError(path, doc.second_document, "(yaml)",
                        "a second YAML document: " + what + " is one document (remove the '---')");
  const YAML::Node root = load_document(text, path);
  // Nothing but comments, directives or a marker is an empty file; anything else yaml-cpp
  // could not read.
  if (!root.IsDefined() || root.IsNull())
    throw doc.content
        ? ScenarioError(path, 1, "(yaml)", "not valid YAML: no document could be read")
        : ScenarioError(path, 1, "(file)", "the file is empty");
  if (!root.IsMap())
    throw ScenarioError(path, root.Mark().is_null() ? 1 : root.Mark().line + 1, "(top)",
                        "expected a map of keys (" + what + "), not YAML of another shape");
  return root;
}

namespace {
// A default's node, parsed once per text (parsing it for every list item was most of the
// loading time of a long event list).
YAML::Node default_node(const std::string& text) {
  thread_local std::map<std::string, YAML::Node> cache;
  auto it = cache.find(text);
  if (it == cache.end()) it = cache.emplace(text, YAML::Load(text)).first;
  return YAML::Clone(it->second);
}
}  // namespace

bool as_number(const YAML::Node& n, double* v) {
  if (!n.IsScalar()) return false;
  try {
    *v = n.as<double>();
    return std::isfinite(*v);
  } catch (const YAML::Exception&) {
    return false;
  }
}

YAML::Node resolve_value(const YAML::Node& n, const Field& f, const std::string& path,
                         const Ctx& ctx) {
  switch (f.kind) {
    case Kind::number: {
      double v;
      if (!as_number(n, &v))
        ctx.fail(n, path,
                 "expected a number, got '" +
                     (n.IsScalar() ? n.Scalar() : "a " + std::string(n.IsMap() ? "map" : "list")) +
                     "'");
      if (v < f.lo || v > f.hi || (f.lo_open && v == f.lo)) {
        std::ostringstream os;
        os << "out of range: " << v << " not in " << (f.lo_open ? "(" : "[") << f.lo << ", " << f.hi
           << "]" << (f.unit.empty() ? "" : " " + f.unit);
        ctx.fail(n, path, os.str());
      }
      return YAML::Clone(n);
    }
    case Kind::integer: {
      double v;
      if (!as_number(n, &v) || v != std::floor(v)) ctx.fail(n, path, "expected a whole number");
      if (v < f.lo || v > f.hi) ctx.fail(n, path, "out of range");
      return YAML::Clone(n);
    }
    case Kind::boolean:
      try {
        if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
        (void)n.as<bool>();
      } catch (const YAML::Exception&) {
        ctx.fail(n, path, "expected true or false");
      }
      return YAML::Clone(n);
    case Kind::string:
      if (!n.IsScalar()) ctx.fail(n, path, "expected a string");
      return YAML::Clone(n);
    case Kind::choice: {
      if (!n.IsScalar() ||
          std::find(f.choices.begin(), f.choices.end(), n.Scalar()) == f.choices.end()) {
        std::string c;
        for (const auto& x : f.choices) c += (c.empty() ? "" : ", ") + x;
        ctx.fail(n, path,
                 "expected one of " + c + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : ""));
      }
      return YAML::Clone(n);
    }
    case Kind::map:
      return resolve_map(n, f.children, path, ctx);
    case Kind::list: {
      YAML::Node out(YAML::NodeType::Sequence);
      if (n.IsNull()) return out;
      if (f.scalar_or_list && n.IsScalar()) return YAML::Clone(n);
      if (!n.IsSequence()) ctx.fail(n, path, "expected a list");
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string p = path + "." + std::to_string(i);
        if (f.children.empty()) {
          if (!n[i].IsScalar()) ctx.fail(n[i], p, "expected a name");
          out.push_back(YAML::Clone(n[i]));
        } else {
          out.push_back(resolve_map(n[i], f.children, p, ctx));
        }
      }
      return out;
    }
    case Kind::numbermap: {
      YAML::Node out(YAML::NodeType::Map);
      if (n.IsNull()) return out;
      if (!n.IsMap()) ctx.fail(n, path, "expected a map of key: value");
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string k = it->first.as<std::string>();
        if (!it->second.IsScalar()) ctx.fail(it->second, join(path, k), "expected a value");
        out[k] = YAML::Clone(it->second);
      }
      return out;
    }
    case Kind::expectmap: {
      YAML::Node out(YAML::NodeType::Map);
      if (n.IsNull()) return out;
      if (!n.IsMap()) ctx.fail(n, path, "expected a map of metric: bound");
      static const std::vector<Field> bound = {
          num("value", "", -1e12, 1e12, "", ""), num("tol_pct", "", 0, 1000, "%", ""),
          num("tol_abs", "", 0, 1e12, "", ""), num("min", "", -1e12, 1e12, "", ""),
          num("max", "", -1e12, 1e12, "", "")};
      for (auto it = n.begin(); it != n.end(); ++it) {
        const std::string k = it->first.as<std::string>();
        const std::string p = join(path, k);
        if (!find_metric(k)) ctx.fail(it->first, p, "unknown metric (see docs/scenarios.md)");
        YAML::Node b = resolve_map(it->second, bound, p, ctx);
        const bool has_v = b["value"].IsDefined(),
                   has_r = b["min"].IsDefined() || b["max"].IsDefined();
        if (has_v == has_r)
          ctx.fail(it->second, p, "give either value with tol_pct/tol_abs, or min/max");
        if (has_r && !(b["min"].IsDefined() && b["max"].IsDefined()))
          ctx.fail(it->second, p, "a range needs both min and max");
        if (has_r && b["min"].as<double>() > b["max"].as<double>())
          ctx.fail(it->second, p,
                   "min " + b["min"].Scalar() + " exceeds max " + b["max"].Scalar() +
                       ": no value could pass");
        if (has_v && !b["tol_pct"].IsDefined() && !b["tol_abs"].IsDefined())
          ctx.fail(it->second, p, "a value needs tol_pct or tol_abs");
        out[k] = b;
      }
      return out;
    }
  }
  return n;
}

YAML::Node resolve_map(const YAML::Node& in, const std::vector<Field>& fields,
                       const std::string& path, const Ctx& ctx) {
  YAML::Node out(YAML::NodeType::Map);
  if (in.IsDefined() && !in.IsNull() && !in.IsMap())
    ctx.fail(in, path.empty() ? "(top)" : path, "expected a map");
  if (in.IsMap()) {
    for (auto it = in.begin(); it != in.end(); ++it) {
      if (!it->first.IsScalar())
        ctx.fail(it->first, path.empty() ? "(top)" : path, "a key must be a name");
      const std::string k = it->first.Scalar();
      if (std::none_of(fields.begin(), fields.end(), [&](const Field& f) { return f.key == k; })) {
        std::string known;
        for (const auto& f : fields) known += (known.empty() ? "" : ", ") + f.key;
        ctx.fail(it->first, join(path, k), "unknown key (known here: " + known + ")");
      }
    }
  }
  for (const Field& f : fields) {
    const std::string p = join(path, f.key);
    const YAML::Node v = in.IsMap() ? in[f.key] : YAML::Node();
    if (v.IsDefined() && !(v.IsNull() && f.kind != Kind::map && f.kind != Kind::list &&
                           f.kind != Kind::numbermap && f.kind != Kind::expectmap)) {
      out[f.key] = resolve_value(v, f, p, ctx);
    } else if (v.IsDefined() && v.IsNull() && f.required) {
      ctx.fail(v, p, "missing value");
    } else if (f.required) {
      ctx.fail(in, p, "missing (required)");
    } else if (f.kind == Kind::map && f.omit_if_absent) {
      // Absent, and written only when given.
    } else if (f.kind == Kind::map) {
      out[f.key] = resolve_map(YAML::Node(), f.children, p, ctx);
    } else if (f.kind == Kind::list) {
      out[f.key] = YAML::Node(YAML::NodeType::Sequence);
    } else if (f.kind == Kind::numbermap || f.kind == Kind::expectmap) {
      out[f.key] = YAML::Node(YAML::NodeType::Map);
    } else if (!f.def.empty()) {
      out[f.key] = default_node(f.def);
    }
  }
  return out;
}

}  // namespace baleka::schema
