// Where the time of training goes (profiling with perf): for each LM-O model and modality
// set, CPU milliseconds per view of the render alone and of train_views on one thread (render +
// feature extraction), so the feature-extraction share is their difference; then the wall rate
// of train_views on 2 threads.
//
//   build/bench/tests/benchmarks/bench_training_cpp [views] [model ...]
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "io/mesh.hpp"
#include "render/views.hpp"
#include "training/train_views.hpp"

using namespace posemotion;

namespace {
double cpu_seconds(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
// FNV-1a over every feature of every set: equal before and after a change of the
// feature extraction means the same templates.
unsigned long long feature_hash(const linemod::Detector& d) {
  unsigned long long h = 1469598103934665603ull;
  auto mix = [&](long long v) {
    h ^= static_cast<unsigned long long>(v);
    h *= 1099511628211ull;
  };
  for (const auto& set : d.template_sets())
    for (const auto& t : set.templates)
      for (const auto& f : t.features) {
        mix(f.x), mix(f.y), mix(f.label), mix(f.depth_mm);
        float a = f.angle;
        int bits;
        static_assert(sizeof(bits) == sizeof(a), "float is 32-bit");
        std::memcpy(&bits, &a, sizeof(bits));
        mix(bits);
      }
  return h;
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  std::vector<std::string> models;
  for (int i = 2; i < argc; ++i) models.push_back(argv[i]);
  if (models.empty()) models = {"obj_000001", "obj_000008", "obj_000005"};
  const render::Intrinsics K{572.4114, 573.57043, 325.2611, 242.04899, 0.0};
  render::ViewSpec spec;
  spec.n = n;
  spec.radii = {0.6};
  const std::vector<Eigen::Matrix4d> views = render::sample_views(spec).T_cam_obj;
  std::printf("%-11s %6s %-16s %10s %12s %16s %13s %16s %18s\n", "model", "faces", "modalities", "render ms",
              "features ms", "1 thr sets/CPU-s", "2 thr sets/s", "2 thr sets/CPU-s", "feature hash");
  for (const std::string& name : models) {
    const render::Renderer renderer(
        io::load_mesh(std::string(POSEMOTION_SOURCE_DIR) + "/tests/data/lmo_sample/models/" + name + ".ply", 0.001));
    training::TrainOptions o;
    o.render.auto_cull = true;
    o.render.normals = false;
    double t0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
    for (const auto& T : views) renderer.render(T, K, o.render);
    const double render_ms = 1e3 * (cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - t0) / n;
    for (const bool normals : {false, true}) {
      linemod::Settings s;
      if (normals) s.modalities = {linemod::Modality::ColorGradient, linemod::Modality::DepthNormal};
      linemod::Detector one(s), two(s);
      o.threads = 1;
      t0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
      training::train_views(one, renderer, "x", K, views, o);
      const double one_ms = 1e3 * (cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - t0) / n;
      o.threads = 2;
      const auto w0 = std::chrono::steady_clock::now();
      t0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
      training::train_views(two, renderer, "x", K, views, o);
      const double two_cpu = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - t0;
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      std::printf("%-11s %6lld %-16s %10.2f %12.2f %16.0f %13.0f %16.0f %18llx\n", name.c_str(),
                  static_cast<long long>(renderer.face_count()), normals ? "gradient+normal" : "gradient", render_ms,
                  one_ms - render_ms, 1e3 / one_ms, n / wall, n / two_cpu, feature_hash(one));
    }
  }
  return 0;
}
