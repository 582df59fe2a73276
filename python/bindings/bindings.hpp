#pragma once
// Entry points of the binding layer, one per area of the C++ core, and the array checks
// they share (ValueError naming the argument, not pybind11's TypeError).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace posemotion::bindings {
void bind_geometry(pybind11::module_& m);
void bind_motion(pybind11::module_& m);
void bind_linemod(pybind11::module_& m);
void bind_render(pybind11::module_& m);
void bind_icp(pybind11::module_& m);
void bind_pose(pybind11::module_& m);
void bind_io(pybind11::module_& m);
void bind_training(pybind11::module_& m);

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

// "<dtype> array of shape (d0, d1, ...)", for error messages.
inline std::string describe(const pybind11::array& a) {
  std::ostringstream s;
  s << pybind11::str(a.dtype()).cast<std::string>() << " array of shape (";
  for (pybind11::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// Size budgets checked before anything is allocated or copied: a zero-stride view
// (np.broadcast_to) can claim 40000x40000 pixels while holding one, and copying it would take
// gigabytes. Images: 2^26 pixels (8192 x 8192, a 64-megapixel frame); point sets: 2^27 points
// (3 GiB as float64).
constexpr pybind11::ssize_t kMaxImagePixels = pybind11::ssize_t{1} << 26;
constexpr pybind11::ssize_t kMaxPoints = pybind11::ssize_t{1} << 27;
// Most worker threads one call may start (num_threads); 0 means "one per core".
constexpr int kMaxThreads = 1024;

// Throws "<name>: ... pixels, more than the budget" for an image array above kMaxImagePixels.
inline void require_image_budget(const pybind11::array& a, const std::string& name) {
  if (a.ndim() < 2) return;  // the shape check that follows names the problem
  const pybind11::ssize_t h = a.shape(0), w = a.shape(1);
  if (h > kMaxImagePixels || w > kMaxImagePixels || (w > 0 && h > kMaxImagePixels / w))
    throw std::invalid_argument(name + ": image of " + std::to_string(h) + " x " + std::to_string(w) +
                                " pixels is larger than the budget of " + std::to_string(kMaxImagePixels) + " pixels");
}

// Throws "<name>: N points, more than the budget" above kMaxPoints.
inline void require_point_budget(pybind11::ssize_t n, const std::string& name) {
  if (n > kMaxPoints)
    throw std::invalid_argument(name + ": " + std::to_string(n) + " points are more than the budget of " +
                                std::to_string(kMaxPoints));
}

// num_threads as given (0 = one per core), after checking 0 <= n <= kMaxThreads.
inline int thread_count(int n, const std::string& name = "num_threads") {
  if (n < 0 || n > kMaxThreads)
    throw std::invalid_argument(name + ": expected 0 (one per core) to " + std::to_string(kMaxThreads) + ", got " +
                                std::to_string(n));
  return n;
}

// obj as an array of a numeric dtype (float, signed or unsigned integer).
inline pybind11::array as_numeric_array(const pybind11::object& obj, const std::string& name) {
  pybind11::array a = pybind11::array::ensure(obj);
  if (!a) throw std::invalid_argument(name + ": expected an array-like of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw std::invalid_argument(name + ": expected a numeric array, got dtype " +
                                pybind11::str(a.dtype()).cast<std::string>());
  return a;
}

// Throws "<name>: expected finite values (NaN or infinity found)" unless all n values are finite.
inline void require_finite(const double* p, size_t n, const std::string& name) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) throw std::invalid_argument(name + ": expected finite values (NaN or infinity found)");
}

// An (N, C) numeric array as an N x C row-major float64 matrix; finite = true also rejects NaN/inf.
template <int C>
Eigen::Matrix<double, Eigen::Dynamic, C, Eigen::RowMajor> rows_of(const pybind11::object& obj, const std::string& name,
                                                                  bool finite = false) {
  pybind11::array a = as_numeric_array(obj, name);
  if (a.ndim() != 2 || a.shape(1) != C)
    throw std::invalid_argument(name + ": expected an (N, " + std::to_string(C) + ") array, got " + describe(a));
  require_point_budget(a.shape(0), name);
  const auto d = DoubleArray::ensure(a);
  Eigen::Matrix<double, Eigen::Dynamic, C, Eigen::RowMajor> M(static_cast<Eigen::Index>(d.shape(0)), C);
  if (M.rows() > 0) std::memcpy(M.data(), d.data(), sizeof(double) * static_cast<size_t>(M.size()));
  if (finite) require_finite(M.data(), static_cast<size_t>(M.size()), name);
  return M;
}

// An (N,) numeric array as a fixed-size float64 vector.
template <int N>
Eigen::Matrix<double, N, 1> vector_of(const pybind11::object& obj, const std::string& name) {
  pybind11::array a = as_numeric_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != N)
    throw std::invalid_argument(name + ": expected shape (" + std::to_string(N) + ",), got " + describe(a));
  const auto d = DoubleArray::ensure(a);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(d.data());
}

// An R x C numeric array as a fixed-size float64 matrix.
template <int R, int C>
Eigen::Matrix<double, R, C> matrix_of(const pybind11::object& obj, const std::string& name) {
  pybind11::array a = as_numeric_array(obj, name);
  if (a.ndim() != 2 || a.shape(0) != R || a.shape(1) != C)
    throw std::invalid_argument(name + ": expected a " + std::to_string(R) + "x" + std::to_string(C) + " matrix, got " +
                                describe(a));
  const auto d = DoubleArray::ensure(a);
  Eigen::Matrix<double, R, C> M;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) M(r, c) = d.at(r, c);
  return M;
}
// An (N, 4, 4) array as N poses (what: how the message names them, e.g. "poses").
inline std::vector<Eigen::Matrix4d> pose_stack(const DoubleArray& a, const std::string& name, const std::string& what) {
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    throw std::invalid_argument(name + ": expected an (N, 4, 4) array of " + what + ", got " + describe(a));
  std::vector<Eigen::Matrix4d> poses(static_cast<size_t>(a.shape(0)));
  for (size_t i = 0; i < poses.size(); ++i)
    poses[i] = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data() + 16 * i);
  return poses;
}
// The value named `key` among `choices`; otherwise "<name>: expected 'a', 'b' or 'c', got 'key'".
template <typename E>
E parse_choice(const std::string& key, const std::string& name,
               std::initializer_list<std::pair<const char*, E>> choices) {
  std::string expected;
  size_t i = 0;
  for (const auto& choice : choices) {
    if (key == choice.first) return choice.second;
    expected += (i == 0 ? "'" : i + 1 == choices.size() ? " or '" : ", '") + std::string(choice.first) + "'";
    ++i;
  }
  throw std::invalid_argument(name + ": expected " + expected + ", got '" + key + "'");
}
}  // namespace posemotion::bindings
