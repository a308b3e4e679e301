#pragma once

namespace textile::query {

// Sums over eight independent accumulators, so the additions do not wait on each other and the
// compiler vectorises them. Float results carry a relative rounding error up to about
// (n / 8) * 6e-8; callers that bound distances with them allow for that (Searcher's margins).
inline float SquaredL2(const float* a, const float* b, int n) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) {
      const float d = a[i + j] - b[i + j];
      acc[j] += d * d;
    }
  for (; i < n; ++i) acc[0] += (a[i] - b[i]) * (a[i] - b[i]);
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

inline float Dot(const float* a, const float* b, int n) {
  float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += a[i + j] * b[i + j];
  for (; i < n; ++i) acc[0] += a[i] * b[i];
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

inline double DotDouble(const double* a, const float* b, int n) {
  double acc[4] = {0, 0, 0, 0};
  int i = 0;
  for (; i + 4 <= n; i += 4)
    for (int j = 0; j < 4; ++j) acc[j] += a[i + j] * double(b[i + j]);
  for (; i < n; ++i) acc[0] += a[i] * double(b[i]);
  return (acc[0] + acc[1]) + (acc[2] + acc[3]);
}

// The same in double (lower bounds: error ~1e-16 relative).
inline double SquaredL2Double(const float* a, const float* b, int n) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) {
      const double d = double(a[i + j]) - double(b[i + j]);
      acc[j] += d * d;
    }
  for (; i < n; ++i) {
    const double d = double(a[i]) - double(b[i]);
    acc[0] += d * d;
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

}  // namespace textile::query
