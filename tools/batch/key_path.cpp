// Key paths into a scenario's YAML: a small parser, expansion of [*] over the lists present, and setting a scalar with the maps and list entries on the way made.
#include "tools/batch/key_path.h"

#include <cctype>

#include <fmt/core.h>

namespace ftasim::batch {

namespace {
bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
}  // namespace

KeyPath parse_key_path(std::string_view t) {
  KeyPath out;
  std::size_t i = 0;
  const auto fail = [&](const std::string& what) {
    throw KeyPathError(fmt::format("key path \"{}\": {} at character {}", t, what, i + 1));
  };
  const auto read_name = [&] {
    const std::size_t start = i;
    if (i >= t.size() || std::isdigit(static_cast<unsigned char>(t[i])) || !name_char(t[i])) fail("expected a key name");
    while (i < t.size() && name_char(t[i])) ++i;
    out.push_back({KeyStep::Kind::Key, std::string(t.substr(start, i - start)), 0});
  };
  read_name();
  while (i < t.size()) {
    if (t[i] == '.') {
      ++i;
      read_name();
    } else if (t[i] == '[') {
      ++i;
      if (i < t.size() && t[i] == '*') {
        ++i;
        out.push_back({KeyStep::Kind::All, "", 0});
      } else {
        const std::size_t start = i;
        while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
        if (i == start || i - start > 9) fail("expected an index (0 to 999999999) or *");
        out.push_back({KeyStep::Kind::Index, "", std::stoll(std::string(t.substr(start, i - start)))});
      }
      if (i >= t.size() || t[i] != ']') fail("expected ]");
      ++i;
    } else {
      fail(fmt::format("unexpected '{}'", t[i]));
    }
  }
  return out;
}

std::string key_path_text(const KeyPath& path) {
  std::string s;
  for (const KeyStep& k : path) {
    if (k.kind == KeyStep::Kind::Key) s += (s.empty() ? "" : ".") + k.key;
    else if (k.kind == KeyStep::Kind::Index) s += fmt::format("[{}]", k.index);
    else s += "[*]";
  }
  return s;
}

namespace {
void expand_from(const YAML::Node& node, const KeyPath& path, std::size_t at, KeyPath& prefix, std::vector<KeyPath>& out) {
  if (at == path.size()) {
    out.push_back(prefix);
    return;
  }
  const KeyStep& k = path[at];
  if (k.kind != KeyStep::Kind::All) {
    prefix.push_back(k);
    const YAML::Node next = !node.IsDefined() || node.IsNull() ? YAML::Node()
                            : k.kind == KeyStep::Kind::Key && node.IsMap() ? node[k.key]
                            : k.kind == KeyStep::Kind::Index && node.IsSequence() && static_cast<std::size_t>(k.index) < node.size()
                                ? node[static_cast<std::size_t>(k.index)]
                                : YAML::Node();
    expand_from(next, path, at + 1, prefix, out);
    prefix.pop_back();
    return;
  }
  if (!node.IsDefined() || !node.IsSequence())
    throw KeyPathError(fmt::format("key path \"{}\": {}[*] is not a list in the scenario", key_path_text(path), key_path_text(prefix)));
  for (std::size_t i = 0; i < node.size(); ++i) {
    prefix.push_back({KeyStep::Kind::Index, "", static_cast<std::int64_t>(i)});
    expand_from(node[i], path, at + 1, prefix, out);
    prefix.pop_back();
  }
}
}  // namespace

std::vector<KeyPath> expand(const YAML::Node& root, const KeyPath& path) {
  std::vector<KeyPath> out;
  KeyPath prefix;
  expand_from(root, path, 0, prefix, out);
  return out;
}

void set_scalar(YAML::Node root, const KeyPath& path, const std::string& scalar_text) {
  YAML::Node node = root;
  for (std::size_t at = 0; at < path.size(); ++at) {
    const KeyStep& k = path[at];
    const std::string where = key_path_text(KeyPath(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(at)));
    if (k.kind == KeyStep::Kind::All) throw KeyPathError("set_scalar: a path with [*] (expand it first)");
    if (node.IsScalar())
      throw KeyPathError(fmt::format("key path \"{}\": {} is a value, not a map or list", key_path_text(path), where));
    YAML::Node next;
    if (k.kind == KeyStep::Kind::Key) {
      if (node.IsSequence())
        throw KeyPathError(fmt::format("key path \"{}\": {} is a list: index it ([N])", key_path_text(path), where));
      next = node[k.key];
    } else {
      if (node.IsMap()) throw KeyPathError(fmt::format("key path \"{}\": {} is a map: name a key", key_path_text(path), where));
      while (node.size() <= static_cast<std::size_t>(k.index)) node.push_back(YAML::Node(YAML::NodeType::Map));
      next = node[static_cast<std::size_t>(k.index)];
    }
    if (at + 1 == path.size()) {
      next = scalar_text;
      return;
    }
    node.reset(next);
  }
}

}  // namespace ftasim::batch
