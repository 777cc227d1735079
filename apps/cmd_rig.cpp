// beatsim rig: import a stereo rig from the common M1/D1/M2/D2/R/T layout, or check and show one.
#include <iostream>
#include <regex>

#include "apps/command.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/rig_import.hpp"

namespace beatsim::app {
namespace {

struct RigArgs {
  std::string input, output, size;
};

void print_summary(const vision::StereoRig& rig, std::ostream& out) {
  const vision::Rectifier rect(rig);
  out << "image " << rig.image_width << "x" << rig.image_height << " px\n"
      << "left  fx " << rig.left.K(0, 0) << " fy " << rig.left.K(1, 1) << " c (" << rig.left.K(0, 2) << ", "
      << rig.left.K(1, 2) << ")\n"
      << "right fx " << rig.right.K(0, 0) << " fy " << rig.right.K(1, 1) << " c (" << rig.right.K(0, 2)
      << ", " << rig.right.K(1, 2) << ")\n"
      << "distortion: " << rig.left.D.size() << " / " << rig.right.D.size()
      << " coefficients (left / right)\n"
      << "baseline " << rig.baseline() << " mm; T = (" << rig.T.transpose() << ") mm\n"
      << "rectified f " << rect.focal() << " px, cx " << rect.cx(vision::Side::left) << ", cy " << rect.cy()
      << "\n";
}

void run_import(const RigArgs& a) {
  static const std::regex re("([0-9]+)x([0-9]+)");
  std::smatch m;
  if (!std::regex_match(a.size, m, re))
    throw std::invalid_argument("--size '" + a.size + "': expected WIDTHxHEIGHT in pixels, e.g. 1280x1024");
  const vision::StereoRig rig = vision::import_m1d1_rig(a.input, std::stoi(m[1]), std::stoi(m[2]));
  vision::write_rig(rig, a.output);
  std::cout << "wrote " << a.output << "\n";
  print_summary(rig, std::cout);
}

void run_show(const RigArgs& a) { print_summary(vision::read_rig(a.input), std::cout); }

const Command command(40, [](CLI::App& root) {
  auto args = std::make_shared<RigArgs>();
  CLI::App* cmd = root.add_subcommand(
      "rig",
      "Stereo rig files (OpenCV YAML: image_width, image_height, K1, D1, K2, D2, R, T, R_wl, t_wl; mm).\n"
      "Distortion D1, D2: any OpenCV model, 4, 5 (standard), 8 (rational), 12 (thin prism) or 14 (tilted)\n"
      "coefficients, as 1xN or Nx1.\n"
      "  import: convert the common M1/D1/M2/D2/R/T layout (OpenCV stereo_calib, SurgT) to a rig file;\n"
      "          that layout has no image size, so give --size; the world frame is the left camera.\n"
      "  show:   check a rig file (every key, shape and value) and print focal lengths and baseline.\n"
      "Example: beatsim rig import calibration.yaml --size 1280x1024 -o rig.yaml");
  cmd->require_subcommand(1);
  CLI::App* imp = cmd->add_subcommand("import", "Convert an M1/D1/M2/D2/R/T calibration file to a rig file");
  imp->add_option("input", args->input, "Calibration file (OpenCV YAML/XML with M1 D1 M2 D2 R T)")
      ->required();
  imp->add_option("--size", args->size, "Image size WIDTHxHEIGHT in pixels")->required();
  imp->add_option("-o,--output", args->output, "Rig file to write")->required();
  imp->callback([args] { run_import(*args); });
  CLI::App* show = cmd->add_subcommand("show", "Check a rig file and print its summary");
  show->add_option("rig", args->input, "Rig file")->required();
  show->callback([args] { run_show(*args); });
});

}  // namespace
}  // namespace beatsim::app
