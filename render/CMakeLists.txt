# All VTK types stay inside render/ (STYLE.md): public headers take Eigen, mesh::TetMesh, std values.
beatsim_module(render
  SOURCES boundary_surface.cpp preview_mesh.cpp vtk_io.cpp charts.cpp interactive_stylus.cpp viewer.cpp
          session.cpp session_report.cpp volume_recorder.cpp detail/png_capture.cpp
          detail/csv_table.cpp compare_charts.cpp
  PUBLIC_DEPS beatsim::mesh
  PRIVATE_DEPS ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS beatsim_render MODULES ${VTK_LIBRARIES})
