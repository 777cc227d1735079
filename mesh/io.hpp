// mesh/io.hpp
// Mesh files. Volume meshes: VTK XML UnstructuredGrid (.vtu, ASCII, written by hand so that mesh/
// needs no VTK) and TetGen .node/.ele; surfaces: whatever OpenMesh writes (.obj, .ply, .off, .stl).
#pragma once

#include <filesystem>

#include "mesh/surface.hpp"
#include "mesh/tet_mesh.hpp"

namespace beatsim::mesh {

// Writes cells of VTK type 10 (VTK_TETRA) or 24 (VTK_QUADRATIC_TETRA). Each node set becomes an
// Int32 point-data array "set:<name>" holding the node's index in the set, or -1 when absent,
// so ordered sets ("dots", "tracked") survive a round trip; ParaView shows it with a threshold.
// Throws std::runtime_error naming the file when it cannot be written.
void write_vtu(const TetMesh& mesh, const std::filesystem::path& file);

// Reads what write_vtu writes (ASCII, one piece, cell types 10 or 24 only, "set:" arrays become
// node sets). Throws std::invalid_argument naming the file and the problem.
TetMesh read_vtu(const std::filesystem::path& file);

// Writes <base>.node and <base>.ele, zero-based (TetGen accepts either). Quadratic tets are
// written with 10 nodes in this mesh's VTK_QUADRATIC_TETRA order. Node sets are not written.
void write_tetgen(const TetMesh& mesh, const std::filesystem::path& base);

// Reads <base>.node and <base>.ele (zero- or one-based, 4 or 10 nodes per tet, attributes and
// markers ignored). Throws std::invalid_argument naming the file and the problem.
TetMesh read_tetgen(const std::filesystem::path& base);

// Writes a surface; the format follows the extension (OpenMesh::IO). Throws std::runtime_error.
void write_surface(const Surface& surface, const std::filesystem::path& file);

}  // namespace beatsim::mesh
