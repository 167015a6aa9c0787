#pragma once
/// The loader's check of a YAML document's shape, for readers of a run's YAML outside the schema
/// (gaitlab compare reads config.yaml by key).

#include <string>

namespace app::schema {

/// Why the YAML document `text` cannot be walked as the loader walks a file (a syntax error, an
/// alias inside the anchor it names, nesting past kMaxYamlDepth, more than kMaxYamlNodes nodes),
/// or "" when it can.
std::string UnwalkableYaml(const std::string& text);

}  // namespace app::schema
