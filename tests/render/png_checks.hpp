// tests/render/png_checks.hpp
// Reads a PNG with VTK's reader into plain RGB pixels for pixel checks in the render tests.
#pragma once

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace beatsim::test {

struct Rgb {
  int width = 0, height = 0;
  std::vector<std::array<int, 3>> px;  // row-major, row 0 at the bottom (VTK image order)
  const std::array<int, 3>& at(int x, int y) const { return px[static_cast<size_t>(y * width + x)]; }
};

inline Rgb read_png(const std::filesystem::path& file) {
  vtkNew<vtkPNGReader> r;
  r->SetFileName(file.c_str());
  r->Update();
  vtkImageData* img = r->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  Rgb out;
  out.width = dims[0];
  out.height = dims[1];
  const int nc = img->GetNumberOfScalarComponents();
  auto* p = static_cast<unsigned char*>(img->GetScalarPointer());
  out.px.resize(static_cast<size_t>(dims[0] * dims[1]));
  for (size_t i = 0; i < out.px.size(); ++i)
    for (int c = 0; c < 3; ++c)
      out.px[i][static_cast<size_t>(c)] =
          p[i * static_cast<size_t>(nc) + static_cast<size_t>(nc >= 3 ? c : 0)];
  return out;
}

inline int distance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// Pixels within `tol` (sum of absolute channel differences) of a colour, in an optional window.
inline int count_near(const Rgb& img, const std::array<int, 3>& colour, int tol, int x0 = 0, int y0 = 0,
                      int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = img.width;
  if (y1 < 0) y1 = img.height;
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += distance(img.at(x, y), colour) <= tol;
  return n;
}

}  // namespace beatsim::test
