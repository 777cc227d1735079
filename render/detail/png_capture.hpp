// render/detail/png_capture.hpp
// The one window -> PNG capture of render/ (the viewer's screenshots and the charts): grabs the
// back buffer of an already rendered window and writes it. Private to render/.
#pragma once

#include <filesystem>

class vtkRenderWindow;

namespace beatsim::render::detail {

// Writes the last rendered frame of `window` to png (parent directories created). Throws
// std::runtime_error naming the file when it cannot be written.
void write_window_png(vtkRenderWindow* window, const std::filesystem::path& png);

}  // namespace beatsim::render::detail
