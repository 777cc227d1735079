// Writes the seed corpora of the fuzz targets into the build directory (never into the source
// tree): the assets' scenes and rig, small valid CSVs of every format, images of the membrane's
// dots projected through the rig and textured images in PNG, BMP and JPEG, and, when present,
// downscaled third-party images and the recorded heart-motion CSV from ../shared/data.
// usage: beatsim_fuzz_seeds SOURCE_DIR DATA_DIR OUT_DIR
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "mesh/scene.hpp"
#include "tests/fuzz/image_support.hpp"
#include "vision/camera.hpp"

namespace fs = std::filesystem;
using namespace beatsim;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

void put_image(const fs::path& dir, const std::string& stem, const cv::Mat& img) {
  fs::create_directories(dir);
  for (const char* ext : {".png", ".bmp", ".jpg"}) cv::imwrite((dir / (stem + ext)).string(), img);
}

// The scene's 31 dots at rest (z = 0) seen by the fuzz rig's left camera: light discs on dark.
cv::Mat dots_image() {
  const vision::StereoRig& rig = fuzz::fuzz_rig();
  cv::Mat img(rig.image_height, rig.image_width, CV_8U, cv::Scalar(40));
  for (const Eigen::Vector2d& d : mesh::dot_grid(39, 15, 10)) {
    const Eigen::Vector2d px = vision::project(rig.left, vision::world_to_left(rig, {d.x(), d.y(), 0}));
    cv::circle(img, cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y())), 2, cv::Scalar(210), -1,
               cv::LINE_AA);
  }
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

// Smoothed noise: a texture the SSD tracker can lock onto.
cv::Mat texture_image() {
  const vision::StereoRig& rig = fuzz::fuzz_rig();
  cv::Mat img(rig.image_height, rig.image_width, CV_8U);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(7, 7), 2.0);
  return img;
}

void data_image(const fs::path& file, const fs::path& dir, const std::string& stem) {
  if (!fs::exists(file)) return;
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_GRAYSCALE), small;
  if (img.empty()) return;
  cv::resize(img, small, cv::Size(fuzz::fuzz_rig().image_width, fuzz::fuzz_rig().image_height), 0, 0,
             cv::INTER_AREA);
  put_image(dir, stem, small);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: beatsim_fuzz_seeds SOURCE_DIR DATA_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path src = argv[1], data = argv[2], out = argv[3];
  for (const char* s : {"membrane", "heart_patch"}) {
    const std::string yaml = slurp(src / "assets/scenes" / (std::string(s) + ".yaml"));
    put(out / "scene_yaml", std::string(s) + ".yaml", yaml);
    static const char kOverrides[] = "\0material.E=5\0mesh.order=1\0rates.haptic=500";
    put(out / "scene_yaml", std::string(s) + "-set.yaml",
        yaml + std::string(kOverrides, sizeof kOverrides - 1));
  }
  put(out / "rig_yaml", "default.yaml", slurp(src / "assets/rigs/default.yaml"));
  put(out / "tracks_csv", "tracks.csv",
      "frame,node,x,y,z,valid\n0,3,0,0,0,1\n0,7,15,0,0,1\n0,9,0,10,0,1\n"
      "1,3,0,0,-0.5,1\n1,7,15,0,-0.2,0\n1,9,0,10,-0.1,1\n");
  put(out / "scripted_csv", "trajectory.csv", "t_s,x_mm,y_mm,z_mm\n0,0,0,5\n0.5,1,0,2\n1,0,1,-1\n");
  put(out / "scripted_csv", "bare.csv", "# no header\n0,0,0,5\n2,3,4,5\n");
  const std::string header =
      "t_s,stylus_x_mm,stylus_y_mm,stylus_z_mm,proxy_x_mm,proxy_y_mm,proxy_z_mm,force_x_N,force_y_N,force_z_"
      "N,"
      "contact";
  put(out / "session_csv", "session.csv",
      header + "\n0,0,0,5,0,0,5,0,0,0,0\n0.001,0,0,-1,0,0,0,0,0,0.4,1\n0.002,0,0.1,-1.2,0,0.1,0,0,0,0.5,1\n");
  put(out / "session_csv", "tick-log.csv",
      "time_s,depth_mm," + header.substr(4) +
          ",compute_us\n0,0,1,2,3,1,2,3,0,0,0,0,12\n1e-3,1,1,2,2,1,2,3,0,0,1,1,14\n");
  put_image(out / "dot_image", "dots", dots_image());
  put_image(out / "ssd_image", "texture", texture_image());
  data_image(data / "visp_mire2_dot_target_sequence/image.0001.png", out / "dot_image", "visp-mire2");
  data_image(data / "hamlyn_heart_phantom_f7_frame100/f7_dynamic_deint_L_0100.png", out / "ssd_image",
             "hamlyn");
  data_image(data / "middlebury_aloe_via_opencv/aloeL.jpg", out / "ssd_image", "aloe");
  std::cout << "beatsim_fuzz_seeds: wrote " << out.string() << "\n";
  return 0;
}
