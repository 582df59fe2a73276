#pragma once
// Viewpoint sampling for template training: camera poses on spheres about the object.
//
// Conventions: the object's +z axis is "up". A view direction d is a unit vector from
// the object origin towards the camera; its elevation is asin(d.z) (0 = in the
// object's xy plane, +pi/2 = straight above, looking down -z) and its azimuth
// atan2(d.y, d.x). The camera sits at radius * d and looks at the object origin
// (OpenCV camera: z forward, y down), oriented so that the object's +z axis points up
// in the image (-y_cam is the projection of +z). At the poles, where that is
// undefined, the limit of azimuth 0 is used: looking down, y_cam = +x_obj; looking
// up, y_cam = -x_obj. An in-plane rotation by angle a rotates the camera about its
// optical axis: T_cam_obj = Rz(a) T_cam_obj(a = 0), so object points turn by +a about
// the camera z axis (clockwise on the image, whose y axis points down).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace posemotion::render {

// Vertices of an icosahedron subdivided `subdivisions` times (each triangle into 4,
// new vertices pushed onto the unit sphere): 10 * 4^k + 2 directions.
std::vector<Eigen::Vector3d> icosphere_directions(int subdivisions);

// n directions spread evenly (Fibonacci / golden-angle spiral, equal-area in z) over
// the band of the sphere between the two elevations (radians).
// Most views one call samples (directions x radii x in-plane angles): training renders every
// one of them, and a million views already take hours.
constexpr int kMaxViews = 1 << 20;

std::vector<Eigen::Vector3d> fibonacci_directions(int n, double min_elevation, double max_elevation);

// T_cam_obj of a camera at `position` (object frame, metres, not the origin) looking
// at the object origin, with the up convention above and in-plane angle (radians).
Eigen::Matrix4d look_at_origin(const Eigen::Vector3d& position, double inplane);

struct ViewSpec {
  std::string method = "fibonacci";  // "fibonacci" or "icosahedron"
  int n = 1000;                      // fibonacci: number of directions in the band
  int subdivisions = 2;              // icosahedron: subdivision level
  double min_elevation = 0.0;        // radians, in [-pi/2, pi/2]
  double max_elevation = 1.5707963267948966;
  std::vector<double> radii{0.6};    // metres, > 0
  std::vector<double> inplane{0.0};  // radians
};

struct ViewSet {
  std::vector<Eigen::Vector3d> directions;  // the distinct view directions
  // One entry per pose, ordered direction-major, then radius, then in-plane angle.
  std::vector<Eigen::Matrix4d> T_cam_obj;
  std::vector<int> direction_index;
  std::vector<int> radius_index;
  std::vector<int> inplane_index;
};

// Throws std::invalid_argument naming the bad field ("radius: ...", "elevation: ...").
ViewSet sample_views(const ViewSpec& spec);

}  // namespace posemotion::render
