// apps/session/volume_output.hpp
// `--vtk DIR` of session and view: hooks a render::VolumeRecorder onto the FEM model stage (the
// FEM's full nodal field at its refresh, in the model thread) and supplies the fields from fem's
// stress recovery (fem/stress.hpp, fem/element.hpp), so render needs no fem. Only with VTK
// (beatsim::session_view).
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <memory>

#include "apps/session/stages.hpp"
#include "mesh/scene.hpp"
#include "mesh/tet_mesh.hpp"
#include "render/volume_recorder.hpp"

namespace beatsim::session {

// fem's Voigt order is xx yy zz yz xz xy with engineering shear strains; VTK/ParaView tensors
// are XX YY ZZ XY YZ XZ with tensor shear (gamma/2), so ParaView's eigen/principal filters apply.
render::VolumeFields fem_volume_fields(const mesh::TetMesh& m, const mesh::Material& material,
                                       const Eigen::VectorXd& u);

// Attaches a recorder writing DIR/volume_%05d.vtu and DIR/volume.pvd to a FEM stage.
std::unique_ptr<render::VolumeRecorder> attach_volume_recorder(FemStage& stage,
                                                               const std::filesystem::path& dir,
                                                               double rate_hz);
// The same for a session's stages; throws std::invalid_argument naming --vtk when the model has no
// volume mesh (the synthetic stand-in).
std::unique_ptr<render::VolumeRecorder> attach_volume_recorder(const SessionStages& stages,
                                                               const std::filesystem::path& dir,
                                                               double rate_hz);

// Help text shared by session and view.
const char* volume_output_help();

}  // namespace beatsim::session
