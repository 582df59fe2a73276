// Bindings of the pose component (cpp/pose): pose from a LINEMOD match, in-plane roll,
// position from depth (eq. 3.26), 3-D non-maximum suppression, the colour checks, the
// verification and the depth refinement of hypotheses.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "pose/align_corner.hpp"
#include "pose/color_check.hpp"
#include "pose/color_samples.hpp"
#include "pose/depth_refine.hpp"
#include "pose/feature_depth.hpp"
#include "pose/inplane_roll.hpp"
#include "pose/nms3d.hpp"
#include "pose/pose_from_match.hpp"
#include "pose/verify.hpp"

namespace py = pybind11;

namespace posemotion::bindings {
namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// An HxW uint16 depth array (millimetres) seen as a CV_16UC1 cv::Mat without a copy; `array`
// keeps the (C-contiguous) data alive while `mat` is used.
struct DepthView {
  py::array_t<uint16_t, py::array::c_style> array;
  cv::Mat mat;
};

DepthView depth_view(const py::array& depth) {
  if (!depth.dtype().is(py::dtype::of<uint16_t>()) || depth.ndim() != 2 || depth.shape(0) == 0 || depth.shape(1) == 0)
    throw std::invalid_argument("depth: expected a non-empty HxW uint16 image (millimetres), got " + describe(depth));
  require_image_budget(depth, "depth");
  DepthView v{py::array_t<uint16_t, py::array::c_style>::ensure(depth), cv::Mat()};
  v.mat = cv::Mat(static_cast<int>(v.array.shape(0)), static_cast<int>(v.array.shape(1)), CV_16U,
                  const_cast<uint16_t*>(v.array.data()));
  return v;
}

std::vector<cv::Point> to_pixels(const py::array_t<int, py::array::c_style | py::array::forcecast>& px) {
  if (px.ndim() != 2 || px.shape(1) != 2) throw std::invalid_argument("pixels: expected an (N, 2) array of (x, y)");
  std::vector<cv::Point> out(static_cast<size_t>(px.shape(0)));
  auto r = px.unchecked<2>();
  for (py::ssize_t i = 0; i < px.shape(0); ++i) out[static_cast<size_t>(i)] = cv::Point(r(i, 0), r(i, 1));
  return out;
}

std::vector<cv::Point2d> to_points2d(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                                     const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 2) throw std::invalid_argument(std::string(name) + ": expected an (N, 2) array");
  std::vector<cv::Point2d> out(static_cast<size_t>(a.shape(0)));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[static_cast<size_t>(i)] = cv::Point2d(r(i, 0), r(i, 1));
  return out;
}

cv::Point2d to_point2d(const Eigen::Vector2d& v) { return cv::Point2d(v.x(), v.y()); }

// An HxWx3 uint8 colour image as a C-contiguous array; any other dtype or shape is a
// ValueError naming the argument (not pybind's TypeError about overloads).
py::array_t<uint8_t, py::array::c_style> color_image(const py::array& a) {
  if (!a.dtype().is(py::dtype::of<uint8_t>()) || a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) == 0 || a.shape(1) == 0)
    throw std::invalid_argument("color: expected an HxWx3 uint8 image, got dtype " + std::string(py::str(a.dtype())) +
                                " and " + std::to_string(a.ndim()) + " dimensions");
  require_image_budget(a, "color");
  return py::array_t<uint8_t, py::array::c_style>::ensure(a);
}

// A cv::Mat header on a checked colour image (which must outlive it).
cv::Mat color_mat(const py::array_t<uint8_t, py::array::c_style>& c) {
  return cv::Mat(static_cast<int>(c.shape(0)), static_cast<int>(c.shape(1)), CV_8UC3, const_cast<uint8_t*>(c.data()));
}

}  // namespace

void bind_pose(py::module_& m) {
  using namespace posemotion::pose;
  py::class_<RollEstimate>(m, "RollEstimate",
                           "Residual in-plane roll (eq. 3.9) from unquantised gradient orientations.")
      .def_readonly("theta", &RollEstimate::theta, "radians, counter-clockwise in the image (y down)")
      .def_readonly("resultant", &RollEstimate::resultant, "agreement of the orientation pairs in [0, 1]")
      .def_readonly("inliers", &RollEstimate::inliers)
      .def("__repr__", [](const RollEstimate& r) {
        return "RollEstimate(theta=" + std::to_string(r.theta) + ", resultant=" + std::to_string(r.resultant) +
               ", inliers=" + std::to_string(r.inliers) + ")";
      });
  m.def("estimate_inplane_roll", &estimate_inplane_roll, py::arg("template_angles"), py::arg("scene_angles"),
        py::arg("inlier_band") = 0.3927,
        "Residual in-plane roll from pairs of gradient orientations (radians, modulo pi).");
  m.def(
      "gradient_angles_at",
      [](const py::array& color_in, const py::array& pixels, double min_magnitude) {
        const auto color = color_image(color_in);
        const cv::Mat img = color_mat(color);
        const auto px = to_pixels(pixels);
        std::vector<double> out;
        {
          py::gil_scoped_release release;
          out = gradient_angles_at(img, px, min_magnitude);
        }
        return py::array_t<double>(static_cast<py::ssize_t>(out.size()), out.data());
      },
      py::arg("color"), py::arg("pixels"), py::arg("min_magnitude") = 10.0,
      "Unquantised gradient orientation atan2(gy, gx) (radians, y down) at (N, 2) pixels (x, y); NaN where weak.");

  m.def(
      "gradient_angle_image",
      [](const py::array& color_in, double min_magnitude) {
        const auto color = color_image(color_in);
        const cv::Mat img = color_mat(color);
        py::array_t<double> out({color.shape(0), color.shape(1)});
        cv::Mat into(img.rows, img.cols, CV_64FC1, out.mutable_data());
        {
          py::gil_scoped_release release;
          gradient_angle_image(img, min_magnitude, cv::Rect(), &into);
        }
        return out;
      },
      py::arg("color"), py::arg("min_magnitude") = 10.0,
      "gradient_angles_at for every pixel: HxW float64 radians, NaN where weak or within 3 px of the border.");

  m.def(
      "gradient_doubled_image",
      [](const py::array& color_in, double min_magnitude) {
        const auto color = color_image(color_in);
        const cv::Mat img = color_mat(color);
        py::array_t<float> out({color.shape(0), color.shape(1), py::ssize_t{2}});
        cv::Mat into(img.rows, img.cols, CV_32FC2, out.mutable_data());
        {
          py::gil_scoped_release release;
          gradient_doubled_image(img, min_magnitude, cv::Rect(), &into);
        }
        return out;
      },
      py::arg("color"), py::arg("min_magnitude") = 10.0,
      "The doubled-angle vector (cos 2a, sin 2a) of gradient_angle_image's orientation a at every pixel, "
      "without trigonometry: HxWx2 float32, NaN where weak or within 3 px of the border.");

  m.def(
      "align_corner_and_roll",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& scene_angles,
         const py::array& feature_xy, const std::vector<double>& feature_angles, const Eigen::Vector2d& pivot,
         const Eigen::Vector2d& corner, int radius, int roll_iterations) {
        if (scene_angles.ndim() != 2) throw std::invalid_argument("scene_angles: expected an HxW float64 image");
        const cv::Mat A(static_cast<int>(scene_angles.shape(0)), static_cast<int>(scene_angles.shape(1)), CV_64F,
                        const_cast<double*>(scene_angles.data()));
        const auto xy = to_points2d(feature_xy, "feature_xy");
        CornerRoll r;
        {
          py::gil_scoped_release release;
          r = align_corner_and_roll(A, xy, feature_angles, to_point2d(pivot), to_point2d(corner), radius,
                                    roll_iterations);
        }
        return py::make_tuple(Eigen::Vector2d(r.corner.x, r.corner.y), r.roll, r.quality);
      },
      py::arg("scene_angles"), py::arg("feature_xy"), py::arg("feature_angles"), py::arg("pivot"), py::arg("corner"),
      py::arg("radius") = 3, py::arg("roll_iterations") = 6,
      "Box corner and in-plane roll of a match (section 3.4.3): -> (corner (2,), roll radians, quality; -1 = none).");

  m.def(
      "align_corners_and_rolls",
      [](const py::array& scene_orientations_in, const std::vector<py::array>& feature_xy,
         const std::vector<std::vector<double>>& feature_angles,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& pivots,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& corners, int radius, int roll_iterations,
         int threads) {
        // The angle image as float64, the doubled-angle image as float32 (converted if need be).
        const bool doubled = scene_orientations_in.ndim() == 3 && scene_orientations_in.shape(2) == 2;
        if (scene_orientations_in.ndim() != 2 && !doubled)
          throw std::invalid_argument(
              "scene_orientations: expected an HxW float64 angle image or an HxWx2 float32 doubled-angle image");
        py::array scene_orientations =
            doubled ? py::array(
                          py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(scene_orientations_in))
                    : py::array(py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(
                          scene_orientations_in));
        if (!scene_orientations) throw std::invalid_argument("scene_orientations: expected a numeric array");
        const size_t n = feature_xy.size();
        if (feature_angles.size() != n)
          throw std::invalid_argument("feature_angles: expected one angle list per feature list (" + std::to_string(n) +
                                      "), got " + std::to_string(feature_angles.size()));
        const std::vector<cv::Point2d> pv = to_points2d(pivots, "pivots"), cs = to_points2d(corners, "corners");
        if (pv.size() != n || cs.size() != n)
          throw std::invalid_argument("pivots, corners: expected one (x, y) per feature list (" + std::to_string(n) +
                                      ")");
        const cv::Mat A(static_cast<int>(scene_orientations.shape(0)), static_cast<int>(scene_orientations.shape(1)),
                        doubled ? CV_32FC2 : CV_64FC1, const_cast<void*>(scene_orientations.data()));
        std::vector<std::vector<cv::Point2d>> xy(n);
        std::vector<AlignJob> jobs(n);
        for (size_t i = 0; i < n; ++i) {
          xy[i] = to_points2d(feature_xy[i], "feature_xy");
          jobs[i] = AlignJob{&xy[i], &feature_angles[i], pv[i], cs[i]};
        }
        const int n_threads = thread_count(threads, "threads");
        std::vector<CornerRoll> r;
        {
          py::gil_scoped_release release;
          r = align_corners_and_rolls(A, jobs, radius, roll_iterations, n_threads);
        }
        Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> corner(static_cast<Eigen::Index>(n), 2);
        Eigen::VectorXd roll(static_cast<Eigen::Index>(n)), quality(static_cast<Eigen::Index>(n));
        for (size_t i = 0; i < n; ++i) {
          const auto k = static_cast<Eigen::Index>(i);
          corner(k, 0) = r[i].corner.x;
          corner(k, 1) = r[i].corner.y;
          roll(k) = r[i].roll;
          quality(k) = r[i].quality;
        }
        return py::make_tuple(corner, roll, quality);
      },
      py::arg("scene_orientations"), py::arg("feature_xy"), py::arg("feature_angles"), py::arg("pivots"),
      py::arg("corners"), py::arg("radius") = 3, py::arg("roll_iterations") = 6, py::arg("threads") = 0,
      "align_corner_and_roll for many matches on `threads` threads (0: all) with the GIL released, on the angle "
      "image or the doubled-angle image of gradient_doubled_image (a lookup per sample instead of two sines): "
      "-> (corners (N, 2), rolls (N,), qualities (N,)).");

  py::class_<OriginDepth>(m, "OriginDepth", "Depth of the object origin from the features' depths (eq. 3.26).")
      .def_readonly("z", &OriginDepth::z, "metres")
      .def_readonly("inlier_fraction", &OriginDepth::inlier_fraction)
      .def_readonly("inliers", &OriginDepth::inliers)
      .def_readonly("valid", &OriginDepth::valid);
  m.def("depth_from_features", &depth_from_features, py::arg("scene_depth_mm"), py::arg("template_feature_depth_mm"),
        py::arg("template_origin_depth_mm"), py::arg("tolerance_mm") = 15.0,
        "Origin depth (m) = mean over inlier features of scene depth minus the feature's depth below the origin "
        "at training (eq. 3.26), inliers within tolerance_mm of the median.");

  m.def(
      "color_agreements",
      [](const render::Renderer& renderer, const DoubleArray& T, const Eigen::Matrix3d& K, const py::array& color,
         int samples, double grey_saturation, double hue_tolerance_deg, double resolution, int threads) {
        const auto rgb = color_image(color);
        const cv::Mat image = color_mat(rgb);
        const std::vector<Eigen::Matrix4d> poses = pose_stack(T, "T_cam_obj", "poses");
        const render::Intrinsics k = render::intrinsics_from_matrix(K);
        const ColorCheckOptions o{samples, grey_saturation, hue_tolerance_deg, resolution};
        validate_color_check(o);
        const int n_threads = thread_count(threads, "threads");
        std::vector<double> out;
        {
          py::gil_scoped_release release;
          out = color_agreements(renderer, poses, k, image, o, n_threads);
        }
        return py::array_t<double>(static_cast<py::ssize_t>(out.size()), out.data());
      },
      py::arg("renderer"), py::arg("T_cam_obj"), py::arg("K"), py::arg("color"), py::arg("samples") = 200,
      py::arg("grey_saturation") = 0.25, py::arg("hue_tolerance_deg") = 30.0, py::arg("resolution") = 1.0,
      py::arg("threads") = 0,
      "Colour agreement of the render at each of (N, 4, 4) poses with the HxWx3 uint8 RGB scene, on `threads` "
      "threads (0: all) with the GIL released: (N,) shares of agreeing silhouette samples. resolution in (0, 1]: "
      "the render's scale against the scene.");
  py::class_<ColorSampleBank>(m, "ColorSampleBank",
                              "The colour check from surface samples taken once per template set (thread-safe).")
      .def(py::init([](const render::Renderer& renderer, int samples, double grey_saturation, double hue_tolerance_deg,
                       double resolution) {
             return std::make_unique<ColorSampleBank>(
                 renderer, ColorCheckOptions{samples, grey_saturation, hue_tolerance_deg, resolution});
           }),
           py::arg("renderer"), py::arg("samples") = 200, py::arg("grey_saturation") = 0.25,
           py::arg("hue_tolerance_deg") = 30.0, py::arg("resolution") = 1.0, py::keep_alive<1, 2>(),
           "resolution in (0, 1]: the scale of the training renders the samples are taken from.")
      .def(
          "agreements",
          [](ColorSampleBank& bank, const py::array& template_ids, const DoubleArray& T_train,
             const DoubleArray& K_train, const DoubleArray& T, const Eigen::Matrix3d& K, const py::array& color,
             int threads) {
            const char kind = template_ids.dtype().kind();
            if (template_ids.ndim() != 1 || (kind != 'i' && kind != 'u'))
              throw std::invalid_argument("template_ids: expected an (N,) integer array, got " +
                                          describe(template_ids));
            const auto ids = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(template_ids);
            const std::vector<int64_t> keys(ids.data(), ids.data() + ids.shape(0));
            if (K_train.ndim() != 3 || K_train.shape(1) != 3 || K_train.shape(2) != 3)
              throw std::invalid_argument("K_train: expected an (N, 3, 3) array of intrinsics, got " +
                                          describe(K_train));
            std::vector<render::Intrinsics> kt(static_cast<size_t>(K_train.shape(0)));
            for (size_t i = 0; i < kt.size(); ++i) {
              try {
                kt[i] = render::intrinsics_from_matrix(
                    Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(K_train.data() + 9 * i));
              } catch (const std::invalid_argument& e) {  // "K: ..." of the i-th camera
                throw std::invalid_argument("K_train[" + std::to_string(i) + "]" + std::string(e.what()).substr(1));
              }
            }
            const std::vector<Eigen::Matrix4d> train = pose_stack(T_train, "T_train", "training poses");
            const std::vector<Eigen::Matrix4d> poses = pose_stack(T, "T_cam_obj", "poses");
            const auto rgb = color_image(color);
            const cv::Mat image = color_mat(rgb);
            const render::Intrinsics k = render::intrinsics_from_matrix(K);
            const int n_threads = thread_count(threads, "threads");
            std::vector<double> out;
            {
              py::gil_scoped_release release;
              out = bank.agreements(keys, train, kt, poses, k, image, n_threads);
            }
            return py::array_t<double>(static_cast<py::ssize_t>(out.size()), out.data());
          },
          py::arg("template_ids"), py::arg("T_train"), py::arg("K_train"), py::arg("T_cam_obj"), py::arg("K"),
          py::arg("color"), py::arg("threads") = 0,
          "(N,) colour agreements of hypotheses placed at (N, 4, 4) T_cam_obj, each with the samples of its template "
          "set (learnt at T_train[k] with K_train[k]; taken on first use) against the HxWx3 uint8 RGB scene.")
      .def("__len__", &ColorSampleBank::size, "Template sets whose samples are held.");
  m.def(
      "color_agreement",
      [](const py::array& scene, const py::array& model, double grey_saturation, double hue_tolerance_deg) {
        auto pixels = [](const py::array& a, const char* name) {
          if (!a.dtype().is(py::dtype::of<uint8_t>()) || a.ndim() != 2 || a.shape(1) != 3)
            throw std::invalid_argument(std::string(name) + ": expected an (N, 3) uint8 array, got " + describe(a));
          const auto c = py::array_t<uint8_t, py::array::c_style>::ensure(a);
          std::vector<cv::Vec3b> out(static_cast<size_t>(c.shape(0)));
          std::memcpy(out.data(), c.data(), out.size() * 3);
          return out;
        };
        const std::vector<cv::Vec3b> s = pixels(scene, "scene_rgb"), m = pixels(model, "model_rgb");
        const ColorCheckOptions o{1, grey_saturation, hue_tolerance_deg, 1.0};
        validate_color_check(o);
        py::gil_scoped_release release;
        return color_agreement(s, m, o);
      },
      py::arg("scene_rgb"), py::arg("model_rgb"), py::arg("grey_saturation") = 0.25,
      py::arg("hue_tolerance_deg") = 30.0,
      "Share of (N, 3) uint8 RGB pixel pairs whose colours agree (both unsaturated, or saturated with close hues).");
  m.def(
      "verify_agreements",
      [](const render::Renderer& renderer, const DoubleArray& T, const Eigen::Matrix3d& K, const py::array& color,
         const py::array& depth, const py::array& doubled, double tolerance, bool colored, double min_visible_share,
         int ring_inner, int ring_outer, int threads) {
        const auto rgb = color_image(color);
        const cv::Mat image = color_mat(rgb);
        const DepthView d = depth_view(depth);
        const cv::Mat& depth_mm = d.mat;
        if (doubled.ndim() != 3 || doubled.shape(2) != 2 || !doubled.dtype().is(py::dtype::of<float>()))
          throw std::invalid_argument("doubled: expected an HxWx2 float32 doubled-angle image, got " +
                                      describe(doubled));
        auto a = py::array_t<float, py::array::c_style>::ensure(doubled);
        const cv::Mat dbl(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_32FC2,
                          const_cast<float*>(a.data()));
        const std::vector<Eigen::Matrix4d> poses = pose_stack(T, "T_cam_obj", "poses");
        const render::Intrinsics k = render::intrinsics_from_matrix(K);
        VerifyOptions o;
        o.tolerance = tolerance;
        o.color = colored;
        o.min_visible_share = min_visible_share;
        o.ring_inner = ring_inner;
        o.ring_outer = ring_outer;
        validate_verify(o);
        const int n_threads = thread_count(threads, "threads");
        std::vector<Agreement> out;
        {
          py::gil_scoped_release release;
          out = verify_agreements(renderer, poses, k, image, depth_mm, dbl, o, n_threads);
        }
        py::array_t<double> result({static_cast<py::ssize_t>(out.size()), static_cast<py::ssize_t>(5)});
        auto r = result.mutable_unchecked<2>();
        for (size_t i = 0; i < out.size(); ++i) {
          const auto j = static_cast<py::ssize_t>(i);
          r(j, 0) = out[i].depth;
          r(j, 1) = out[i].edges;
          r(j, 2) = out[i].color;
          r(j, 3) = out[i].visible;
          r(j, 4) = out[i].silhouette;
        }
        return result;
      },
      py::arg("renderer"), py::arg("T_cam_obj"), py::arg("K"), py::arg("color"), py::arg("depth"), py::arg("doubled"),
      py::arg("tolerance"), py::arg("colored") = true, py::arg("min_visible_share") = 0.25, py::arg("ring_inner") = 2,
      py::arg("ring_outer") = 5, py::arg("threads") = 0,
      "Occlusion-aware agreements of the render at each of (N, 4, 4) poses with the RGB-D scene (the estimator's "
      "verification, posemotion.pose.verify) on `threads` threads (0: all) with the GIL released: (N, 5) columns "
      "depth, edges, colour (NaN when not colored), visible share, silhouette. tolerance in metres; depth HxW "
      "uint16 mm; doubled the HxWx2 float32 image of gradient_doubled_image.");
  m.def(
      "refine_depth",
      [](const render::Renderer& check, const render::Renderer& model, const DoubleArray& T, const Eigen::Matrix3d& K,
         const py::array& depth, double tolerance, double gate, const std::vector<double>& gate_schedule,
         int model_points, int window, int max_iterations, double max_turn_deg, int ray_shift_iterations,
         double min_visible_share, bool compare_agreement, double max_ray_shift, int threads) {
        const DepthView d = depth_view(depth);
        const cv::Mat& depth_mm = d.mat;
        const std::vector<Eigen::Matrix4d> poses = pose_stack(T, "T_cam_obj", "poses");
        DepthRefineOptions o;
        o.tolerance = tolerance;
        o.gate = gate;
        o.gate_schedule = gate_schedule;
        o.model_points = model_points;
        o.window = window;
        o.max_iterations = max_iterations;
        o.max_turn_rad = max_turn_deg * kRadiansPerDegree;
        o.ray_shift_iterations = ray_shift_iterations;
        o.min_visible_share = min_visible_share;
        o.compare_agreement = compare_agreement;
        o.max_ray_shift = max_ray_shift;
        if (!(std::isfinite(max_turn_deg) && max_turn_deg > 0.0))
          throw std::invalid_argument("max_turn_deg: expected a positive angle in degrees, got " +
                                      std::to_string(max_turn_deg));
        validate_depth_refine(o);
        render::intrinsics_from_matrix(K);  // names a bad K before any work
        const int n_threads = thread_count(threads, "threads");
        std::vector<DepthRefinement> out;
        {
          py::gil_scoped_release release;
          out = refine_depth(check, model, poses, K, depth_mm, o, n_threads);
        }
        const auto n = static_cast<py::ssize_t>(out.size());
        py::array_t<double> poses_out({n, static_cast<py::ssize_t>(4), static_cast<py::ssize_t>(4)});
        py::array_t<double> fraction(n), rmse(n), fitness(n);
        py::array_t<bool> accepted(n);
        auto P = poses_out.mutable_unchecked<3>();
        for (py::ssize_t i = 0; i < n; ++i) {
          const DepthRefinement& r = out[static_cast<size_t>(i)];
          for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) P(i, a, b) = r.T_cam_obj(a, b);
          fraction.mutable_at(i) = r.depth_fraction;
          accepted.mutable_at(i) = r.icp_accepted;
          rmse.mutable_at(i) = r.icp_ran ? r.icp_rmse : std::numeric_limits<double>::quiet_NaN();
          fitness.mutable_at(i) = r.icp_ran ? r.icp_fitness : std::numeric_limits<double>::quiet_NaN();
        }
        py::dict result;
        result["T_cam_obj"] = poses_out;
        result["depth_fraction"] = fraction;
        result["icp_accepted"] = accepted;
        result["icp_rmse"] = rmse;
        result["icp_fitness"] = fitness;
        return result;
      },
      py::arg("check"), py::arg("model"), py::arg("T_cam_obj"), py::arg("K"), py::arg("depth"), py::arg("tolerance"),
      py::arg("gate"), py::arg("gate_schedule") = std::vector<double>{1.0, 0.5, 0.25}, py::arg("model_points") = 1000,
      py::arg("window") = 2, py::arg("max_iterations") = 15, py::arg("max_turn_deg") = 10.0,
      py::arg("ray_shift_iterations") = 2, py::arg("min_visible_share") = 0.25, py::arg("compare_agreement") = true,
      py::arg("max_ray_shift") = std::numeric_limits<double>::infinity(), py::arg("threads") = 0,
      "Depth refinement (posemotion.pose.refine) of each of (N, 4, 4) poses against the HxW uint16 depth (mm) on "
      "`threads` threads (0: all) with the GIL released: `check` renders the depth comparisons, `model` the ICP "
      "source. tolerance and gate in metres. A dict of arrays: T_cam_obj (N, 4, 4), depth_fraction, icp_accepted, "
      "icp_rmse and icp_fitness (NaN where ICP did not run). compare_agreement=False: ICP is kept when it turns "
      "at most max_turn_deg, without comparing depth agreements (depth_fraction NaN). A ray shift beyond "
      "max_ray_shift (metres) is not made.");
  m.def(
      "visible_model_points",
      [](const render::Renderer& model, const Eigen::Matrix4d& T, const Eigen::Matrix3d& K, std::pair<int, int> size,
         const py::object& depth, double tolerance, int max_points) {
        if (!T.allFinite()) throw std::invalid_argument("T_cam_obj: expected a finite 4x4 pose");
        render::intrinsics_from_matrix(K);
        if (size.first <= 0 || size.second <= 0)
          throw std::invalid_argument("size: expected positive (width, height), got (" + std::to_string(size.first) +
                                      ", " + std::to_string(size.second) + ")");
        DepthView d;
        if (!depth.is_none()) {
          const py::array a = py::array::ensure(depth);
          if (!a || a.ndim() != 2 || a.shape(0) != size.second || a.shape(1) != size.first)
            throw std::invalid_argument("depth: expected an HxW uint16 image (millimetres) of size " +
                                        std::to_string(size.first) + " x " + std::to_string(size.second) + ", got " +
                                        (a ? describe(a) : std::string("a non-array")));
          d = depth_view(a);
        }
        const cv::Mat& depth_mm = d.mat;
        if (!(std::isfinite(tolerance) && tolerance > 0.0))
          throw std::invalid_argument("tolerance: expected a positive distance in metres, got " +
                                      std::to_string(tolerance));
        py::gil_scoped_release release;
        return visible_model_points(model, T, K, size.first, size.second, depth_mm, tolerance, max_points);
      },
      py::arg("model"), py::arg("T_cam_obj"), py::arg("K"), py::arg("size"), py::arg("depth") = py::none(),
      py::arg("tolerance") = 0.01, py::arg("max_points") = 1000,
      "(M, 3) model points (object frame, metres) of the surface rendered at T_cam_obj in a (width, height) image, "
      "spread evenly down to max_points; with the HxW uint16 depth (mm), those hidden by more than tolerance "
      "(metres) are left out.");
  m.def(
      "feature_depth_check",
      [](const py::array& depth, const py::array_t<double, py::array::c_style | py::array::forcecast>& xy,
         const std::vector<double>& feature_depth_mm, double z_train_mm, double tolerance_mm, int window) {
        const DepthView d = depth_view(depth);
        const cv::Mat& image = d.mat;
        const std::vector<cv::Point2d> points = to_points2d(xy, "xy");
        FeatureDepthCheck c{};
        {
          py::gil_scoped_release release;
          c = feature_depth_check(image, points, feature_depth_mm, z_train_mm, tolerance_mm, window);
        }
        return py::make_tuple(c.z, c.fraction);
      },
      py::arg("depth"), py::arg("xy"), py::arg("feature_depth_mm"), py::arg("z_train_mm"), py::arg("tolerance_mm"),
      py::arg("window") = 2,
      "Feature-depth check: (origin depth z in metres or NaN, share of features whose expected depth the scene "
      "meets within tolerance_mm in a (2 window + 1)^2 neighbourhood).");

  py::class_<TemplateView>(m, "TemplateView", "What a template set knows of its training view.")
      .def(py::init(
               [](const Eigen::Matrix4d& T_cam_obj, const Eigen::Matrix3d& K, const Eigen::Vector2d& box_origin_px) {
                 TemplateView v;
                 v.T_cam_obj = T_cam_obj;
                 v.K = K;
                 v.box_origin_px = box_origin_px;
                 return v;
               }),
           py::arg("T_cam_obj"), py::arg("K"), py::arg("box_origin_px"))
      .def_readwrite("T_cam_obj", &TemplateView::T_cam_obj)
      .def_readwrite("K", &TemplateView::K)
      .def_readwrite("box_origin_px", &TemplateView::box_origin_px);
  m.def("pose_from_match", &pose_from_match, py::arg("view"), py::arg("x"), py::arg("y"), py::arg("K"),
        py::arg("roll") = 0.0, py::arg("pivot_px") = Eigen::Vector2d::Zero(),
        py::arg("z_origin") = std::numeric_limits<double>::quiet_NaN(),
        "T_cam_obj (metres) from a match at box top-left (x, y): orientation by eq. 3.7-3.9 plus the ray "
        "correction, position on the origin's ray at depth z_origin (NaN: the template's distance scaled by the "
        "focal-length ratio).");
  m.def("origin_pixel_from_match", &origin_pixel_from_match, py::arg("view"), py::arg("x"), py::arg("y"),
        py::arg("roll") = 0.0, py::arg("pivot_px") = Eigen::Vector2d::Zero());
  m.def("nms_3d", &nms_3d, py::arg("positions"), py::arg("scores"), py::arg("class_ids"), py::arg("radius_per_class"),
        "Indices of the hypotheses kept (best first): same-class origins closer than the radius are merged.");
}
}  // namespace posemotion::bindings
