#pragma once
/// Strict YAML configuration for plain structs.
///
/// A config struct has in-class defaults and lists its fields once, in a `Visit` template:
///
///   struct GoalCostConfig {
///     bool enabled = true;
///     double weight = 1.0;
///     template <class V> void Visit(V& v) {
///       v("enabled", enabled, "turn the term on or off");
///       v("weight", weight, "scale of the term");
///     }
///     void Validate() const { g2p::Require(weight >= 0, "weight must be >= 0"); }  // optional
///   };
///
/// The same list drives reading (ParseConfig / LoadConfig), writing (ToYaml / WriteConfig) and
/// JSON (ToJson). Supported field types: bool, integers, double, std::string, std::vector<T>,
/// std::array<T, N> and nested config structs. `v.Required("key", field)` marks a key that must
/// be present. Reading is strict: an unknown key, a repeated key, a value of the wrong type, a
/// missing required key or a failed Validate() throws g2p::Error naming the dotted key, the file
/// and the line (or the command-line override that set it). LoadConfig takes several files: a
/// base and overlays, merged key by key, each error naming the file that set the key.

#include <yaml-cpp/yaml.h>

#include <array>
#include <concepts>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "g2p/core/error.h"

namespace g2p {

namespace config_internal {

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

struct NullVisitor {
  template <class T>
  void operator()(const char*, T&, const char* = "") {}
  template <class T>
  void Required(const char*, T&, const char* = "") {}
};

template <class T>
concept ConfigStruct = std::is_class_v<T> && requires(T t, NullVisitor v) { t.Visit(v); };

template <class T>
concept HasValidate = requires(const T t) { t.Validate(); };

/// Where a key came from, for error messages.
struct Source {
  std::string file;                               // "" when there is no file
  std::map<std::string, std::string> layers;     // dotted key -> "file:line" of the overlay that set it
  std::map<std::string, std::string> overrides;  // dotted key -> "key=value" as typed
  std::string Where(const std::string& key, const YAML::Node& node) const;
  /// " (goal.weight from over.yaml:2, ...)" for the keys under `key` that overlays or overrides
  /// set; "" when none did (a section's Validate() failure names them beside the section).
  std::string SetWithin(const std::string& key) const;
};

std::string Join(const std::string& prefix, const std::string& key);
std::string TypeName(const YAML::Node& node);

class Reader {
 public:
  Reader(const YAML::Node& node, const Source& source, std::string prefix)
      : node_(node), source_(source), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* key, T& value, const char* = "") {
    Visit(key, value, false);
  }
  template <class T>
  void Required(const char* key, T& value, const char* = "") {
    Visit(key, value, true);
  }
  /// Throws on keys of the map that no field claimed.
  void CheckUnknown() const;

  template <class T>
  static void Decode(const YAML::Node& node, const Source& source, const std::string& path,
                     T& value) {
    if constexpr (ConfigStruct<T>) {
      if (node.IsNull()) return;  // "section:" with nothing keeps the defaults
      if (!node.IsMap())
        Fail("{}: key '{}' expects a map, got {}", source.Where(path, node), path,
             TypeName(node));
      Reader sub(node, source, path);
      value.Visit(sub);
      sub.CheckUnknown();
      if constexpr (HasValidate<T>) {
        try {
          value.Validate();
        } catch (const Error& e) {
          Fail("{}: invalid '{}': {}{}", source.Where(path, node), path, e.what(),
               source.SetWithin(path));
        }
      }
    } else if constexpr (IsVector<T>::value) {
      if (!node.IsSequence())
        Fail("{}: key '{}' expects a list, got {}", source.Where(path, node), path,
             TypeName(node));
      value.clear();
      value.resize(node.size());
      for (size_t i = 0; i < node.size(); ++i)
        Decode(node[i], source, path + "[" + std::to_string(i) + "]", value[i]);
    } else if constexpr (IsArray<T>::value) {
      if (!node.IsSequence() || node.size() != value.size())
        Fail("{}: key '{}' expects a list of {} values, got {}", source.Where(path, node), path,
             value.size(), node.IsSequence() ? std::to_string(node.size()) + " values"
                                             : TypeName(node));
      for (size_t i = 0; i < value.size(); ++i)
        Decode(node[i], source, path + "[" + std::to_string(i) + "]", value[i]);
    } else {
      DecodeScalar(node, source, path, value);
    }
  }

 private:
  template <class T>
  void Visit(const char* key, T& value, bool required) {
    seen_.insert(key);
    const std::string path = Join(prefix_, key);
    const YAML::Node child = node_[key];
    if (!child.IsDefined()) {
      if (required) Fail("{}: missing required key '{}'", source_.Where(prefix_, node_), path);
      return;
    }
    Decode(child, source_, path, value);
  }

  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           bool& value);
  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           std::string& value);
  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           double& value);
  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           float& value);
  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           int64_t& value);
  template <std::integral T>
  static void DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                           T& value) {
    int64_t wide = 0;
    DecodeScalar(node, source, path, wide);
    // (compared as unsigned only when positive: a negative value is in range of a signed T)
    if (wide < static_cast<int64_t>(std::numeric_limits<T>::min()) ||
        (wide > 0 &&
         static_cast<uint64_t>(wide) > static_cast<uint64_t>(std::numeric_limits<T>::max())))
      Fail("{}: key '{}' = {} is out of range", source.Where(path, node), path, wide);
    value = static_cast<T>(wide);
  }

  YAML::Node node_;
  const Source& source_;
  std::string prefix_;
  std::set<std::string> seen_;
};

class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, const T& value, const char* doc = "") {
    out_ << YAML::Key << key << YAML::Value;
    Emit(value);
    if (doc && *doc) out_ << YAML::Comment(doc);
  }
  template <class T>
  void Required(const char* key, const T& value, const char* doc = "") {
    (*this)(key, value, doc);
  }
  template <class T>
  void Emit(const T& value) {
    if constexpr (ConfigStruct<T>) {
      out_ << YAML::BeginMap;
      const_cast<T&>(value).Visit(*this);
      out_ << YAML::EndMap;
    } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (const auto& item : value) Emit(item);
      out_ << YAML::EndSeq;
    } else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
      out_ << YAML::Precision(17) << static_cast<double>(value);
    } else {
      out_ << value;
    }
  }

 private:
  YAML::Emitter& out_;
};

class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::ordered_json& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, const T& value, const char* = "") {
    out_[key] = Convert(value);
  }
  template <class T>
  void Required(const char* key, const T& value, const char* doc = "") {
    (*this)(key, value, doc);
  }
  template <class T>
  static nlohmann::ordered_json Convert(const T& value) {
    if constexpr (ConfigStruct<T>) {
      nlohmann::ordered_json j = nlohmann::ordered_json::object();
      JsonWriter w(j);
      const_cast<T&>(value).Visit(w);
      return j;
    } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
      nlohmann::ordered_json j = nlohmann::ordered_json::array();
      for (const auto& item : value) j.push_back(Convert(item));
      return j;
    } else {
      return nlohmann::ordered_json(value);
    }
  }

 private:
  nlohmann::ordered_json& out_;
};

/// Merges the overlay file's tree into `base`, key by key (maps recurse, anything else replaces),
/// recording in `source->layers` which keys the overlay set so errors name its file. The nodes
/// are shared, not copied, so the overlay's line numbers survive.
void MergeOverlay(YAML::Node& base, const YAML::Node& overlay, const std::string& prefix,
                  const std::string& file, Source* source);

/// Parses the "a.b=value" overrides into the tree (values are parsed as YAML, so lists work).
void ApplyOverrides(YAML::Node& root, const std::vector<std::string>& overrides, Source* source);
/// Throws g2p::Error naming `name`, the line and the dotted key when a map repeats a key.
void RejectDuplicateKeys(const YAML::Node& node, const std::string& prefix, const std::string& name);
/// Loads a config file: a map of keys, no key repeated. Throws g2p::Error naming the file.
YAML::Node LoadYamlFile(const std::string& path);

}  // namespace config_internal

/// Reads `node` into a T with defaults for absent keys; `source_name` appears in errors.
/// The overrides are written into `node` itself (YAML nodes share their data; cloning would lose
/// the line numbers that errors report).
template <config_internal::ConfigStruct T>
T ParseConfig(YAML::Node node, config_internal::Source source,
              const std::vector<std::string>& overrides = {}) {
  YAML::Node root;
  if (node.IsDefined() && !node.IsNull()) root.reset(node);
  config_internal::ApplyOverrides(root, overrides, &source);
  T value{};
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  config_internal::Reader::Decode(root, source, "", value);
  return value;
}
template <config_internal::ConfigStruct T>
T ParseConfig(YAML::Node node, const std::string& source_name,
              const std::vector<std::string>& overrides = {}) {
  return ParseConfig<T>(std::move(node), config_internal::Source{source_name, {}, {}}, overrides);
}

/// Loads a config file (or only defaults when `path` is empty) and applies "a.b=value" overrides.
/// Throws g2p::Error naming the file, the line and the key on any problem.
template <config_internal::ConfigStruct T>
T LoadConfig(const std::vector<std::string>& paths, const std::vector<std::string>& overrides = {});
template <config_internal::ConfigStruct T>
T LoadConfig(const std::string& path, const std::vector<std::string>& overrides = {}) {
  return LoadConfig<T>(path.empty() ? std::vector<std::string>{} : std::vector<std::string>{path},
                       overrides);
}

/// Loads a base config and overlays: later files override earlier ones key by key (a map merges,
/// a scalar or a list replaces), then the overrides apply. Errors name the file (and line) that
/// set the offending key. No paths: only defaults and overrides.
template <config_internal::ConfigStruct T>
T LoadConfig(const std::vector<std::string>& paths, const std::vector<std::string>& overrides) {
  config_internal::Source source;
  YAML::Node node;
  for (size_t i = 0; i < paths.size(); ++i) {
    YAML::Node layer = config_internal::LoadYamlFile(paths[i]);
    if (i == 0) {
      source.file = paths[i];
      node = layer;
      continue;
    }
    if (!node.IsDefined() || node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
    config_internal::MergeOverlay(node, layer, "", paths[i], &source);
  }
  return ParseConfig<T>(node, source, overrides);
}

/// Parses YAML text (used by tests and for configs embedded in files).
template <config_internal::ConfigStruct T>
T ParseConfigString(const std::string& yaml, const std::string& source_name = "<string>") {
  YAML::Node node;
  try {
    node = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    Fail("{}:{}: malformed YAML: {}", source_name, e.mark.line + 1, e.msg);
  }
  config_internal::RejectDuplicateKeys(node, "", source_name);
  return ParseConfig<T>(node, source_name);
}

/// The resolved config as YAML text, with each field's doc string as a comment.
template <config_internal::ConfigStruct T>
std::string ToYaml(const T& value) {
  YAML::Emitter out;
  config_internal::YamlWriter w(out);
  w.Emit(value);
  return std::string(out.c_str()) + "\n";
}

/// The resolved config as JSON (for HDF5 attributes and checkpoints).
template <config_internal::ConfigStruct T>
nlohmann::ordered_json ToJson(const T& value) {
  return config_internal::JsonWriter::Convert(value);
}

/// Writes ToYaml(value) to `path` atomically (temporary name, then rename).
template <config_internal::ConfigStruct T>
void WriteConfig(const T& value, const std::string& path);

}  // namespace g2p

#include "g2p/core/fileio.h"

template <g2p::config_internal::ConfigStruct T>
void g2p::WriteConfig(const T& value, const std::string& path) {
  WriteFileAtomic(path, ToYaml(value));
}
