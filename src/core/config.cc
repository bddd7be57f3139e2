#include "g2p/core/config.h"

#include <fmt/format.h>

#include <spdlog/spdlog.h>

#include <filesystem>

namespace g2p::config_internal {

namespace {
// `key` is `k` itself or lies inside it ("a.b" and "a[0]" lie inside "a")
bool Under(const std::string& key, const std::string& k) {
  return key == k || key.starts_with(k + ".") || key.starts_with(k + "[");
}
}  // namespace

std::string Source::Where(const std::string& key, const YAML::Node& node) const {
  // a value set on the command line is reported as such (its own or an enclosing key)
  for (const auto& [k, text] : overrides)
    if (Under(key, k)) return fmt::format("command-line override '{}'", text);
  // else the last overlay that set it (or an enclosing map), else the base file
  std::string name = file.empty() ? "<defaults>" : file;
  size_t longest = 0;
  for (const auto& [k, layer] : layers) {
    if (Under(key, k) && k.size() >= longest) {
      name = layer.substr(0, layer.rfind(':'));  // the node's own mark gives the line
      longest = k.size();
    }
  }

  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return name;
  return fmt::format("{}:{}", name, mark.line + 1);
}

std::string Source::SetWithin(const std::string& key) const {
  std::string out;
  auto within = [&](const std::string& k) { return key.empty() || (k != key && Under(k, key)); };
  for (const auto& [k, layer] : layers)
    if (within(k)) out += (out.empty() ? "" : ", ") + fmt::format("{} from {}", k, layer);
  for (const auto& [k, text] : overrides)
    if (within(k)) out += (out.empty() ? "" : ", ") + fmt::format("{} from --set '{}'", k, text);
  return out.empty() ? out : " (" + out + ")";
}

std::string Join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string TypeName(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      return fmt::format("'{}'", node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "an undefined value";
  }
}

// a map key as a name; a key that is a list or a map (YAML's "? [a, b]: 1") is an error naming
// where it is, not yaml-cpp's bad conversion
std::string KeyName(const YAML::Node& key, const std::string& where) {
  if (!key.IsScalar())
    Fail("{}{}: a key must be a plain name, got {}", where,
         key.Mark().is_null() ? std::string() : ":" + std::to_string(key.Mark().line + 1),
         TypeName(key));
  return key.Scalar();
}

void Reader::CheckUnknown() const {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = KeyName(it->first, source_.file);
    if (seen_.count(key)) continue;
    std::string known;
    for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
    // a key merged in from an overlay has no mark of its own; its value has the overlay's line
    const YAML::Node at = it->first.Mark().is_null() ? it->second : it->first;
    // a --set whose key lies inside the unknown one made it: name the override
    std::string where = source_.Where(Join(prefix_, key), at);
    for (const auto& [k, text] : source_.overrides)
      if (Under(k, Join(prefix_, key))) where = fmt::format("command-line override '{}'", text);
    Fail("{}: unknown key '{}' (known keys here: {})", where, Join(prefix_, key),
         known.empty() ? "none" : known);
  }
}

namespace {

void RequireScalar(const YAML::Node& node, const Source& source, const std::string& path,
                   const char* expected) {
  if (!node.IsScalar())
    Fail("{}: key '{}' expects {}, got {}", source.Where(path, node), path, expected,
         TypeName(node));
}

template <class T>
T Convert(const YAML::Node& node, const Source& source, const std::string& path,
          const char* expected) {
  RequireScalar(node, source, path, expected);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    Fail("{}: key '{}' expects {}, got {}", source.Where(path, node), path, expected,
         TypeName(node));
  }
}

}  // namespace

void Reader::DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                          bool& value) {
  value = Convert<bool>(node, source, path, "true or false");
}

void Reader::DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                          std::string& value) {
  value = Convert<std::string>(node, source, path, "a string");
}

void Reader::DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                          double& value) {
  value = Convert<double>(node, source, path, "a number");
}

void Reader::DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                          float& value) {
  value = static_cast<float>(Convert<double>(node, source, path, "a number"));
}

void Reader::DecodeScalar(const YAML::Node& node, const Source& source, const std::string& path,
                          int64_t& value) {
  value = Convert<int64_t>(node, source, path, "an integer");
}

void MergeOverlay(YAML::Node& base, const YAML::Node& overlay, const std::string& prefix,
                  const std::string& file, Source* source) {
  if (!overlay.IsDefined() || overlay.IsNull()) return;  // an empty overlay changes nothing
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    const std::string key = KeyName(it->first, file);
    const std::string path = Join(prefix, key);
    const YAML::Node value = it->second;
    YAML::Node child = base[key];
    if (child.IsDefined() && child.IsMap() && value.IsMap()) {
      MergeOverlay(child, value, path, file, source);
      continue;
    }
    if (value.IsNull() && child.IsDefined() && child.IsMap()) continue;  // "section:" keeps it
    base[key] = value;
    // this key and everything under it now come from the overlay
    for (auto l = source->layers.begin(); l != source->layers.end();)
      l = Under(l->first, path) ? source->layers.erase(l) : std::next(l);
    const YAML::Mark mark = value.Mark().is_null() ? it->first.Mark() : value.Mark();
    source->layers[path] = fmt::format("{}:{}", file, mark.is_null() ? 0 : mark.line + 1);
  }
}

void ApplyOverrides(YAML::Node& root, const std::vector<std::string>& overrides, Source* source) {
  for (const std::string& text : overrides) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
      Fail("command-line override '{}': expected key.sub=value", text);
    const std::string key = text.substr(0, eq);
    const std::string value_text = text.substr(eq + 1);
    YAML::Node value;
    try {
      value = YAML::Load(value_text);
    } catch (const YAML::Exception& e) {
      Fail("command-line override '{}': malformed value: {}", text, e.msg);
    }
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    // walk the dotted path, creating maps as needed (reset() rebinds; operator= would assign)
    YAML::Node node;
    node.reset(root);
    size_t start = 0;
    while (true) {
      const auto dot = key.find('.', start);
      const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
      if (part.empty()) Fail("command-line override '{}': empty key segment", text);
      if (!node.IsMap() && !node.IsNull())
        Fail("command-line override '{}': '{}' is not a map", text, key.substr(0, start - 1));
      if (dot == std::string::npos) {
        node[part] = value;
        break;
      }
      YAML::Node child = node[part];
      if (!child.IsDefined() || child.IsNull()) {
        node[part] = YAML::Node(YAML::NodeType::Map);
        child = node[part];
      }
      node.reset(child);
      start = dot + 1;
    }
    source->overrides[key] = text;
  }
}

void RejectDuplicateKeys(const YAML::Node& node, const std::string& prefix,
                         const std::string& name) {
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i)
      RejectDuplicateKeys(node[i], prefix + "[" + std::to_string(i) + "]", name);
    return;
  }
  if (!node.IsMap()) return;
  // yaml-cpp keeps both entries of a repeated key and lookups see only the first: a second
  // `sim:` block would be ignored without a word
  std::map<std::string, int> first_line;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = KeyName(it->first, name);
    const std::string path = Join(prefix, key);
    const int line = it->first.Mark().line + 1;
    const auto [seen, inserted] = first_line.emplace(key, line);
    if (!inserted)
      Fail("{}:{}: duplicate key '{}' (first set on line {})", name, line, path, seen->second);
    RejectDuplicateKeys(it->second, path, name);
  }
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::error_code error;  // the throwing overload would escape on a name that is too long
  const bool found = std::filesystem::exists(path, error);
  if (!found)
    Fail("config file '{}' does not exist{}", path, error ? " (" + error.message() + ")" : "");
  try {
    YAML::Node node = YAML::LoadFile(path);
    if (node.IsDefined() && !node.IsNull() && !node.IsMap())
      Fail("{}: a config file must be a map of keys, got {}", path, TypeName(node));
    RejectDuplicateKeys(node, "", path);
    // an empty file (or only comments) is legal but is rarely what was meant
    if (!node.IsDefined() || node.IsNull() || node.size() == 0)
      spdlog::warn("config file '{}' sets nothing: every value is the default", path);
    return node;
  } catch (const YAML::ParserException& e) {
    Fail("{}:{}: malformed YAML: {}", path, e.mark.line + 1, e.msg);
  } catch (const YAML::BadFile&) {
    Fail("cannot read config file '{}'", path);
  } catch (const YAML::Exception& e) {
    Fail("{}:{}: {}", path, e.mark.line + 1, e.msg);
  }
}

}  // namespace g2p::config_internal
