#pragma once
// Deterministic CPU rasterizer of triangle meshes: depth, normals, colour and mask.
//
// Conventions (see camera.hpp for the projection): T_cam_obj maps object points into
// the camera frame (OpenCV: x right, y down, z forward). Depth is the camera-frame z
// of the nearest surface (not the range along the ray), in metres, 0 where there is
// none; depth_mm is round(1000 z) as uint16 (0 = no surface, also for z > 65.535 m).
//
// Method: vertices are transformed to the camera frame; triangles are clipped against
// the near plane z = znear in camera space (a triangle crossing it becomes one or two
// triangles, none is dropped or distorted); edge functions are evaluated in double
// precision with every shared edge evaluated in one canonical vertex order and ties
// broken by a fixed infinitesimal shift of the sample point, so that meshes are
// rasterised watertight (no gaps, no double coverage). 1/z is interpolated linearly in
// screen space, which is exact for planar triangles under perspective projection, and
// the z-buffer keeps the largest 1/z (first triangle in mesh order wins a tie).
// Normals and colours are then computed per visible pixel (deferred) from the exact
// ray-triangle barycentrics, which are perspective-correct by construction.
//
// Speed (raster.hpp, renderer.cpp): the raster pass writes only 1/z and the face id; its
// inner loop runs over 4 pixels with AVX2 when the CPU has it (bit-identical to the scalar
// loop); faces without a pixel centre in their box are rejected with integers before any
// set-up; faces seen from the back are drawn after the others and dropped without set-up
// when their few pixels already hold a nearer surface (exact; the tie rule makes the
// result independent of the drawing order). Only the requested outputs are computed.
//
// Only the bounding box of the projected mesh is touched: results are stored as that
// crop (x0, y0, width, height) of the image. Each render runs on one thread; the
// results are bit-identical whatever the number of threads of render_many.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "io/mesh.hpp"
#include "render/camera.hpp"

namespace posemotion::render {

struct RenderOptions {
  int width = 640, height = 480;  // image size in pixels
  double znear = 0.01;            // near clipping plane, metres (> 0)
  bool cull_back = false;         // drop triangles whose geometric normal faces away
  // Cull back faces only when that cannot change the image for a camera outside the
  // mesh: the mesh is closed and consistently oriented with outward normals
  // (io::is_closed_oriented and a positive signed volume); faster for template rendering.
  bool auto_cull = false;
  bool shade = true;    // colour = vertex colour x Lambert headlight (else unlit)
  bool normals = true;  // compute the normal image
  bool color = true;    // compute the colour image
};

// Throws std::invalid_argument("size: ..." / "znear: ...") for bad options.
void validate_options(const RenderOptions& options);
// Throws std::invalid_argument("K: ...") for non-positive focal lengths or non-finite entries
// (geometry::validate_intrinsics on the matrix of K).
void validate_intrinsics(const Intrinsics& K);

struct RenderResult {
  int image_width = 0, image_height = 0;      // the full image the crop lies in
  int x0 = 0, y0 = 0, width = 0, height = 0;  // crop: tight bounding box of the mask
  std::vector<float> depth;                   // width*height, row-major, metres, 0 = no surface
  std::vector<uint16_t> depth_mm;             // width*height, millimetres, 0 = no surface
  std::vector<float> normals;                 // width*height*3, camera-frame unit normals, 0 outside
  std::vector<uint8_t> color;                 // width*height*3, RGB
  std::vector<uint8_t> mask;                  // width*height, 255 where the mesh is visible, else 0
  int64_t pixel_count() const;                // number of mask pixels
};

// Grey used for meshes without vertex colours.
inline constexpr uint8_t kDefaultGrey = 180;
// Lambert headlight: shade = kAmbient + (1 - kAmbient) |n . r|, r the unit viewing ray
// (a light at the camera centre), two-sided so that inner faces are lit too.
inline constexpr float kAmbient = 0.3f;

class Renderer {
 public:
  // Copies what it needs of the mesh (float positions, normals, colours, faces).
  explicit Renderer(const io::Mesh& mesh);

  // Thread-safe: scratch buffers are per thread.
  RenderResult render(const Eigen::Matrix4d& T_cam_obj, const Intrinsics& K, const RenderOptions& options) const;
  // Renders every pose on `threads` threads (<= 0: all hardware threads).
  std::vector<RenderResult> render_many(const std::vector<Eigen::Matrix4d>& T_cam_obj, const Intrinsics& K,
                                        const RenderOptions& options, int threads) const;

  int64_t face_count() const { return static_cast<int64_t>(faces_.size() / 3); }
  // Whether auto_cull culls for this mesh (closed, consistently and outward oriented).
  bool closed_outward() const { return closed_outward_; }

 private:
  std::vector<float> positions_;  // 3 per vertex, object frame, metres
  std::vector<float> normals_;    // 3 per vertex or empty
  std::vector<float> colors_f_;   // 3 per vertex (0..255, as float for interpolation) or empty
  std::vector<int32_t> faces_;    // 3 per triangle
  bool closed_outward_ = false;
};

}  // namespace posemotion::render
