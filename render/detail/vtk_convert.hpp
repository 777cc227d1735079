// render/detail/vtk_convert.hpp
// Eigen <-> VTK copies shared by the writers and the viewer. Private to render/.
#pragma once

#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>

namespace beatsim::render::detail {

template <typename Derived>
void check_finite(const Eigen::DenseBase<Derived>& m, const std::string& what) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      if (!std::isfinite(m(i, j)))
        throw std::invalid_argument(what + ": value at row " + std::to_string(i) + " column " +
                                    std::to_string(j) + " is not finite");
}

inline vtkSmartPointer<vtkPoints> to_vtk_points(const Eigen::MatrixX3d& p) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(p.rows());
  for (Eigen::Index i = 0; i < p.rows(); ++i) points->SetPoint(i, p(i, 0), p(i, 1), p(i, 2));
  return points;
}

// Copies positions into existing points of the same count (the viewer's in-place update).
inline void copy_into(vtkPoints* points, const Eigen::MatrixX3d& p) {
  auto* data = static_cast<double*>(points->GetVoidPointer(0));
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (int k = 0; k < 3; ++k) data[3 * i + k] = p(i, k);
  points->Modified();
}

inline vtkSmartPointer<vtkDoubleArray> to_vtk_array(const std::string& name, const Eigen::MatrixXd& v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(static_cast<int>(v.cols()));
  a->SetNumberOfTuples(v.rows());
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    for (Eigen::Index j = 0; j < v.cols(); ++j) a->SetComponent(i, static_cast<int>(j), v(i, j));
  return a;
}

inline vtkSmartPointer<vtkCellArray> to_vtk_triangles(const Eigen::MatrixX3i& t, Eigen::Index points,
                                                      const std::string& what) {
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(t.rows(), 3 * t.rows());
  for (Eigen::Index i = 0; i < t.rows(); ++i) {
    vtkIdType ids[3];
    for (int k = 0; k < 3; ++k) {
      if (t(i, k) < 0 || t(i, k) >= points)
        throw std::invalid_argument(what + ": triangle " + std::to_string(i) + " references vertex " +
                                    std::to_string(t(i, k)) + " of " + std::to_string(points));
      ids[k] = t(i, k);
    }
    cells->InsertNextCell(3, ids);
  }
  return cells;
}

}  // namespace beatsim::render::detail
