#include <opspace/io/csv_writer.hpp>

#include <charconv>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include <opspace/errors.hpp>

namespace opspace {

void appendCsvNumber(std::string& out, double v) {
  if (std::isnan(v)) return;
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

namespace {
bool needsQuotes(const std::string& s) { return s.find_first_of(",\"\n\r") != std::string::npos; }
}  // namespace

CsvWriter::CsvWriter(std::ostream& out, std::vector<std::string> columns) : out_(out), columns_(std::move(columns)) {
  if (columns_.empty()) throw BadInput("CSV: no columns");
  std::string header;
  for (size_t c = 0; c < columns_.size(); ++c) {
    if (columns_[c].empty() || needsQuotes(columns_[c])) throw BadInput("CSV: bad column name '" + columns_[c] + "'");
    header += (c ? "," : "") + columns_[c];
  }
  out_ << header << '\n';
}

void CsvWriter::separator() {
  if (cells_++ > 0) row_ += ',';
}

CsvWriter& CsvWriter::cell(double v) {
  separator();
  appendCsvNumber(row_, v);
  return *this;
}

CsvWriter& CsvWriter::cell(long long v) {
  separator();
  row_ += std::to_string(v);
  return *this;
}

CsvWriter& CsvWriter::cell(const std::string& text) {
  separator();
  if (!needsQuotes(text)) {
    row_ += text;
    return *this;
  }
  row_ += '"';
  for (char c : text) row_ += c == '"' ? std::string("\"\"") : std::string(1, c);
  row_ += '"';
  return *this;
}

CsvWriter& CsvWriter::cells(const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) cell(v(i));
  return *this;
}

CsvWriter& CsvWriter::empty() {
  separator();
  return *this;
}

void CsvWriter::endRow() {
  if (cells_ != columns_.size())
    throw std::logic_error("CSV: a row with " + std::to_string(cells_) + " cells for " + std::to_string(columns_.size()) +
                           " columns");
  out_ << row_ << '\n';
  row_.clear();
  cells_ = 0;
  ++rows_;
}

}  // namespace opspace
