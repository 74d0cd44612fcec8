#include "trimo/eval/table.h"

#include <fmt/format.h>

#include <algorithm>

namespace trimo {

void EvalTable::Print(std::ostream& out) const {
  std::vector<std::vector<std::string>> cells;
  std::vector<size_t> width;
  for (const EvalColumn& c : columns) width.push_back(c.header.size());
  for (const nlohmann::json& row : rows) {
    std::vector<std::string> line;
    for (size_t k = 0; k < columns.size(); ++k) {
      const EvalColumn& c = columns[k];
      std::string cell;
      if (!row.contains(c.key) || row[c.key].is_null()) {
        cell = "-";
      } else if (row[c.key].is_number()) {
        cell = fmt::format("{:.{}f}", row[c.key].get<double>() * c.scale,
                           c.precision);
      } else if (row[c.key].is_string()) {
        cell = row[c.key].get<std::string>();
      } else {
        cell = row[c.key].dump();
      }
      width[k] = std::max(width[k], cell.size());
      line.push_back(std::move(cell));
    }
    cells.push_back(std::move(line));
  }
  out << title << "\n\n";
  for (size_t k = 0; k < columns.size(); ++k) {
    out << fmt::format("{:<{}}", columns[k].header, width[k] + 2);
  }
  out << "\n";
  for (size_t k = 0; k < columns.size(); ++k)
    out << std::string(width[k], '-') << "  ";
  out << "\n";
  for (const auto& line : cells) {
    for (size_t k = 0; k < line.size(); ++k) {
      // Text left, numbers right.
      const bool text = !rows.empty() && rows[0].contains(columns[k].key) &&
                        rows[0][columns[k].key].is_string();
      out << (text ? fmt::format("{:<{}}", line[k], width[k])
                   : fmt::format("{:>{}}", line[k], width[k]))
          << "  ";
    }
    out << "\n";
  }
  for (const std::string& n : notes) out << "\n" << n;
  if (!notes.empty()) out << "\n";
}

nlohmann::json EvalTable::ToJson() const {
  nlohmann::json j;
  j["table"] = name;
  j["title"] = title;
  j["rows"] = rows;
  j["notes"] = notes;
  return j;
}

}  // namespace trimo
