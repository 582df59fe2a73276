// Benchmark: posemotion's LINEMOD against OpenCV contrib's cv::linemod on the same real 640x480
// frames with the same templates (trained from the same masks: seeded random ellipses over the
// real RGB-D frames). Prints milliseconds per frame, preprocessing and matching separately.
//
// Preprocessing is measured as a match() with no templates (both libraries build all modality
// pyramids and linear memories first); matching = full match() minus that.
//
//   cmake -S . -B build/bench -DPOSEMOTION_BUILD_BENCHMARKS=ON -DPOSEMOTION_BUILD_PYTHON=OFF
//   cmake --build build/bench --target bench_linemod && build/bench/tests/benchmarks/bench_linemod [reps [max_sets
//   [dump]]]
//
// `dump` (a file path) writes every posemotion match (template, x, y, raw, similarity) per
// configuration, frame and thread count, so that two builds can be checked for identical results
// (`cmp` the files). PM_BENCH_SKIP_OPENCV=1 skips OpenCV's matching (for profiling runs under
// callgrind; OpenCV is still trained, because its refusals decide which masks are used).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/rgbd/linemod.hpp>
#include <random>
#include <string>
#include <vector>

#include "linemod/detector.hpp"
#include "linemod/response.hpp"

namespace lm = posemotion::linemod;
using Clock = std::chrono::steady_clock;

namespace {

struct View {
  cv::Mat bgr, rgb, depth;
};

View load(const std::string& rgb_path, const std::string& depth_path) {
  const std::string root = POSEMOTION_SOURCE_DIR;
  View v;
  v.bgr = cv::imread(root + "/" + rgb_path, cv::IMREAD_COLOR);
  v.depth = cv::imread(root + "/" + depth_path, cv::IMREAD_UNCHANGED);
  if (v.bgr.empty() || v.depth.empty() || v.depth.type() != CV_16U) {
    std::fprintf(stderr, "cannot read %s / %s\n", rgb_path.c_str(), depth_path.c_str());
    std::exit(1);
  }
  cv::cvtColor(v.bgr, v.rgb, cv::COLOR_BGR2RGB);
  return v;
}

Eigen::Matrix3d kinect_K() {
  Eigen::Matrix3d K;
  K << 572.4114, 0, 325.2611, 0, 573.57043, 242.04899, 0, 0, 1;
  return K;
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct Timing {
  double pre = 0, match = 0;
  double pre_cpu = 0, match_cpu = 0;  // thread CPU time (meaningful single-threaded only)
  size_t found = 0;
};

// CPU time of the calling thread (ms): on a shared machine the single-threaded runs are
// compared by this too, since wall time includes waiting for the other users' processes.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Best wall time of `reps` runs; `cpu` receives the best thread CPU time.
template <class F>
double best_of(int reps, F&& f, double* cpu = nullptr) {
  double best = 1e300, best_cpu = 1e300;
  for (int r = 0; r < reps; ++r) {
    const double c0 = thread_cpu_ms();
    const auto t0 = Clock::now();
    f();
    best = std::min(best, ms_since(t0));
    best_cpu = std::min(best_cpu, thread_cpu_ms() - c0);
  }
  if (cpu) *cpu = best_cpu;
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const int max_sets = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3000;  // quick runs: fewer sets
  FILE* dump = argc > 3 ? std::fopen(argv[3], "w") : nullptr;
  const char* skip_env = std::getenv("PM_BENCH_SKIP_OPENCV");
  const bool skip_opencv = skip_env && std::string(skip_env) == "1";
  cv::setNumThreads(1);  // OpenCV single-threaded (also inside posemotion's blur/Sobel calls)
  const std::vector<View> views = {
      load("tests/data/linemod_rgbd_frames/0000_rgb.png", "tests/data/linemod_rgbd_frames/0000_dep.png"),
      load("python/posemotion/data/bearing_rgbd/img0.png", "python/posemotion/data/bearing_rgbd/depth0.png"),
      load("tests/data/linemod_rgbd_frames/train_rgb.png", "tests/data/linemod_rgbd_frames/train_dep.png")};
  const Eigen::Matrix3d K = kinect_K();
  std::printf(
      "posemotion accumulation path: %s; OpenCV %s, cv::setNumThreads(1); best of %d runs per frame, "
      "mean over %zu real 640x480 frames\n\n",
      lm::accumulate_path(), CV_VERSION, reps, views.size());
  std::printf("%-22s %6s | %-17s | %-17s | %-17s | %8s %8s\n", "modalities", "sets", "posemotion 1 thr",
              "posemotion 2 thr", "OpenCV 1 thr", "cv/pm1", "cv/pm2");
  std::printf("%-22s %6s | %8s %8s | %8s %8s | %8s %8s | %8s %8s\n", "", "", "pre ms", "match ms", "pre ms", "match ms",
              "pre ms", "match ms", "total", "total");

  struct CpuRow {
    const char* name;
    int sets;
    Timing pm1, cv;
  };
  std::vector<CpuRow> cpu_rows;
  for (int with_normals = 0; with_normals < 2; ++with_normals) {
    lm::Settings s;
    if (with_normals) s.modalities = {lm::Modality::ColorGradient, lm::Modality::DepthNormal};
    lm::Detector ours(s), ours_empty(s);
    cv::Ptr<cv::linemod::Detector> theirs =
        with_normals ? cv::linemod::getDefaultLINEMOD() : cv::linemod::getDefaultLINE();
    cv::Ptr<cv::linemod::Detector> theirs_empty =
        with_normals ? cv::linemod::getDefaultLINEMOD() : cv::linemod::getDefaultLINE();
    std::mt19937 rng(2024);
    double train_ours = 0, train_theirs = 0;
    int trained = 0, attempts = 0;
    for (int n_sets : {100, 1000, 3000}) {
      if (n_sets > max_sets) break;
      // Same masks for both: ellipses over the real frames; a mask either library refuses is skipped.
      while (trained < n_sets && attempts < 20 * n_sets) {
        ++attempts;
        const View& v = views[rng() % views.size()];
        const int ax = 30 + static_cast<int>(rng() % 60), ay = 30 + static_cast<int>(rng() % 60);
        const int cx = ax + 20 + static_cast<int>(rng() % (640 - 2 * ax - 40));
        const int cy = ay + 20 + static_cast<int>(rng() % (480 - 2 * ay - 40));
        cv::Mat mask(v.rgb.size(), CV_8U, cv::Scalar(0));
        cv::ellipse(mask, cv::Point(cx, cy), cv::Size(ax, ay), 0, 0, 360, cv::Scalar(255), cv::FILLED);
        // OpenCV is trained on the mask's box plus a margin (as posemotion does internally);
        // its features are relative to the template, so the templates are the same.
        const cv::Rect box = cv::Rect(cx - ax - 40, cy - ay - 40, 2 * ax + 80, 2 * ay + 80) & cv::Rect(0, 0, 640, 480);
        std::vector<cv::Mat> src = {v.bgr(box).clone()};
        if (with_normals) src.push_back(v.depth(box).clone());
        auto t0 = Clock::now();
        const int a = theirs->addTemplate(src, "obj", mask(box).clone());
        const double ta = ms_since(t0);
        if (a < 0) continue;
        t0 = Clock::now();
        try {
          ours.add_template("obj", lm::Frame{v.rgb, with_normals ? v.depth : cv::Mat(), K}, mask);
        } catch (const std::invalid_argument&) {
          std::fprintf(stderr, "posemotion refused a mask OpenCV accepted; benchmark templates differ\n");
          return 1;
        }
        train_ours += ms_since(t0);
        train_theirs += ta;
        ++trained;
      }
      Timing t1, t2, tc;
      for (const View& v : views) {
        const lm::Frame f{v.rgb, with_normals ? v.depth : cv::Mat(), K};
        std::vector<cv::Mat> src = {v.bgr};
        if (with_normals) src.push_back(v.depth);
        std::vector<lm::Match> mo;
        std::vector<cv::linemod::Match> mc;
        for (int threads : {1, 2}) {
          ours.set_num_threads(threads);
          ours_empty.set_num_threads(threads);
          Timing& t = threads == 1 ? t1 : t2;
          double pre_cpu = 0, all_cpu = 0;
          const double pre = best_of(
              reps, [&] { ours_empty.match(f, 80.0f); }, &pre_cpu);
          const double all = best_of(
              reps, [&] { mo = ours.match(f, 80.0f); }, &all_cpu);
          t.pre += pre / views.size();
          t.match += std::max(0.0, all - pre) / views.size();
          t.pre_cpu += pre_cpu / views.size();
          t.match_cpu += std::max(0.0, all_cpu - pre_cpu) / views.size();
          t.found += mo.size();
          if (dump) {
            std::fprintf(dump, "# %s sets %d frame %zu threads %d matches %zu\n", with_normals ? "gn" : "g", trained,
                         static_cast<size_t>(&v - views.data()), threads, mo.size());
            for (const lm::Match& m : mo)
              std::fprintf(dump, "%d %d %d %d %.4f\n", m.template_id, m.x, m.y, m.raw, m.similarity);
          }
        }
        if (skip_opencv) continue;
        double pre_cpu = 0, all_cpu = 0;
        const double pre = best_of(
            reps, [&] { theirs_empty->match(src, 80.0f, mc); }, &pre_cpu);
        const double all = best_of(
            reps, [&] { theirs->match(src, 80.0f, mc); }, &all_cpu);
        tc.pre += pre / views.size();
        tc.match += std::max(0.0, all - pre) / views.size();
        tc.pre_cpu += pre_cpu / views.size();
        tc.match_cpu += std::max(0.0, all_cpu - pre_cpu) / views.size();
        tc.found += mc.size();
      }
      std::printf("%-22s %6d | %8.2f %8.2f | %8.2f %8.2f | %8.2f %8.2f | %7.2fx %7.2fx\n",
                  with_normals ? "gradients+normals" : "gradients", trained, t1.pre, t1.match, t2.pre, t2.match, tc.pre,
                  tc.match, (tc.pre + tc.match) / (t1.pre + t1.match), (tc.pre + tc.match) / (t2.pre + t2.match));
      cpu_rows.push_back({with_normals ? "gradients+normals" : "gradients", trained, t1, tc});
      std::fflush(stdout);
      if (n_sets == 3000)
        std::printf(
            "%-22s training ms/template: posemotion %.2f (full frame in, crops itself), OpenCV %.2f "
            "(given the crop); matches found (3 frames): posemotion %zu (after NMS), OpenCV %zu\n",
            "", train_ours / trained, train_theirs / trained, t1.found, tc.found);
    }
  }
  std::printf(
      "\nSingle-threaded runs by thread CPU time (ms per frame; not inflated by the other processes "
      "on the machine):\n");
  std::printf("%-22s %6s | %8s %8s | %8s %8s | %8s %8s\n", "modalities", "sets", "pm pre", "pm match", "cv pre",
              "cv match", "cv/pm", "match");
  for (const CpuRow& r : cpu_rows)
    std::printf("%-22s %6d | %8.2f %8.2f | %8.2f %8.2f | %7.2fx %7.2fx\n", r.name, r.sets, r.pm1.pre_cpu,
                r.pm1.match_cpu, r.cv.pre_cpu, r.cv.match_cpu,
                (r.cv.pre_cpu + r.cv.match_cpu) / (r.pm1.pre_cpu + r.pm1.match_cpu),
                r.cv.match_cpu / std::max(1e-9, r.pm1.match_cpu));
  if (dump) std::fclose(dump);
  return 0;
}
