#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace trimo {

// A results table as the evaluations print it: rows hold SI values under
// named keys (what --json gives); columns say how to show them.
struct EvalColumn {
  std::string key;
  std::string header;
  double scale = 1.0;  // shown value = stored value x scale (100: m -> cm)
  int precision = 2;
};

struct EvalTable {
  std::string name;   // "methods"
  std::string title;  // "Table 4.2: ..."
  std::vector<EvalColumn> columns;
  std::vector<nlohmann::json> rows;
  std::vector<std::string> notes;

  void Print(std::ostream& out) const;
  nlohmann::json ToJson() const;
};

}  // namespace trimo
