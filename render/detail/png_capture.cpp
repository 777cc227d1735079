// render/detail/png_capture.cpp
#include "render/detail/png_capture.hpp"

#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <stdexcept>

namespace beatsim::render::detail {

void write_window_png(vtkRenderWindow* window, const std::filesystem::path& png) {
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();  // the back buffer holds the frame just rendered (off screen too)
  grab->ShouldRerenderOff();   // the caller rendered it; a re-render would change frame timing
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(png.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (writer->GetErrorCode() != 0 || !std::filesystem::exists(png))
    throw std::runtime_error(png.string() + ": could not write the PNG");
}

}  // namespace beatsim::render::detail
