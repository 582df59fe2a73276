#pragma once
// Mesh simplification by vertex clustering (Rossignac and Borrel, "Multi-resolution 3D
// approximations for rendering complex scenes", 1993): space is cut into cubes of side
// `cell`; the vertices of one cube merge into one vertex at their mean position (mean colour,
// renormalised mean normal); faces that lose a vertex to a merge vanish, duplicates are kept
// once.
//
// Why: the pose checks render a hypothesis hundreds of times per frame, and the renderer's
// cost grows with the faces (about 50 ns each); scanned models carry 10-45 thousand faces for
// an object a few hundred pixels across. Every vertex moves by at most half a cube diagonal
// (sqrt(3)/2 cell), the one bound the checks need. It is linear in the mesh and cannot stall,
// unlike iterative edge collapse.
#include "io/mesh.hpp"

namespace posemotion::io {

// The clustered mesh; `cell` in the vertices' unit, finite and > 0 (std::invalid_argument
// naming `cell` otherwise). Vertices no face uses are dropped.
Mesh cluster_vertices(const Mesh& mesh, double cell);

}  // namespace posemotion::io
