// Internal to the scenario loader: the schema tree the YAML is validated against (built from
// the key registry and the list readers' item schemas), and the error context that names
// file, line and key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "baleka/base/number_text.hpp"
#include "baleka/scenario/scenario.hpp"

namespace baleka::schema {

enum class Kind { number, integer, boolean, string, choice, map, list, numbermap, expectmap };

struct Field {
  std::string key;
  Kind kind;
  std::string def;  // default as YAML text; "" = optional, no default (omitted if absent)
  double lo = -1e300, hi = 1e300;
  bool lo_open = false;
  std::string unit;
  std::string doc;
  std::vector<std::string> choices{};
  std::vector<Field> children{};  // map fields, or list item fields
  bool required = false;
  bool omit_if_absent = false;  // a map written only when given (its required keys then apply)
  bool scalar_or_list = false;  // a list of names that may also be one name
};

Field num(const std::string& k, const std::string& def, double lo, double hi,
          const std::string& unit, const std::string& doc, bool lo_open = false);
Field boolean(const std::string& k, const std::string& def, const std::string& doc);
Field str(const std::string& k, const std::string& def, const std::string& doc);
Field choice(const std::string& k, const std::string& def, std::vector<std::string> c,
             const std::string& doc);
Field group(const std::string& k, std::vector<Field> ch, const std::string& doc);
Field list(const std::string& k, std::vector<Field> item, const std::string& doc);

// The whole tree: the registry's scalar keys and the list-valued keys, in file order.
const std::vector<Field>& tree();

// The list-valued keys' item schemas (their readers live beside them).
Field phases_field();
Field transitions_field();
Field events_field();
Field expect_field();
Field perturbations_field();

// Where an error is: the file and line of a node, or --set for an overridden key.
struct Ctx {
  std::string file;
  std::set<std::string> overridden;  // keys given with --set
  bool unlined = false;              // errors name the file alone (an input, not a file's line)
  bool from_set(const std::string& key) const;
  int line(const YAML::Node& n) const;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& msg) const;
};

// A resolved (validated) node's value.
inline double D(const YAML::Node& n) {
  return n.as<double>();
}
inline bool B(const YAML::Node& n) {
  return n.as<bool>();
}
inline std::string S(const YAML::Node& n) {
  return n.as<std::string>();
}

// A scenario or sweep file's text; refused (ScenarioError) past 1 MiB or with NUL bytes, so
// /dev/zero or a stray data file is an error at once, not a machine's memory.
constexpr std::size_t kMaxScenarioBytes = 1 << 20;
std::string read_bounded(const std::string& path);
// The same with another bound, for files that are not written by hand (`what`: their kind).
std::string read_bounded(const std::string& path, std::size_t limit, const std::string& key,
                         const std::string& what);

// f() with a YAML exception (a shape the schema did not foresee, say a map where a name should
// be) or a file-system one (a path it names that the system refuses) turned into the file's
// ScenarioError: a bad file is never another exception.
template <class F>
auto file_errors(const std::string& path, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const YAML::Exception& e) {
    throw ScenarioError(path, e.mark.is_null() ? 0 : e.mark.line + 1, "(yaml)", e.msg);
  } catch (const std::filesystem::filesystem_error& e) {
    throw ScenarioError(path, 0, "(file)", e.what());
  }
}

// A YAML document's text parsed, as ScenarioError (file, line) when it is not YAML, is nested
// past the reader's limit, or holds aliases that stand for more than kMaxAliasNodes nodes in
// all (an alias of an alias multiplies: a few hundred bytes could stand for millions).
constexpr std::size_t kMaxAliasNodes = 10000;
YAML::Node load_document(const std::string& text, const std::string& path);
// A file's text as one YAML document that is a map of keys (load_document's limits), else a
// ScenarioError naming the file and line: empty (or nothing but comments and markers), a
// second document, not YAML, or YAML of another shape. `what` names the file's kind in the
// messages ("a scenario", "a fit file").
YAML::Node load_map_document(const std::string& text, const std::string& path,
                             const std::string& what);
// A calibration (a fit.yaml) by name or path, read: *file is where it was found; a missing
// file is a ScenarioError for `key`, a document that is not a map one naming its line.
YAML::Node load_fit_yaml(const std::string& name_or_path, const std::string& key,
                         std::string* file);

// A name that can name an output directory: one word of letters, digits and `_ - . +`, not
// `.` or `..` (so `name: ../../x` cannot write outside out/). The error text says so.
bool is_output_name(const std::string& s);
std::string output_name_rule(const std::string& got);

// A finite number in a scalar node.
bool as_number(const YAML::Node& n, double* v);
// Validates `in` against `fields` and returns the resolved map in schema order (every
// default filled in); an error names file, line and key through ctx.
YAML::Node resolve_map(const YAML::Node& in, const std::vector<Field>& fields,
                       const std::string& path, const Ctx& ctx);

// a.b, or b when a is empty.
std::string join(const std::string& a, const std::string& b);

// The phase-table reader (scenario_phases.cpp): the built-in tables written out as YAML,
// and a resolved controller block read back into a table.
void write_table(const PhaseTable& t, YAML::Node ctl);
PhaseTable read_table(const YAML::Node& ctl, const Ctx& ctx, const YAML::Node& src);

// Expectations and perturbations (scenario_expect.cpp) from their resolved blocks.
std::vector<Expectation> read_expectations(const YAML::Node& expect);
std::vector<Perturbation> read_perturbations(const YAML::Node& perturbations);

}  // namespace baleka::schema
