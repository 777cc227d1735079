// beatsim track: dot or correlation tracking of a stereo sequence to world-frame CSV.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <regex>
#include <tuple>

#include "apps/command.hpp"
#include "mesh/make_mesh.hpp"
#include "mesh/scene.hpp"
#include "vision/dot_tracker.hpp"
#include "vision/rectify.hpp"
#include "vision/rig.hpp"
#include "vision/sequence.hpp"
#include "vision/ssd_tracker.hpp"

namespace beatsim::app {
namespace {

struct TrackArgs {
  std::string mode, rig, left, right, stereo_video, seed, output;
  SceneArgs scene;
  std::string polarity = "auto";
  bool dark = false;
  std::string seed_file;  // ssd: many seeds, one U,V per line
};

vision::StereoSequence open_sequence(const TrackArgs& a) {
  if (!a.stereo_video.empty()) {
    if (!a.left.empty() || !a.right.empty())
      throw std::invalid_argument("--stereo-video excludes --left/--right");
    return vision::StereoSequence::side_by_side(a.stereo_video);
  }
  if (a.left.empty() || a.right.empty())
    throw std::invalid_argument("give --left and --right image sequences (or videos), or --stereo-video");
  return vision::StereoSequence::pair(a.left, a.right);
}

void check_size(const cv::Mat& img, const vision::StereoRig& rig, const vision::StereoSequence& seq) {
  if (img.cols != rig.image_width || img.rows != rig.image_height)
    throw vision::ImageError(seq.describe() + ": frame " + std::to_string(seq.frame()) + " is " +
                             std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                             " px but the rig is " + std::to_string(rig.image_width) + "x" +
                             std::to_string(rig.image_height));
}

// "U,V" -> pixel; false when the text is not two numbers.
bool parse_pixel(const std::string& text, Eigen::Vector2d& px) {
  static const std::regex re("\\s*([-+0-9.eE]+)\\s*,\\s*([-+0-9.eE]+)\\s*");
  std::smatch m;
  if (!std::regex_match(text, m, re)) return false;
  try {
    px = Eigen::Vector2d(std::stod(m[1]), std::stod(m[2]));
  } catch (const std::exception&) {
    return false;
  }
  return px.allFinite();
}

// The ssd seeds with where each came from ("--seed U,V" or "FILE line N"), for messages.
std::vector<std::pair<Eigen::Vector2d, std::string>> read_seeds(const TrackArgs& a) {
  if (a.seed.empty() == a.seed_file.empty())
    throw std::invalid_argument("track ssd: give exactly one of --seed U,V and --seed-file FILE");
  std::vector<std::pair<Eigen::Vector2d, std::string>> seeds;
  Eigen::Vector2d px;
  if (!a.seed.empty()) {
    if (!parse_pixel(a.seed, px))
      throw std::invalid_argument("--seed '" + a.seed + "': expected U,V (a pixel of the first left image)");
    seeds.emplace_back(px, "--seed " + a.seed);
    return seeds;
  }
  std::ifstream in(a.seed_file);
  if (!in) throw std::invalid_argument("--seed-file " + a.seed_file + ": cannot read the file");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#')
      continue;  // blank lines and # comments
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = a.seed_file + " line " + std::to_string(n);
    if (!parse_pixel(line, px)) throw std::invalid_argument(where + ": '" + line + "': expected U,V (px)");
    seeds.emplace_back(px, where);
  }
  if (seeds.empty()) throw std::invalid_argument("--seed-file " + a.seed_file + ": no U,V line in the file");
  return seeds;
}

void track_ssd(const TrackArgs& a, const vision::StereoRig& rig, const vision::Rectifier& rect,
               vision::StereoSequence& seq, std::ostream& out, int& frames, int& valid, int& total) {
  const auto seeds = read_seeds(a);
  std::vector<vision::SsdTracker> trackers;
  trackers.reserve(seeds.size());
  for (size_t i = 0; i < seeds.size(); ++i) trackers.emplace_back(rect);
  cv::Mat left, right;
  out << "frame,point,x,y,z,valid\n";
  while (seq.next(left, right)) {
    check_size(left, rig, seq);
    for (size_t i = 0; i < trackers.size(); ++i) {
      const vision::TrackedPoint* p = nullptr;
      if (seq.frame() == 0) {
        try {
          p = &trackers[i].init(left, right, seeds[i].first);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(seeds[i].second + ": " + e.what());
        }
      } else {
        p = &trackers[i].track(left, right);
      }
      out << seq.frame() << "," << i << "," << p->world.x() << "," << p->world.y() << "," << p->world.z()
          << "," << (p->valid ? 1 : 0) << "\n";
      valid += p->valid;
      ++total;
    }
    ++frames;
    std::cerr << "\rtrack ssd: frame " << seq.frame() << std::flush;
  }
}

vision::Polarity parse_polarity(const TrackArgs& a) {
  if (a.dark) {
    if (a.polarity != "auto" && a.polarity != "dark")
      throw std::invalid_argument("--dark contradicts --polarity " + a.polarity);
    return vision::Polarity::dark;
  }
  if (a.polarity == "auto") return vision::Polarity::automatic;
  if (a.polarity == "dark") return vision::Polarity::dark;
  if (a.polarity == "bright") return vision::Polarity::bright;
  throw std::invalid_argument("--polarity '" + a.polarity + "': expected auto, dark or bright");
}

// Too few dots is bad input (wrong rig, layout or polarity), not a CSV of invalid rows.
void require_dots(const TrackArgs& a, const vision::DotTracker& t, int valid, int total, const char* when) {
  if (2 * valid >= total) return;
  const bool dark = t.polarity() == vision::Polarity::dark;
  const auto& c = t.polarity_choice();
  const std::string vote = c.bright + c.dark > 0
                               ? ", chosen by auto: " + std::to_string(c.dark) + " dark vs " +
                                     std::to_string(c.bright) + " bright blobs at the layout's seeds"
                               : std::string();
  throw vision::ImageError((a.stereo_video.empty() ? a.left + " / " + a.right : a.stereo_video) + ": only " +
                           std::to_string(valid) + " of " + std::to_string(total) + " dots tracked " + when +
                           " (polarity " + vision::polarity_name(t.polarity()) + vote +
                           "). Try: --polarity " + (dark ? "bright" : "dark") +
                           "; a rig calibrated for these images (--rig); the scene whose dot layout these "
                           "images show (--scene, --set geometry...)");
}

std::tuple<int, int, int> track_dots(const TrackArgs& a, const mesh::Scene& scene,
                                     const vision::Rectifier& rect, vision::StereoSequence& seq,
                                     std::ofstream& out) {
  if (scene.kind != mesh::SceneKind::membrane)
    throw std::invalid_argument(scene.source.string() +
                                ": dot tracking needs a membrane scene (the dot layout)");
  const std::vector<int> node_ids = mesh::make_mesh(scene).set("dots");
  if (node_ids.size() != scene.membrane.dots.size())
    throw std::runtime_error("the mesh's dots set does not match the scene's dot layout");
  vision::DotTrackerParams params;
  params.track.blob.polarity = parse_polarity(a);
  vision::DotTracker tracker(rect, scene.membrane.dots, params);
  out << "frame,node,x,y,z,valid\n";
  cv::Mat left, right;
  int frames = 0, valid = 0, total = 0, partial = 0;
  while (seq.next(left, right)) {
    check_size(left, rect.rig(), seq);
    const vision::TrackedNodes& t = tracker.track(left, right);
    int here = 0;
    for (size_t i = 0; i < t.points.size(); ++i) {
      const auto& p = t.points[i];
      out << seq.frame() << "," << node_ids[i] << "," << p.world.x() << "," << p.world.y() << ","
          << p.world.z() << "," << (p.valid ? 1 : 0) << "\n";
      here += p.valid;
      partial += tracker.status()[i] == vision::DotStatus::partial;
    }
    if (frames == 0) {
      std::printf("polarity: %s%s\n", vision::polarity_name(tracker.polarity()),
                  params.track.blob.polarity == vision::Polarity::automatic ? " (auto)" : "");
      require_dots(a, tracker, here, static_cast<int>(t.points.size()), "in the first frame");
    }
    valid += here;
    total += static_cast<int>(t.points.size());
    ++frames;
    std::cerr << "\rtrack dots: frame " << seq.frame() << std::flush;
  }
  if (partial > 0) std::printf("%d partly hidden dot detections flagged invalid\n", partial);
  if (frames > 0 && 2 * valid < total) std::cerr << "\n";  // end the progress line before the error
  if (frames > 0) require_dots(a, tracker, valid, total, "over the run");
  return {frames, valid, total};
}

void run(const TrackArgs& a) {
  const mesh::Scene scene = mesh::load_scene(a.scene.scene, a.scene.overrides);
  const std::string rig_file = a.rig.empty() ? scene.rig.string() : a.rig;
  if (rig_file.empty()) throw std::invalid_argument("--rig: no rig file given and the scene names none");
  const vision::StereoRig rig = vision::read_rig(rig_file);
  const vision::Rectifier rect(rig);
  vision::StereoSequence seq = open_sequence(a);
  std::ofstream out(a.output);
  if (!out) throw std::invalid_argument("-o " + a.output + ": cannot write");
  out.precision(9);
  cv::Mat left, right;
  int frames = 0, valid = 0, total = 0;
  if (a.mode == "dots") {
    std::tie(frames, valid, total) = track_dots(a, scene, rect, seq, out);
  } else {
    track_ssd(a, rig, rect, seq, out, frames, valid, total);
  }
  std::cerr << "\n";
  if (frames == 0) throw vision::ImageError(seq.describe() + ": no frames");
  std::printf("%d frames, %d of %d points valid; wrote %s\n", frames, valid, total, a.output.c_str());
}

void add_common(CLI::App& cmd, TrackArgs& a) {
  cmd.add_option("--rig", a.rig, "Rig file (default: the scene's rig)");
  cmd.add_option("--left", a.left, "Left images: printf pattern ('left_%04d.png'), glob, or a video");
  cmd.add_option("--right", a.right, "Right images, the same way");
  cmd.add_option("--stereo-video", a.stereo_video, "One side-by-side stereo video (left half | right half)");
  cmd.add_option("-o,--output", a.output, "CSV to write")->required();
  add_scene_options(cmd, a.scene);
}

const Command command(42, [](CLI::App& root) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = root.add_subcommand(
      "track",
      "Track a stereo sequence to world-frame 3-D points (mm), one CSV row per point and frame.\n"
      "  dots: the membrane's fiducial dots (paper 3.3): blob centroids in the images as recorded, then\n"
      "        rectified as points; identity from the scene's dot layout projected through the rig on the\n"
      "        first frame, then followed with prediction and gating; stereo match along the scanline.\n"
      "        Dark or bright dots: --polarity auto decides from the first frame and prints its choice.\n"
      "        CSV frame,node,x,y,z,valid (node = the mesh's node id of the dot). A lost dot, or one only\n"
      "        partly visible (an instrument over it), is valid=0, never guessed. Fewer than half the\n"
      "        dots tracked (first frame, or the whole run) is an error (exit 2) with a hint.\n"
      "  ssd:  points by 20x20 SSD correlation (paper 3.4) from --seed U,V, a pixel of the first left\n"
      "        image as recorded (not rectified), or --seed-file FILE with one U,V per line (# comments).\n"
      "        Drift-free: the first frame's template re-anchors every frame (Matthews et al. 2004).\n"
      "        CSV frame,point,x,y,z,valid (point = the seed's index, from 0).\n"
      "Example: beatsim track dots --rig rig.yaml --left 'left_%04d.png' --right 'right_%04d.png' -o "
      "tracks.csv");
  cmd->require_subcommand(1);
  CLI::App* dots = cmd->add_subcommand(
      "dots",
      "Track the membrane's dots (world mm; dark or bright dots, found from the first frame unless\n"
      "--polarity says). Example: beatsim track dots --rig rig.yaml --left 'left_%04d.png'\n"
      "--right 'right_%04d.png' -o dots.csv");
  add_common(*dots, *args);
  dots->add_option("--polarity", args->polarity,
                   "auto (default: decided from the first frame, printed), dark (dots darker than the "
                   "membrane) or bright")
      ->capture_default_str();
  dots->add_flag("--dark", args->dark, "The same as --polarity dark");
  dots->callback([args] {
    args->mode = "dots";
    run(*args);
  });
  CLI::App* ssd = cmd->add_subcommand(
      "ssd",
      "Track points by 20x20 SSD correlation, drift-free against the first frame's template; CSV\n"
      "frame,point,x,y,z,valid (world mm; point = seed index from 0). Seeds are pixels of the first left\n"
      "image as recorded: --seed U,V or --seed-file FILE (one U,V per line, # comments).\n"
      "Example: beatsim track ssd --rig rig.yaml --stereo-video clip.mp4 --seed-file seeds.txt -o ssd.csv");
  add_common(*ssd, *args);
  ssd->add_option("--seed", args->seed, "U,V pixel of the first left image (original, not rectified)");
  ssd->add_option("--seed-file", args->seed_file, "File of seeds, one U,V pixel per line ('312.5,240')");
  ssd->callback([args] {
    args->mode = "ssd";
    run(*args);
  });
});

}  // namespace
}  // namespace beatsim::app
