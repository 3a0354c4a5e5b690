// facecap detect TAKE --out detections.csv: marker extraction (paper 3.1-3.2) in every image of
// a take, for users setting up or debugging a rig. Detector parameters by flags, or by a config
// file (--config): a JSON object, or TOML/INI lines (CLI11's reader), of the long flag names.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "facecap/app/commands.h"
#include "facecap/detect/detection_accuracy.h"
#include "facecap/detect/marker_detector.h"
#include "facecap/detect/take_marker_detector.h"
#include "facecap/io/csv.h"
#include "facecap/io/take_reader.h"
#include "facecap/recon/reconstruction_csv.h"
#include "facecap/util/error.h"
#include "facecap/util/progress.h"

namespace facecap::app {
namespace {

// Reads a config file of option values: a flat JSON object {"gradient-threshold": 48,
// "polarity": "dark"} when it starts with '{', else CLI11's own TOML/INI lines.
std::vector<std::pair<std::string, std::string>> ReadConfigFile(const std::string& path) {
  std::ifstream input(path);
  if (!input)
    throw BadInput(path, "cannot read the config file", "check the path given to --config");
  std::stringstream text;
  text << input.rdbuf();
  const std::string content = text.str();
  std::vector<std::pair<std::string, std::string>> values;
  const size_t first = content.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || content[first] != '{') {
    std::istringstream toml(content);
    for (const CLI::ConfigItem& item : CLI::ConfigTOML().from_config(toml))
      values.push_back({item.name, item.inputs.empty() ? "" : item.inputs.front()});
    return values;
  }
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(content);
  } catch (const nlohmann::json::exception& error) {
    throw BadInput(path, std::string("not valid JSON: ") + error.what(),
                   "write one JSON object of option names to values");
  }
  if (!json.is_object())
    throw BadInput(path, "the JSON is not an object",
                   "write one JSON object of option names to values");
  for (const auto& [key, value] : json.items()) {
    if (value.is_string()) {
      values.push_back({key, value.get<std::string>()});
    } else if (value.is_boolean()) {
      values.push_back({key, value.get<bool>() ? "true" : "false"});
    } else if (value.is_number()) {
      values.push_back({key, value.dump()});
    } else {
      throw BadInput(path + ": key '" + key + "'", "value must be a string, number or boolean");
    }
  }
  return values;
}

// Sets each option named in the config file that the command line did not give: flags win.
void ApplyConfigFile(CLI::App& command, const std::string& path) {
  for (const auto& [name, value] : ReadConfigFile(path)) {
    CLI::Option* option = nullptr;
    try {
      option = command.get_option("--" + name);
    } catch (const CLI::OptionNotFound&) {
      throw BadInput(path + ": key '" + name + "'", "no such option of facecap detect",
                     "use the long flag names of facecap detect --help, without the dashes");
    }
    if (option->count() > 0 || name == "config") continue;
    try {
      option->add_result(value);
      option->run_callback();
    } catch (const CLI::Error& error) {
      throw BadInput(path + ": key '" + name + "'", error.what());
    }
  }
}

// truth/visibility.csv of a simulated take, by frame and camera: every marker's projection.
std::map<std::pair<int, int>, std::vector<TruthProjection>> ReadVisibilityTruth(
    const std::string& take) {
  const std::filesystem::path path = std::filesystem::path(take) / "truth" / "visibility.csv";
  if (!std::filesystem::exists(path))
    throw BadInput(path.string(), "no truth to evaluate against",
                   "--evaluate needs a simulated take (facecap simulate writes truth/)");
  const CsvTable table = ReadCsv(path);
  const int frame = table.Column("frame"), camera = table.Column("camera");
  const int visible = table.Column("visible"), fraction = table.Column("visible_fraction");
  const int u = table.Column("u_px"), v = table.Column("v_px");
  const int angle = table.Column("view_angle_deg");
  std::map<std::pair<int, int>, std::vector<TruthProjection>> truth;
  for (size_t row = 0; row < table.rows.size(); ++row)
    truth[{static_cast<int>(table.Integer(row, frame)),
           static_cast<int>(table.Integer(row, camera))}]
        .push_back({table.Number(row, u), table.Number(row, v), table.Number(row, fraction),
                    table.Integer(row, visible) != 0, table.Number(row, angle)});
  return truth;
}

struct DetectCommandOptions {
  std::string take;
  bool evaluate = false;
  DetectionAccuracyOptions accuracy;
  std::string out = "detections.csv";
  int frames = 0;  // 0: all.
  std::string polarity = "bright";
  std::string threshold_mode = "fixed";
  bool close = false;
  bool either_side = false;
  bool fixed_thresholds = false;
  std::string config;
  MarkerDetectorOptions detector;
};

void RunDetect(DetectCommandOptions& options) {
  MarkerDetectorOptions& detector_options = options.detector;
  detector_options.polarity =
      options.polarity == "dark" ? MarkerPolarity::kDark : MarkerPolarity::kBright;
  detector_options.threshold_mode = options.threshold_mode == "automatic"
                                        ? GradientThresholdMode::kAutomatic
                                        : GradientThresholdMode::kFixed;
  detector_options.close_gaps = options.close;
  detector_options.marker_side_edges = !options.either_side;
  detector_options.Check();

  TakeReader reader(options.take);
  std::map<std::pair<int, int>, std::vector<TruthProjection>> truth;
  if (options.evaluate) truth = ReadVisibilityTruth(options.take);
  DetectionAccuracyEvaluator evaluator(options.accuracy);
  for (const std::string& note : reader.notes()) std::cerr << "facecap detect: " << note << '\n';
  const int frames =
      options.frames > 0 ? std::min(options.frames, reader.frame_count()) : reader.frame_count();
  DetectionsCsvWriter csv(options.out);
  ProgressBar progress("detect", frames, "frames");
  int64_t detections = 0, capped_images = 0;
  std::map<std::string, int> warnings;
  std::vector<TakeMarkerDetector> detectors;
  for (int camera = 0; camera < reader.camera_count(); ++camera) {
    detectors.emplace_back(detector_options, !options.fixed_thresholds);
  }
  for (int frame = 0; frame < frames; ++frame) {
    const std::vector<cv::Mat> images = reader.ReadFrameSet(frame);
    for (int camera = 0; camera < static_cast<int>(images.size()); ++camera) {
      const MarkerDetectionResult result = detectors[camera].Detect(images[camera]);
      csv.AddImage(frame, camera, result.detections);
      if (options.evaluate) {
        std::vector<DetectedPoint> points;
        for (const MarkerDetection& d : result.detections) points.push_back({d.x_px, d.y_px});
        const auto it = truth.find({frame, camera});
        if (it == truth.end())
          throw BadInput(
              options.take + "/truth/visibility.csv",
              "no rows for frame " + std::to_string(frame) + ", camera " + std::to_string(camera),
              "the truth does not belong to these images: simulate the take again");
        evaluator.AddImage(it->second, points);
      }
      detections += static_cast<int64_t>(result.detections.size());
      if (result.candidates_capped) ++capped_images;
      for (const std::string& warning : result.warnings) ++warnings[warning];
    }
    progress.Update(frame + 1);
  }
  progress.Finish();
  csv.Close();
  const int images = frames * reader.camera_count();
  std::cout << "facecap detect: " << detections << " markers in " << images << " images (" << frames
            << " frames x " << reader.camera_count() << " cameras), "
            << (images > 0 ? static_cast<double>(detections) / images : 0.0)
            << " per image; written to " << options.out << '\n';
  if (capped_images > 0)
    std::cout << "facecap detect: " << capped_images
              << " images hit the candidate cap (--max-candidates)\n";
  if (options.evaluate) std::cout << evaluator.Result().ToJson() << '\n';
}

}  // namespace

void AddDetectCommand(CLI::App& app) {
  auto options = std::make_shared<DetectCommandOptions>();
  CLI::App* detect =
      app.add_subcommand("detect",
                         "Detect the markers in every image of a take (paper 3.1-3.2) and write "
                         "frame,camera,x_px,y_px,area_px,roundness to a CSV file.");
  detect->add_option("--config", options->config,
                     "file of detector options: a JSON object or TOML lines of the long flag "
                     "names, e.g. {\"gradient-threshold\": 48, \"polarity\": \"dark\"}; "
                     "flags given too win");
  MarkerDetectorOptions& d = options->detector;
  detect
      ->add_option("TAKE", options->take,
                   "take folder (rig.yaml and one video or folder per camera)")
      ->required();
  detect->add_option("--out", options->out, "CSV file to write")->capture_default_str();
  detect->add_flag("--evaluate", options->evaluate,
                   "hold the detections against the take's truth/visibility.csv (a simulated "
                   "take) and print recall, centroid RMS (fully and partly visible markers "
                   "apart) and false detections per image as one JSON line");
  detect
      ->add_option("--match-radius", options->accuracy.match_radius_px,
                   "--evaluate: a detection farther than this from every seen marker is false")
      ->capture_default_str();
  detect->add_option("--frames", options->frames, "detect in the first N frames only (0: all)")
      ->capture_default_str();
  detect->add_option("--polarity", options->polarity, "markers brighter or darker than the skin")
      ->check(CLI::IsMember({"bright", "dark"}))
      ->capture_default_str();
  detect
      ->add_option("--threshold-mode", options->threshold_mode,
                   "gradient threshold: fixed (--gradient-threshold) or automatic (from the "
                   "magnitude histogram)")
      ->check(CLI::IsMember({"fixed", "automatic"}))
      ->capture_default_str();
  detect
      ->add_option("--gradient-threshold", d.gradient_threshold,
                   "threshold on |gx|+|gy| of the 3x3 Sobel (0..2040)")
      ->capture_default_str();
  detect
      ->add_option("--automatic-factor", d.automatic_factor,
                   "automatic threshold = factor x median gradient magnitude")
      ->capture_default_str();
  detect->add_flag("--close", options->close,
                   "3x3 closing (gap filling) of the edges before the fill: for large ring-like "
                   "markers whose edge breaks; on a face it joins markers to lips and eyelids");
  detect->add_flag("--either-side", options->either_side,
                   "keep edge pixels on both sides of an edge (the paper's plain threshold) "
                   "instead of the marker's side only");
  detect
      ->add_option("--side-margin", d.marker_side_margin,
                   "marker-side edges: brighter (dark markers: darker) than the 3x3 mean by "
                   "more than this many grey levels")
      ->capture_default_str();
  detect->add_option("--min-area", d.min_area_px, "smallest region, pixels")->capture_default_str();
  detect->add_option("--max-area", d.max_area_px, "largest region, pixels")->capture_default_str();
  detect->add_option("--grow", d.centroid_grow_px, "centroid region grown by this many pixels")
      ->capture_default_str();
  detect->add_option("--ring", d.background_ring_px, "width of the background ring, pixels")
      ->capture_default_str();
  detect
      ->add_option("--weight-floor", d.weight_floor,
                   "centroid weights start at this coverage of a pixel by the disc (its contrast "
                   "over the step from background to the disc's plateau)")
      ->capture_default_str();
  detect
      ->add_option("--weight-saturation", d.weight_saturation,
                   "centroid weights stop growing at this coverage")
      ->capture_default_str();
  detect->add_flag("--rim-fit,!--no-rim-fit", d.rim_fit,
                   "refine each centre on the marker's rim (an ellipse through the points, along "
                   "rays from the centroid, halfway in grey from the marker to the skin beyond "
                   "it), where the skin beside it is not a plane; --no-rim-fit: the weighted "
                   "centroid alone");
  detect
      ->add_option("--min-contrast", d.min_contrast,
                   "grey at the centroid minus the background, at least")
      ->capture_default_str();
  detect
      ->add_option("--min-centre-grey", d.min_centre_grey,
                   "bright markers: grey at the centroid at least")
      ->capture_default_str();
  detect
      ->add_option("--max-centre-grey", d.max_centre_grey,
                   "dark markers: grey at the centroid at most")
      ->capture_default_str();
  detect
      ->add_option("--faint-grey", d.faint_grey,
                   "with --weak-contrast: reject a detection fainter than this grey and weaker "
                   "than that contrast (lit skin); default: set per camera from its first frame")
      ->capture_default_str();
  detect
      ->add_option("--weak-contrast", d.weak_contrast,
                   "see --faint-grey; 0 with no --fixed-thresholds: from each camera's first frame")
      ->capture_default_str();
  detect->add_flag("--fixed-thresholds", options->fixed_thresholds,
                   "no faint-and-weak rule from the first frame: the thresholds as given");
  detect
      ->add_option("--min-roundness", d.min_roundness,
                   "minor/major axis ratio of the weighted second moments, at least")
      ->capture_default_str();
  detect
      ->add_option("--split-depth", d.split_min_depth,
                   "split a region holding several markers (touching, or joined by a lit lip) at "
                   "the saddles between maxima standing at least this many grey levels above "
                   "them; 0: no splitting")
      ->capture_default_str();
  detect
      ->add_option("--max-candidates", d.max_candidates,
                   "regions measured per image at most (bounds the time on noise)")
      ->capture_default_str();
  detect->callback([options, detect] {
    if (!options->config.empty()) ApplyConfigFile(*detect, options->config);
    RunDetect(*options);
  });
}

}  // namespace facecap::app
