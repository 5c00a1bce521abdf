#include "calib/calibration_file.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>

#include "core/error.h"
#include "core/json_text.h"

namespace tristereo {

namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A piece of the file for a message: at most 40 bytes, anything unprintable as '?'.
std::string shown(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 40)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return s.size() > 40 ? out + "..." : out;
}

// A plain scalar as FileStorage writes text: letters, digits, '-', '_', '.', optionally in double
// quotes ("l-shaped", inline); anything else (a sequence, a map, a tag) is not one.
std::optional<std::string> text_of(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  if (s.empty() || s.size() > 64) return std::nullopt;
  for (const char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      return std::nullopt;
    }
  }
  return std::string(s);
}

// A number as FileStorage writes one: "64", "300.", "-1.5e-07", ".Inf", "-.Inf", ".Nan".
std::optional<double> number_of(std::string_view s) {
  const bool negative = !s.empty() && s.front() == '-';
  std::string_view body = (!s.empty() && (s.front() == '-' || s.front() == '+')) ? s.substr(1) : s;
  if (body == ".Inf" || body == ".inf" || body == ".INF") {
    return negative ? -std::numeric_limits<double>::infinity()
                    : std::numeric_limits<double>::infinity();
  }
  if (body == ".NaN" || body == ".Nan" || body == ".nan" || body == ".NAN") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (body.empty() ||
      !(std::isdigit(static_cast<unsigned char>(body.front())) || body.front() == '.')) {
    return std::nullopt;  // from_chars would also take "inf", "nan" and a second sign
  }
  double v = 0;
  const auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), v);
  if (end != body.data() + body.size()) return std::nullopt;
  if (error == std::errc::result_out_of_range) {  // beyond double: overflow or underflow
    const bool tiny =
        body.find("e-") != std::string_view::npos || body.find("E-") != std::string_view::npos;
    v = tiny ? 0.0 : std::numeric_limits<double>::infinity();
  } else if (error != std::errc()) {
    return std::nullopt;
  }
  return negative ? -v : v;
}

std::optional<int64_t> whole_number_of(std::string_view s) {
  int64_t v = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (error != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// The size a matrix's header gives against the values its data gives (OpenCV would allocate what
// the header says first: a header of 10^8 rows asked for 86 GB).
void check_matrix_size(int64_t rows, int64_t cols, size_t values, const std::string& name,
                       const std::string& origin) {
  if (rows < 1 || cols < 1 || rows > kMaxFileMatrixEntries || cols > kMaxFileMatrixEntries ||
      rows * cols > kMaxFileMatrixEntries || static_cast<int64_t>(values) != rows * cols) {
    throw Error(
        fmt::format("{}: '{}' is {}x{} with {} values; expected at most {} entries, all "
                    "given",
                    origin, name, rows, cols, values, kMaxFileMatrixEntries));
  }
}

// One !!opencv-matrix entry while its indented fields are read.
struct OpenMatrix {
  std::string name, origin;
  std::optional<int64_t> rows, cols;
  std::string dt;
  std::vector<double> data;
  bool data_seen = false, data_open = false;
};

class YamlReader {
 public:
  YamlReader(const std::string& path) : path_(path) {}

  void line(int number, std::string_view text);
  CalibrationEntries finish();

 private:
  std::string at() const { return path_ + ":" + std::to_string(number_); }
  void directive(std::string_view text);
  void entry(std::string_view text);
  void matrix_field(std::string_view text);
  void data_values(std::string_view text);
  void close_matrix();

  std::string path_;
  int number_ = 0;
  bool header_ = true;  // no entry yet: a directive and "---" may come
  bool directive_seen_ = false, document_seen_ = false, ended_ = false;
  std::optional<OpenMatrix> matrix_;
  std::string last_entry_;
  bool nested_ok_ = false;  // indented lines under an entry that is not read are passed over
  CalibrationEntries entries_;
};

void YamlReader::line(int number, std::string_view text) {
  number_ = number;
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  size_t indent = 0;
  while (indent < text.size() && (text[indent] == ' ' || text[indent] == '\t')) {
    if (text[indent] == '\t')
      throw Error(at() + ": a tab in the indentation; YAML indents with spaces");
    ++indent;
  }
  text.remove_prefix(indent);
  // A comment: '#' at the start or after a blank (values never hold one).
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
      text = text.substr(0, i);
      break;
    }
  }
  text = trimmed(text);
  if (text.empty()) return;
  if (ended_) throw Error(at() + ": text after the end of the document ('...')");
  if (indent > 0) {
    if (matrix_ && matrix_->data_open) return data_values(text);
    if (matrix_) return matrix_field(text);
    if (nested_ok_) return;
    if (last_entry_.empty()) throw Error(at() + ": an indented line before any entry");
    throw Error(at() + ": an indented line under '" + last_entry_ + "', which is a number");
  }
  if (matrix_ && matrix_->data_open) {
    throw Error(at() + ": the data of '" + matrix_->name + "' (" + matrix_->origin +
                ") is not closed with ']' before this line");
  }
  if (matrix_) close_matrix();
  nested_ok_ = false;
  if (text.front() == '%') return directive(text);
  if (text == "---") {
    if (!header_ || document_seen_) {
      throw Error(at() + ": a second YAML document ('---'); a calibration file holds one");
    }
    document_seen_ = true;
    return;
  }
  if (text == "...") {
    ended_ = true;
    return;
  }
  header_ = false;
  entry(text);
}

void YamlReader::directive(std::string_view text) {
  const bool yaml = text.substr(0, 7) == "%YAML:1" || text.substr(0, 7) == "%YAML 1";
  if (!yaml) throw Error(at() + ": '" + shown(text) + "'; the only directive read is %YAML:1.0");
  if (!header_ || directive_seen_ || document_seen_) {
    throw Error(at() + ": a %YAML directive after the file's start");
  }
  directive_seen_ = true;
}

void YamlReader::entry(std::string_view text) {
  const size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  bool named = colon != std::string_view::npos && colon > 0 &&
               (colon + 1 == text.size() || text[colon + 1] == ' ');
  for (const char c : name)
    named = named && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!named) {
    throw Error(at() + ": '" + shown(text) +
                "'; expected 'name: value' with a name of letters, digits and '_'");
  }
  const std::string key(name);
  if (const auto first = entries_.origins.find(key); first != entries_.origins.end()) {
    throw Error(at() + ": '" + key + "' is given twice (first at " + first->second + ")");
  }
  entries_.origins[key] = at();
  last_entry_ = key;
  const std::string_view value = trimmed(text.substr(colon + 1));
  if (value == "!!opencv-matrix") {
    matrix_.emplace();
    matrix_->name = key;
    matrix_->origin = at();
  } else if (const std::optional<double> v = number_of(value)) {
    entries_.numbers[key] = *v;
  } else if (const std::optional<std::string> t = text_of(value)) {
    entries_.texts[key] = *t;
  } else {
    entries_.others[key] =
        value.empty() ? std::string("a nested map or sequence") : "'" + shown(value) + "'";
    nested_ok_ = true;
  }
}

void YamlReader::matrix_field(std::string_view text) {
  OpenMatrix& m = *matrix_;
  const size_t colon = text.find(':');
  const std::string_view field = text.substr(0, colon);
  const std::string_view value =
      colon == std::string_view::npos ? std::string_view() : trimmed(text.substr(colon + 1));
  const std::string where = at() + ": '" + m.name + "'";
  auto whole = [&](std::optional<int64_t>& slot) {
    if (slot) throw Error(where + " gives '" + std::string(field) + "' twice");
    slot = whole_number_of(value);
    if (!slot) {
      throw Error(where + "'s " + std::string(field) + " is '" + shown(value) +
                  "'; expected a whole number");
    }
  };
  if (field == "rows") {
    whole(m.rows);
  } else if (field == "cols") {
    whole(m.cols);
  } else if (field == "dt") {
    if (!m.dt.empty()) throw Error(where + " gives 'dt' twice");
    if (value.size() != 1 || std::string_view("ucwsifd").find(value[0]) == std::string_view::npos) {
      throw Error(where + " has dt '" + shown(value) +
                  "'; expected one channel of u, c, w, s, i, f or d");
    }
    m.dt = std::string(value);
  } else if (field == "data") {
    if (m.data_seen) throw Error(where + " gives 'data' twice");
    if (value.empty() || value.front() != '[') {
      throw Error(where + "'s data is '" + shown(value) + "'; expected '[ v, v, ... ]'");
    }
    m.data_seen = m.data_open = true;
    data_values(value.substr(1));
  } else {
    throw Error(where + " has '" + shown(text) +
                "'; an opencv-matrix holds rows, cols, dt and data");
  }
}

// Values of an open '[' up to its ']', over as many lines as it takes.
void YamlReader::data_values(std::string_view text) {
  OpenMatrix& m = *matrix_;
  const size_t close = text.find(']');
  if (close != std::string_view::npos) {
    if (const std::string_view after = trimmed(text.substr(close + 1)); !after.empty()) {
      throw Error(at() + ": '" + shown(after) + "' after the ']' of '" + m.name + "'");
    }
    m.data_open = false;
    text = text.substr(0, close);
  }
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string_view item =
        trimmed(text.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (item.empty() && comma == std::string_view::npos) break;  // after a line's last ','
    const std::optional<double> v = number_of(item);
    if (!v) {
      throw Error(at() + ": '" + shown(item) + "' in the data of '" + m.name + "' is not a number");
    }
    if (m.data.size() == static_cast<size_t>(kMaxFileMatrixEntries)) {
      throw Error(
          fmt::format("{}: '{}' has more than {} values", at(), m.name, kMaxFileMatrixEntries));
    }
    m.data.push_back(*v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

void YamlReader::close_matrix() {
  OpenMatrix& m = *matrix_;
  for (const auto& [given, field] :
       {std::pair{m.rows.has_value(), "rows"}, std::pair{m.cols.has_value(), "cols"},
        std::pair{!m.dt.empty(), "dt"}, std::pair{m.data_seen, "data"}}) {
    if (!given) throw Error(m.origin + ": '" + m.name + "' has no '" + field + "'");
  }
  check_matrix_size(*m.rows, *m.cols, m.data.size(), m.name, m.origin);
  entries_.matrices[m.name] =
      FileMatrix{static_cast<int>(*m.rows), static_cast<int>(*m.cols), std::move(m.data)};
  matrix_.reset();
}

CalibrationEntries YamlReader::finish() {
  if (matrix_ && matrix_->data_open) {
    throw Error(path_ + ": the data of '" + matrix_->name + "' (" + matrix_->origin +
                ") is not closed with ']' before the end of the file");
  }
  if (matrix_) close_matrix();
  return std::move(entries_);
}

CalibrationEntries parse_yaml(const std::string& text, const std::string& path) {
  YamlReader reader(path);
  size_t start = 0;
  for (int number = 1; start <= text.size(); ++number) {
    const size_t end = std::min(text.find('\n', start), text.size());
    reader.line(number, std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
  return reader.finish();
}

// FileStorage's JSON: {"image_width": 64, "K1": {"type_id": "opencv-matrix", "rows": 3, ...}}.
CalibrationEntries parse_json(const std::string& text, const std::string& path) {
  const nlohmann::json root = parse_json_text(text, path);
  CalibrationEntries entries;
  for (const auto& [key, value] : root.items()) {
    entries.origins[key] = path;
    if (value.is_number()) {
      entries.numbers[key] = value.get<double>();
    } else if (value.is_object() && value.value("type_id", "") == "opencv-matrix") {
      for (const char* field : {"rows", "cols", "dt", "data"}) {
        if (!value.contains(field)) throw Error(path + ": '" + key + "' has no '" + field + "'");
      }
      const nlohmann::json &rows = value["rows"], &cols = value["cols"], &data = value["data"];
      if (!rows.is_number_integer() || !cols.is_number_integer() || !data.is_array()) {
        throw Error(path + ": '" + key + "' needs whole rows and cols and an array of data");
      }
      check_matrix_size(rows.get<int64_t>(), cols.get<int64_t>(), data.size(), key, path);
      FileMatrix m{rows.get<int>(), cols.get<int>(), {}};
      for (const nlohmann::json& v : data) {
        if (!v.is_number()) throw Error(path + ": the data of '" + key + "' holds a non-number");
        m.data.push_back(v.get<double>());
      }
      entries.matrices[key] = std::move(m);
    } else if (value.is_string()) {
      entries.texts[key] = value.get<std::string>();
    } else {
      entries.others[key] = std::string("a JSON ") + value.type_name();
    }
  }
  return entries;
}

}  // namespace

CalibrationEntries parse_calibration_entries(const std::string& text, const std::string& path) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '<') {
    throw Error(path +
                ": an XML calibration; tristereo reads FileStorage's YAML or JSON "
                "(cv2.FileStorage rewrites it as either)");
  }
  CalibrationEntries entries = first != std::string::npos && text[first] == '{'
                                   ? parse_json(text, path)
                                   : parse_yaml(text, path);
  if (entries.origins.empty()) {
    throw Error(path +
                ": holds no entries; expected a calibration as 'tristereo calibrate' "
                "writes it");
  }
  return entries;
}

}  // namespace tristereo
