// Render speed of the C++ rasterizer without Python (for profiling with perf): the LINEMOD
// "ape" (tests/data/lmo_sample/models/obj_000001.ply, 11,678 faces) and the larger LM-O models
// at 640x480 over template viewpoints at 0.6 m and 0.3 m, per output set. Prints renders per
// CPU-second of this thread (the per-core rate, robust to other load on a shared machine).
//
//   build/bench/tests/benchmarks/bench_render [views] [repeats] [model ...]
#include <time.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "io/mesh.hpp"
#include "render/renderer.hpp"
#include "render/views.hpp"

using namespace posemotion;

namespace {
// FNV-1a over every output buffer: equal checksums across builds mean bit-identical renders.
template <typename T>
void fnv(uint64_t& h, const std::vector<T>& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (size_t i = 0; i < v.size() * sizeof(T); ++i) h = (h ^ p[i]) * 1099511628211ull;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  const int n_dirs = argc > 1 ? std::atoi(argv[1]) : 100;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  std::vector<std::string> models;
  for (int i = 3; i < argc; ++i) models.push_back(argv[i]);
  if (models.empty()) models.push_back("obj_000001");
  const render::Intrinsics K{572.4114, 573.57043, 325.2611, 242.04899, 0.0};
  std::printf("%-12s %6s %5s %-28s %10s %9s %16s\n", "model", "faces", "r (m)", "outputs", "per CPU-s", "mean px",
              "checksum");
  for (const std::string& name : models) {
    const io::Mesh mesh =
        io::load_mesh(std::string(POSEMOTION_SOURCE_DIR) + "/tests/data/lmo_sample/models/" + name + ".ply", 0.001);
    const render::Renderer renderer(mesh);
    for (double radius : {0.6, 0.3}) {
      render::ViewSpec spec;
      spec.n = n_dirs;
      spec.radii = {radius};
      spec.inplane = {-M_PI / 6, 0.0, M_PI / 6};
      const render::ViewSet views = render::sample_views(spec);
      struct Case {
        const char* name;
        bool normals, color, cull;
      };
      for (const Case c :
           {Case{"all (depth, normals, colour)", true, true, false}, Case{"depth + mask", false, false, false},
            Case{"colour, cull auto (training)", false, true, true}}) {
        render::RenderOptions o;
        o.normals = c.normals;
        o.color = c.color;
        o.auto_cull = c.cull;
        double best = 1e30;
        int64_t pixels = 0;
        uint64_t hash = 1469598103934665603ull;
        for (int rep = 0; rep < repeats; ++rep) {
          const double t0 = thread_cpu_seconds();
          pixels = 0;
          for (const auto& T : views.T_cam_obj) pixels += renderer.render(T, K, o).pixel_count();
          best = std::min(best, thread_cpu_seconds() - t0);
        }
        for (const auto& T : views.T_cam_obj) {
          const render::RenderResult r = renderer.render(T, K, o);
          const std::vector<int> box{r.x0, r.y0, r.width, r.height};
          fnv(hash, box);
          fnv(hash, r.depth);
          fnv(hash, r.depth_mm);
          fnv(hash, r.mask);
          fnv(hash, r.normals);
          fnv(hash, r.color);
        }
        const double n = static_cast<double>(views.T_cam_obj.size());
        std::printf("%-12s %6lld %5.2f %-28s %10.0f %9.0f %016llx\n", name.c_str(),
                    static_cast<long long>(renderer.face_count()), radius, c.name, n / best,
                    static_cast<double>(pixels) / n, static_cast<unsigned long long>(hash));
      }
    }
  }
  return 0;
}
