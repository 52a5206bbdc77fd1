// Key paths into a scenario file's YAML (`initial[2].position_m[0]`, `uncertainty.modules[*].thrust_factor[1]`): parsed, expanded over lists, and set.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace ftasim::batch {

// One step of a path: a map key, a list index, or every entry of a list ([*]).
struct KeyStep {
  enum class Kind { Key, Index, All };
  Kind kind = Kind::Key;
  std::string key;
  std::int64_t index = 0;
  bool operator==(const KeyStep&) const = default;
};
using KeyPath = std::vector<KeyStep>;

// A path that is not one, or that does not fit the file: the message says where.
class KeyPathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `name(.name | [N] | [*])*`, names of letters, digits and underscores not starting with a
// digit. KeyPathError naming the character (1-based) where it goes wrong.
KeyPath parse_key_path(std::string_view text);
std::string key_path_text(const KeyPath& path);

// The concrete paths (no [*]) that `path` names in `root`: each [*] over every entry of the list
// there, in order. KeyPathError when a [*] meets no list.
std::vector<KeyPath> expand(const YAML::Node& root, const KeyPath& path);

// Sets the scalar at a concrete path, making the maps on the way and list entries up to the
// index (empty maps before it). KeyPathError when the path goes through a scalar, or indexes a
// map or keys a list.
void set_scalar(YAML::Node root, const KeyPath& path, const std::string& scalar_text);

}  // namespace ftasim::batch
