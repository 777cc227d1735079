// mesh/io.hpp
// Mesh files: TetGen .node/.ele volume meshes; surfaces, whatever OpenMesh writes (.obj, .ply,
// .off, .stl). The .vtu volume mesh (with node sets and fields) is render/vtk_io.hpp's, the
// project's one VTK XML writer.
#pragma once

#include <filesystem>

#include "mesh/surface.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// Writes <base>.node and <base>.ele, zero-based (TetGen accepts either). Quadratic tets are
// written with 10 nodes in this mesh's VTK_QUADRATIC_TETRA order. Node sets are not written.
void write_tetgen(const TetMesh& mesh, const std::filesystem::path& base);

// Reads <base>.node and <base>.ele (zero- or one-based, 4 or 10 nodes per tet, attributes and
// markers ignored). Throws std::invalid_argument naming the file and the problem.
TetMesh read_tetgen(const std::filesystem::path& base);

// Writes a surface; the format follows the extension (OpenMesh::IO). Throws std::runtime_error.
void write_surface(const Surface& surface, const std::filesystem::path& file);

}  // namespace beatsim::mesh
