#pragma once

#include <complex>
#include <new>
#include <vector>

#include <fftw3.h>

namespace textile::features {

// Frequency-grid geometry of a rows x cols image and of FFTW's real-to-complex half spectrum
// (rows x (cols / 2 + 1), row-major). Full-plane index (row, kx), kx in [0, cols).
struct SpectrumGeometry {
  int rows = 0;
  int cols = 0;

  int half_cols() const { return cols / 2 + 1; }
  int num_half_bins() const { return rows * half_cols(); }
  int num_pixels() const { return rows * cols; }

  // Signed frequency index of k in [0, n): 0..ceil(n/2)-1 stay, the rest wrap negative (so an
  // even n's Nyquist index n/2 reads -n/2).
  static int Signed(int k, int n) { return k < (n + 1) / 2 ? k : k - n; }
  // Fractions of Nyquist, x to the right and y up (image row 0 is the top, so v = -2 ky / rows).
  double U(int kx) const { return 2.0 * Signed(kx, cols) / cols; }
  double V(int row) const { return -2.0 * Signed(row, rows) / rows; }
  // Direction components for splitting a vector field's spectrum (LongitudinalTransverse): as
  // U and V, except 0 on an even size's Nyquist row / column, where the sign of the frequency is
  // undefined (+Nyquist == -Nyquist); this keeps the partner of every bin at the antipodal
  // direction, so the split channels stay conjugate-symmetric in power.
  double DirU(int kx) const { return 2 * kx == cols ? 0.0 : U(kx); }
  double DirV(int row) const { return 2 * row == rows ? 0.0 : V(row); }
  // The conjugate-symmetric partner of (row, kx) on the full plane.
  int MirrorRow(int row) const { return (rows - row) % rows; }
  int MirrorCol(int kx) const { return (cols - kx) % cols; }
  // True when half-spectrum column kx stands for two full-plane columns (kx and cols - kx);
  // false for the DC column and, for even widths, the Nyquist column.
  bool IsMirroredColumn(int kx) const { return kx >= 1 && 2 * kx != cols; }
};

// FFTW plans cached per size. FFTW's planner is not thread-safe: every planning call in the
// process runs under FFTW's one planner lock (core/fftw_planner.h); executing a cached plan with
// the new-array interface is thread-safe, so callers pass their own fftw_malloc'd buffers. Plans
// use FFTW_MEASURE (planned once per size and process).
class FftPlans {
 public:
  // rows x cols, double, real -> half complex.
  static fftw_plan R2c(int rows, int cols);
  // rows x cols, double, complex -> complex; sign FFTW_FORWARD or FFTW_BACKWARD.
  static fftw_plan C2c(int rows, int cols, int sign);
  // 1-D real -> half complex (n / 2 + 1 bins) and back, FFTW_ESTIMATE: the FFT path of the
  // offset-invariant distance (its c2r plan overwrites its input).
  static fftw_plan R2c1d(int n);
  static fftw_plan C2r1d(int n);
};

// Owning fftw_malloc buffer (alignment that FFTW's cached plans assume).
template <typename T>
class FftwBuffer {
 public:
  explicit FftwBuffer(size_t n)
      : n_(n), data_(static_cast<T*>(fftw_malloc(sizeof(T) * (n ? n : 1)))) {
    if (data_ == nullptr) throw std::bad_alloc();
  }
  ~FftwBuffer() { fftw_free(data_); }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  T* data_;
};

}  // namespace textile::features
