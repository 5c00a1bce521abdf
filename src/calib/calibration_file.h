#pragma once

// The entries of a calibration file, read by our own code rather than OpenCV's FileStorage: the
// YAML that FileStorage writes for numbers and matrices (OpenCV 4.6's YAML parser does not return
// on some malformed files, found by fuzz.sh), and the JSON that FileStorage writes for the same.

#include <map>
#include <string>
#include <vector>

namespace tristereo {

// An `!!opencv-matrix` entry (`type_id: opencv-matrix` in JSON), row-major, as doubles.
struct FileMatrix {
  int rows = 0, cols = 0;
  std::vector<double> data;
};

struct CalibrationEntries {
  std::map<std::string, double> numbers;
  std::map<std::string, FileMatrix> matrices;
  // Plain text values (YAML scalars that are no number, quotes removed; JSON strings).
  std::map<std::string, std::string> texts;
  // Entries of any other kind (strings, sequences, nested maps): what each is, for messages.
  std::map<std::string, std::string> others;
  // Where each entry starts, "PATH:LINE" (JSON: "PATH"), for the errors of whoever reads it.
  std::map<std::string, std::string> origins;
};

// A matrix of more entries than this is refused while it is read (a calibration's largest is 4x4;
// OpenCV's distortion models have up to 14 coefficients).
constexpr int kMaxFileMatrixEntries = 64;

// Reads YAML (an optional `%YAML:1.0` line and `---`, then `name: value` entries at the left
// margin: a number, `!!opencv-matrix` with indented rows, cols, dt and data `[ ... ]` over as
// many lines as it takes, a plain text, or anything else, which is kept as "other" and not read)
// or, where the text starts with `{`, FileStorage's JSON. Throws Error "PATH:LINE: ..." naming what
// was expected where the text is neither, where an entry is given twice, where a matrix's header
// and data disagree or promise more than kMaxFileMatrixEntries.
CalibrationEntries parse_calibration_entries(const std::string& text, const std::string& path);

}  // namespace tristereo
