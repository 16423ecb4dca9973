#include <opspace/studies/csv_table.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace opspace::studies {

size_t CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw std::runtime_error("no column '" + name + "'");
}

bool CsvTable::has(const std::string& name) const {
  for (const auto& h : header)
    if (h == name) return true;
  return false;
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const size_t c = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r.at(c));
  return v;
}

CsvTable readCsvTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  CsvTable t;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) t.header.push_back(cell);
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    std::vector<double> r;
    r.reserve(t.header.size());
    const char* p = line.c_str();
    while (*p) {
      char* end = nullptr;
      r.push_back(std::strtod(p, &end));
      if (end == p || (*end != ',' && *end != '\0')) throw std::runtime_error(path + ":" + std::to_string(n) + ": not a number");
      p = *end == ',' ? end + 1 : end;
    }
    if (r.size() != t.header.size()) throw std::runtime_error(path + ":" + std::to_string(n) + ": wrong number of cells");
    t.rows.push_back(std::move(r));
  }
  return t;
}

}  // namespace opspace::studies
