// vision/recorded_motion.hpp
// Recorded heart-surface motion (the UESTC ST-LSTM trajectories, SOURCES.md 9: 3-D points tracked
// in stereo-endoscopic video of an in-vivo and a phantom heart; rate not stated, 25 fps assumed)
// and its resampling to the camera rate.
//
// Resampling is band-limited interpolation with a Lanczos (windowed-sinc) kernel of `lobes` lobes,
//   x(t) = sum_k x_k L(t f - k) / sum_k L(t f - k),  L(u) = sinc(u) sinc(u / lobes), |u| < lobes,
// not linear interpolation: a piecewise-linear path is exactly what linear extrapolation predicts
// within each segment, so it would flatter that baseline (and blunt every curvature a predictor
// could exploit). Samples beyond either end repeat the end sample.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace beatsim::vision {

struct RecordedMotion {
  std::filesystem::path source;
  double rate_hz = 25.0;      // samples per second
  Eigen::MatrixX3d position;  // #S by 3 (mm), sample k at time k / rate_hz
  double duration() const { return position.rows() > 0 ? (position.rows() - 1) / rate_hz : 0.0; }
};

// Reads the point of interest (columns 2-4) of a CSV whose header starts "frame,poi_x,poi_y,poi_z"
// (the UESTC files measuresInvivo.csv / measuresPhantom.csv). Throws std::invalid_argument naming
// the file and line of anything malformed, and for fewer than 50 samples.
RecordedMotion read_uestc_motion(const std::filesystem::path& csv, double rate_hz = 25.0);

// "uestc-invivo" / "uestc-phantom" -> the UESTC file under data_dir; anything else is a path.
std::filesystem::path uestc_motion_file(const std::string& which, const std::filesystem::path& data_dir);

// Position at time t (s) by the Lanczos interpolation above (lobes >= 2).
Eigen::Vector3d interpolate(const RecordedMotion& motion, double t, int lobes = 4);

// The motion resampled at rate_hz over its duration (samples k / rate_hz <= duration()).
RecordedMotion resample(const RecordedMotion& motion, double rate_hz, int lobes = 4);

// Sample times of a motion, k / rate_hz.
std::vector<double> sample_times(const RecordedMotion& motion);

}  // namespace beatsim::vision
