#include "apps/session/volume_output.hpp"

#include <stdexcept>
#include <string>

#include "fem/element.hpp"  // von_mises
#include "fem/stress.hpp"

namespace beatsim::session {

render::VolumeFields fem_volume_fields(const mesh::TetMesh& m, const mesh::Material& material,
                                       const Eigen::VectorXd& u) {
  render::VolumeFields f;
  f.displacement = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      u.data(), m.node_count(), 3);
  const Eigen::MatrixXd eps = fem::element_strains(m, u);
  const Eigen::MatrixXd sig = fem::element_stresses(m, material, u);
  f.stress.resize(m.tet_count(), 6);
  f.strain.resize(m.tet_count(), 6);
  f.von_mises.resize(m.tet_count());
  constexpr int to_vtk[6] = {0, 1, 2, 5, 3, 4};  // VTK column k holds fem component to_vtk[k]
  for (int e = 0; e < m.tet_count(); ++e) {
    for (int k = 0; k < 6; ++k) {
      f.stress(e, k) = sig(e, to_vtk[k]);
      f.strain(e, k) = (k < 3 ? 1.0 : 0.5) * eps(e, to_vtk[k]);
    }
    f.von_mises(e) = fem::von_mises(sig.row(e).transpose());
  }
  f.tensors_at = render::At::cells;
  return f;
}

std::unique_ptr<render::VolumeRecorder> attach_volume_recorder(FemStage& stage,
                                                               const std::filesystem::path& dir,
                                                               double rate_hz) {
  const fem::FemModel& model = stage.model();
  const mesh::Material material = model.material();
  render::VolumeRecorderOptions o;
  o.rate_hz = rate_hz;
  auto rec = std::make_unique<render::VolumeRecorder>(
      dir, model.mesh(),
      [material](const mesh::TetMesh& m, const Eigen::VectorXd& u) {
        return fem_volume_fields(m, material, u);
      },
      o);
  render::VolumeRecorder* r = rec.get();
  stage.on_state([r](double t, const fem::FemState& s) { r->offer(t, s.u); });
  return rec;
}

std::unique_ptr<render::VolumeRecorder> attach_volume_recorder(const SessionStages& stages,
                                                               const std::filesystem::path& dir,
                                                               double rate_hz) {
  if (stages.fem == nullptr)
    throw std::invalid_argument("--vtk " + dir.string() + ": the model '" + stages.model->name() +
                                "' has no volume mesh (use --model fem)");
  return attach_volume_recorder(*stages.fem, dir, rate_hz);
}

const char* volume_output_help() {
  return "--vtk DIR writes the FEM volume as the session runs: open DIR/volume.pvd in ParaView (one\n"
         "animation at the true session times; DIR/volume_00000.vtu ... are its steps, tet4 or tet10\n"
         "cells at the rest positions). Arrays: point \"displacement\" (mm, 3; Warp By Vector shows the\n"
         "deformed tissue), cell \"stress\" (MPa, 6: XX YY ZZ XY YZ XZ, at each tet's centroid), cell\n"
         "\"strain\" (dimensionless, 6, tensor shear), cell \"von_mises\" (MPa). --vtk-rate caps the steps\n"
         "per session second (0: every FEM refresh); states arriving while the writer is 8 behind are\n"
         "dropped (reported), never waited for.\n";
}

}  // namespace beatsim::session
