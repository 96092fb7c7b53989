// Device-vs-reference comparison with a combined absolute/relative rule (CLBlast's
// TestSimilarityNear): equal, or both NaN, or |a-b| <= abs_tol, or |a-b|/(|a|+|b|) <= rel_tol.
// Reports the first mismatches with their index so a failure points at the data.
#pragma once
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace vr::test {

inline bool near(double a, double b, double abs_tol, double rel_tol) {
  if (a == b || (std::isnan(a) && std::isnan(b))) return true;
  const double d = std::fabs(a - b);
  return d <= abs_tol || d / (std::fabs(a) + std::fabs(b)) <= rel_tol;
}

struct Mismatches {
  size_t count = 0;
  double max_abs = 0;
  std::string report;  // the first few, "index i: reference r, device d"
};

template <typename A, typename B>
Mismatches compare_arrays(const A& reference, const B& device, size_t n, double abs_tol, double rel_tol,
                          size_t stride = 1, const char* const* channel_names = nullptr) {
  Mismatches m;
  std::ostringstream ss;
  for (size_t i = 0; i < n; ++i) {
    const double r = double(reference[i]), d = double(device[i]);
    m.max_abs = std::fmax(m.max_abs, std::fabs(r - d));
    if (!near(r, d, abs_tol, rel_tol)) {
      if (m.count < 8) {
        ss << "  element " << i / stride;
        if (stride > 1) ss << "." << (channel_names ? channel_names[i % stride] : std::to_string(i % stride).c_str());
        ss << ": reference " << r << ", device " << d << "\n";
      }
      ++m.count;
    }
  }
  m.report = ss.str();
  return m;
}

}  // namespace vr::test
