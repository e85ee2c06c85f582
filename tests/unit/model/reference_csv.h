#pragma once
/// Reads the open-loop ground truth in EXO_REFERENCE_DIR (/work/shared/reference/README.md):
/// columns t, x1, x2, x3, x4, energy; one header line.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "model/model.h"

namespace exo::testing {

struct ReferenceRow {
  double t_s = 0.0;
  Vec4 x{Vec4::Zero()};
  double energy_J = 0.0;
};

/// The rows of `file_name` (e.g. "ic1_free.csv"); empty if the file cannot be read.
inline std::vector<ReferenceRow> load_reference(const std::string& file_name) {
  std::vector<ReferenceRow> rows;
  std::ifstream in(std::string(EXO_REFERENCE_DIR) + "/" + file_name);
  std::string line;
  if (!std::getline(in, line)) return rows;  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string field;
    double v[6] = {};
    int n = 0;
    while (n < 6 && std::getline(fields, field, ',')) v[n++] = std::strtod(field.c_str(), nullptr);
    if (n != 6) return {};
    rows.push_back({v[0], Vec4(v[1], v[2], v[3], v[4]), v[5]});
  }
  return rows;
}

/// The reference runs' forcing, u(t) = (5·sin 3t, 2·cos 5t) N·m, evaluated at the stage times.
inline Vec2 reference_forcing(double t_s) { return {5.0 * std::sin(3.0 * t_s), 2.0 * std::cos(5.0 * t_s)}; }

}  // namespace exo::testing
