#include "scenes/dataset_spec.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cad/part_catalogue.h"
#include "scenes/json_reader.h"
#include "scenes/scene_json_value.h"

namespace palletlab::scenes {
namespace {

using nlohmann::json;

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  for (const std::string& n : names) {
    if (n == name) return true;
  }
  return false;
}

void RequireCataloguePart(const std::string& name, const std::string& field) {
  if (!cad::IsCataloguePart(name)) {
    throw std::invalid_argument(field + ": " + cad::UnknownCataloguePartMessage(name));
  }
}

// Runs `check` and turns its std::invalid_argument into an error naming the file and block.
template <typename Check>
void CheckAt(const JsonLocation& at, const Check& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    ThrowJsonError(at, e.what());
  }
}

ThesisProtocolOptions ReadThesisProtocol(const json& value, const JsonLocation& at) {
  ThesisProtocolOptions o;
  JsonObjectReader(value, at)
      .Optional("parts", o.parts)
      .Optional("min_pose_probability", o.min_pose_probability)
      .Optional("max_poses", o.max_poses)
      .Optional("yaw_steps", o.yaw_steps)
      .Optional("yaw_step_deg", o.yaw_step_deg)
      .Optional("centre_xy_mm", o.centre_xy_mm)
      .Finish();
  return o;
}

json ThesisProtocolToJson(const ThesisProtocolOptions& o) {
  return {{"parts", o.parts},
          {"min_pose_probability", o.min_pose_probability},
          {"max_poses", o.max_poses},
          {"yaw_steps", o.yaw_steps},
          {"yaw_step_deg", o.yaw_step_deg},
          {"centre_xy_mm", ToJson(o.centre_xy_mm)}};
}

WeightedPart ReadWeightedPart(const json& value, const JsonLocation& at) {
  WeightedPart p;
  JsonObjectReader(value, at).Required("part", p.part).Optional("weight", p.weight).Finish();
  return p;
}

RandomPalletOptions ReadRandomPallet(const json& value, const JsonLocation& at) {
  RandomPalletOptions o;
  JsonObjectReader(value, at)
      .Optional("frames", o.frames)
      .OptionalArray<WeightedPart>("parts", o.parts, ReadWeightedPart)
      .Optional("min_parts", o.min_parts)
      .Optional("max_parts", o.max_parts)
      .Optional("min_pose_probability", o.min_pose_probability)
      .Optional("min_gap_mm", o.min_gap_mm)
      .Optional("allow_touching", o.allow_touching)
      .Optional("touching_probability", o.touching_probability)
      .Optional("region_mm", o.region_mm)
      .Optional("edge_margin_mm", o.edge_margin_mm)
      .Optional("slot_rows", o.slot_rows)
      .Optional("slot_cols", o.slot_cols)
      .Optional("max_attempts_per_part", o.max_attempts_per_part)
      .Finish();
  return o;
}

json RandomPalletToJson(const RandomPalletOptions& o) {
  json parts = json::array();
  for (const WeightedPart& p : o.parts) parts.push_back({{"part", p.part}, {"weight", p.weight}});
  return {{"frames", o.frames},
          {"parts", parts},
          {"min_parts", o.min_parts},
          {"max_parts", o.max_parts},
          {"min_pose_probability", o.min_pose_probability},
          {"min_gap_mm", o.min_gap_mm},
          {"allow_touching", o.allow_touching},
          {"touching_probability", o.touching_probability},
          {"region_mm", ToJson(o.region_mm)},
          {"edge_margin_mm", o.edge_margin_mm},
          {"slot_rows", o.slot_rows},
          {"slot_cols", o.slot_cols},
          {"max_attempts_per_part", o.max_attempts_per_part}};
}

DefaultRigOptions ReadRigOptions(const json& value, const JsonLocation& at) {
  DefaultRigOptions o;
  JsonObjectReader(value, at)
      .Optional("distance_mm", o.distance_mm)
      .Optional("baseline_mm", o.baseline_mm)
      .Optional("tilt_deg", o.tilt_deg)
      .Optional("width_px", o.width_px)
      .Optional("height_px", o.height_px)
      .Optional("region_mm", o.region_mm)
      .Optional("margin_px", o.margin_px)
      .Finish();
  return o;
}

json RigOptionsToJson(const DefaultRigOptions& o) {
  return {{"distance_mm", o.distance_mm},
          {"baseline_mm", o.baseline_mm},
          {"tilt_deg", o.tilt_deg},
          {"width_px", o.width_px},
          {"height_px", o.height_px},
          {"region_mm", o.region_mm},
          {"margin_px", o.margin_px}};
}

SweepOptions ReadSweep(const json& value, const JsonLocation& at) {
  SweepOptions o;
  JsonObjectReader reader(value, at);
  reader.OptionalChoice("axis", o.axis, SweepAxisNames())
      .Optional("values", o.values)
      .Optional("from", o.from)
      .Optional("to", o.to)
      .Optional("steps", o.steps)
      .Optional("target_part", o.target_part)
      .Optional("occluder_size_mm", o.occluder_size_mm)
      .Optional("occluder_gap_mm", o.occluder_gap_mm)
      .Optional("tube_spacing_mm", o.tube_spacing_mm)
      .Optional("material", o.material);
  if (const json* rig = reader.Find("rig")) o.rig = ReadRigOptions(*rig, at.Child("rig"));
  reader.Finish();
  return o;
}

json SweepToJson(const SweepOptions& o) {
  return {{"axis", o.axis},
          {"values", o.values},
          {"from", o.from},
          {"to", o.to},
          {"steps", o.steps},
          {"target_part", o.target_part},
          {"occluder_size_mm", ToJson(o.occluder_size_mm)},
          {"occluder_gap_mm", o.occluder_gap_mm},
          {"tube_spacing_mm", o.tube_spacing_mm},
          {"material", o.material},
          {"rig", RigOptionsToJson(o.rig)}};
}

SceneListOptions ReadSceneList(const json& value, const JsonLocation& at) {
  SceneListOptions o;
  JsonObjectReader(value, at).Optional("files", o.files).Finish();
  return o;
}

// A base scene with one part at the centre in its most likely pose, for the sweeps.
DatasetSpec SweepSpec(const std::string& axis, const std::vector<double>& values) {
  DatasetSpec spec;
  spec.generator = "sweep";
  PlacedPart part;
  part.part = "stepped_block";
  part.yaw_deg = 30.0;
  spec.base.parts = {part};
  spec.sweep.axis = axis;
  spec.sweep.values = values;
  return spec;
}

std::vector<double> Steps(double from, double to, int steps) {
  SweepOptions o;
  o.from = from;
  o.to = to;
  o.steps = steps;
  return o.Values();
}

}  // namespace

std::vector<std::string> DiacPartNames() {
  return {"small_block",
          "stepped_block",
          "l_bracket",
          "dovetail_block",
          "slotted_block",
          "hex_prism_bore",
          "pin",
          "sleeve",
          "stepped_pin",
          "long_shaft",
          "flange",
          "spool",
          "glass_tube"};
}

std::vector<WeightedPart> EveryCataloguePart() {
  std::vector<WeightedPart> parts;
  for (const std::string& name : cad::CatalogueNames()) parts.push_back({name, 1.0});
  return parts;
}

std::vector<std::string> SomaPartNames() {
  return {"soma_v", "soma_l", "soma_t", "soma_z", "soma_a", "soma_b", "soma_p"};
}

void ThesisProtocolOptions::Check() const {
  Require(!parts.empty(), "parts must not be empty");
  for (size_t i = 0; i < parts.size(); ++i) {
    RequireCataloguePart(parts[i], "parts[" + std::to_string(i) + "]");
  }
  Require(min_pose_probability >= 0.0 && min_pose_probability <= 1.0,
          "min_pose_probability must lie in [0, 1]");
  Require(max_poses >= 1, "max_poses must be >= 1");
  Require(yaw_steps >= 1, "yaw_steps must be >= 1");
  Require(std::isfinite(yaw_step_deg), "yaw_step_deg must be finite");
  Require(centre_xy_mm.allFinite(), "centre_xy_mm must be finite");
}

void RandomPalletOptions::Check() const {
  Require(frames >= 0, "frames must be >= 0");
  Require(!parts.empty(), "parts must not be empty");
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string at = "parts[" + std::to_string(i) + "]";
    RequireCataloguePart(parts[i].part, at + ".part");
    Require(parts[i].weight > 0.0 && std::isfinite(parts[i].weight),
            at + ".weight must be positive");
  }
  Require(min_parts >= 1 && min_parts <= max_parts, "need 1 <= min_parts <= max_parts");
  Require(min_pose_probability >= 0.0 && min_pose_probability <= 1.0,
          "min_pose_probability must lie in [0, 1]");
  Require(min_gap_mm >= 0.0 && std::isfinite(min_gap_mm), "min_gap_mm must be >= 0");
  Require(touching_probability >= 0.0 && touching_probability <= 1.0,
          "touching_probability must lie in [0, 1]");
  Require(region_mm.allFinite() && region_mm.minCoeff() > 0.0, "region_mm must be positive");
  Require(edge_margin_mm >= 0.0 && std::isfinite(edge_margin_mm), "edge_margin_mm must be >= 0");
  // Beyond these, every frame would be generated empty (no part fits) and still pass as valid.
  Require(2.0 * edge_margin_mm < region_mm.minCoeff(),
          "edge_margin_mm must leave room in region_mm (2 x margin < the smaller side)");
  Require(max_parts == 1 || min_gap_mm < region_mm.maxCoeff(),
          "min_gap_mm must be smaller than region_mm's larger side, or no second part fits");
  Require(slot_rows >= 0 && slot_cols >= 0 && (slot_rows > 0) == (slot_cols > 0),
          "slot_rows and slot_cols must both be 0 or both positive");
  Require(max_attempts_per_part >= 1, "max_attempts_per_part must be >= 1");
}

std::vector<std::string> SweepAxisNames() {
  return {"occlusion",
          "light_intensity",
          "light_direction",
          "tube_count",
          "roughness",
          "metalness",
          "sensor_noise",
          "baseline",
          "distance"};
}

std::vector<double> SweepOptions::Values() const {
  if (!values.empty()) return values;
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    out.push_back(steps == 1 ? from : from + (to - from) * i / (steps - 1));
  }
  return out;
}

void SweepOptions::Check() const {
  Require(Contains(SweepAxisNames(), axis), "axis: unknown sweep axis '" + axis + "'");
  Require(steps >= 0, "steps must be >= 0");
  Require(std::isfinite(from) && std::isfinite(to), "from and to must be finite");
  const std::vector<double> all = Values();
  Require(!all.empty(), "a sweep needs values (or from/to/steps)");
  for (const double v : all) {
    Require(std::isfinite(v), "values must be finite");
    if (axis == "light_intensity" || axis == "sensor_noise") {
      Require(v >= 0.0, "values must be >= 0 for axis " + axis);
    } else if (axis == "tube_count") {
      Require(v >= 0.0 && v == std::round(v), "tube_count values must be whole numbers >= 0");
    } else if (axis == "roughness") {
      Require(v >= 0.001 && v <= 1.0, "roughness values must lie in [0.001, 1]");
    } else if (axis == "metalness") {
      Require(v >= 0.0 && v <= 1.0, "metalness values must lie in [0, 1]");
    } else if (axis == "baseline" || axis == "distance") {
      Require(v > 0.0, "values must be positive for axis " + axis);
    }
  }
  Require(target_part >= 0, "target_part must be >= 0");
  Require(occluder_size_mm.allFinite() && occluder_size_mm.minCoeff() > 0.0,
          "occluder_size_mm must be positive");
  Require(occluder_gap_mm >= 0.0, "occluder_gap_mm must be >= 0");
  Require(tube_spacing_mm > 0.0, "tube_spacing_mm must be positive");
  try {
    rig.Check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("rig.") + e.what());
  }
}

void DatasetSpec::Check() const {
  Require(Contains(GeneratorNames(), generator),
          "generator: unknown generator '" + generator + "'");
  CheckFields(base);
  if (generator == "thesis_protocol") {
    thesis_protocol.Check();
  } else if (generator == "random_pallet") {
    random_pallet.Check();
  } else if (generator == "sweep") {
    sweep.Check();
    Require(sweep.target_part < static_cast<int>(base.parts.size()),
            "sweep.target_part must index a part of the base scene (a sweep varies the base "
            "scene's parts)");
  } else if (generator == "scenes") {
    Require(!scenes.files.empty(), "scenes.files must not be empty");
  }
}

std::vector<std::string> GeneratorNames() {
  return {"thesis_protocol", "random_pallet", "sweep", "scenes"};
}

std::string FrameName(const DatasetSpec& spec, int k) {
  if (spec.generator == "scenes" && k >= 0 && k < static_cast<int>(spec.scenes.files.size()))
    return (spec.scenes.base_dir / spec.scenes.files[k]).string();
  return "frame " + std::to_string(k);
}

std::vector<std::string> BuiltInDatasetSpecNames() {
  std::vector<std::string> names = {"thesis_protocol",
                                    "thesis_protocol_quick",
                                    "soma_protocol",
                                    "random_pallet",
                                    "random_pallet_touching",
                                    "random_pallet_slotted"};
  for (const std::string& axis : SweepAxisNames()) names.push_back("sweep_" + axis);
  return names;
}

DatasetSpec BuiltInDatasetSpec(const std::string& name) {
  DatasetSpec spec;
  if (name == "thesis_protocol") {
    spec.generator = "thesis_protocol";
  } else if (name == "thesis_protocol_quick") {
    // Every realistic stable position of every DIAC part, as the full protocol, but turned twice
    // (0° and 90°) instead of eight times: 56 frames, which renders in a few minutes on 2 cores
    // and is what `palletlab run` uses by default.
    spec.generator = "thesis_protocol";
    spec.thesis_protocol.yaw_steps = 2;
    spec.thesis_protocol.yaw_step_deg = 90.0;
  } else if (name == "soma_protocol") {
    spec.generator = "thesis_protocol";
    spec.thesis_protocol.parts = SomaPartNames();
  } else if (name == "random_pallet" || name == "random_pallet_touching" ||
             name == "random_pallet_slotted") {
    spec.generator = "random_pallet";
    if (name == "random_pallet_touching") spec.random_pallet.allow_touching = true;
    if (name == "random_pallet_slotted") {
      spec.random_pallet.slot_rows = 3;
      spec.random_pallet.slot_cols = 3;
      spec.random_pallet.min_parts = 4;
      spec.random_pallet.max_parts = 9;
    }
  } else if (name == "sweep_occlusion") {
    spec = SweepSpec("occlusion", Steps(-60, 60, 13));
  } else if (name == "sweep_light_intensity") {
    spec = SweepSpec("light_intensity", Steps(0.25, 2.0, 8));
  } else if (name == "sweep_light_direction") {
    spec = SweepSpec("light_direction", Steps(0, 90, 7));
  } else if (name == "sweep_tube_count") {
    spec = SweepSpec("tube_count", Steps(1, 4, 4));
  } else if (name == "sweep_roughness") {
    spec = SweepSpec("roughness", {0.02, 0.05, 0.1, 0.2, 0.3, 0.5});
  } else if (name == "sweep_metalness") {
    spec = SweepSpec("metalness", Steps(0, 1, 5));
  } else if (name == "sweep_sensor_noise") {
    spec = SweepSpec("sensor_noise", Steps(0, 40, 5));
  } else if (name == "sweep_baseline") {
    spec = SweepSpec("baseline", Steps(60, 240, 7));
  } else if (name == "sweep_distance") {
    spec = SweepSpec("distance", Steps(500, 1000, 6));
  } else {
    std::string list;
    for (const std::string& n : BuiltInDatasetSpecNames()) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown built-in dataset spec '" + name + "' (known: " + list +
                                ")");
  }
  spec.Check();
  return spec;
}

DatasetSpec DatasetSpecFromJson(const std::string& text,
                                const std::string& source,
                                const std::filesystem::path& base_dir) {
  const json root = ParseJsonText(text, source);
  const JsonLocation at{source, ""};
  DatasetSpec spec;
  JsonObjectReader reader(root, at);
  reader.OptionalChoice("generator", spec.generator, GeneratorNames()).Optional("seed", spec.seed);
  if (const json* v = reader.Find("base")) spec.base = SceneFromJsonValue(*v, at.Child("base"));
  if (const json* v = reader.Find("thesis_protocol")) {
    spec.thesis_protocol = ReadThesisProtocol(*v, at.Child("thesis_protocol"));
  }
  if (const json* v = reader.Find("random_pallet")) {
    spec.random_pallet = ReadRandomPallet(*v, at.Child("random_pallet"));
  }
  if (const json* v = reader.Find("sweep")) spec.sweep = ReadSweep(*v, at.Child("sweep"));
  if (const json* v = reader.Find("scenes")) spec.scenes = ReadSceneList(*v, at.Child("scenes"));
  reader.Finish();
  // Each generator reads only its own block: another one would be ignored without a word.
  for (const char* block : {"thesis_protocol", "random_pallet", "sweep", "scenes"}) {
    if (reader.Has(block) && spec.generator != block) {
      ThrowJsonError(at.Child(block),
                     "the options of generator '" + std::string(block) +
                         "', but the generator is '" + spec.generator + "'; they would be ignored");
    }
  }
  spec.scenes.base_dir = base_dir;
  // Name the generator's block in option errors, the top level otherwise.
  const bool has_block = reader.Has(spec.generator);
  CheckAt(has_block ? at.Child(spec.generator) : at, [&] { spec.Check(); });
  return spec;
}

DatasetSpec ReadDatasetSpecFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the dataset spec file");
  std::ostringstream text;
  text << in.rdbuf();
  return DatasetSpecFromJson(text.str(), file.string(), file.parent_path());
}

std::string DatasetSpecToJson(const DatasetSpec& spec) {
  json root = {
      {"generator", spec.generator}, {"seed", spec.seed}, {"base", SceneToJsonValue(spec.base)}};
  if (spec.generator == "thesis_protocol") {
    root["thesis_protocol"] = ThesisProtocolToJson(spec.thesis_protocol);
  } else if (spec.generator == "random_pallet") {
    root["random_pallet"] = RandomPalletToJson(spec.random_pallet);
  } else if (spec.generator == "sweep") {
    root["sweep"] = SweepToJson(spec.sweep);
  } else if (spec.generator == "scenes") {
    root["scenes"] = {{"files", spec.scenes.files}};
  }
  return root.dump(2) + "\n";
}

std::ostream& operator<<(std::ostream& os, const ThesisProtocolOptions& options) {
  os << "ThesisProtocolOptions{" << options.parts.size()
     << " parts, min_pose_probability=" << options.min_pose_probability
     << ", max_poses=" << options.max_poses << ", yaw_steps=" << options.yaw_steps
     << ", yaw_step_deg=" << options.yaw_step_deg << ", centre_xy_mm=(" << options.centre_xy_mm.x()
     << ", " << options.centre_xy_mm.y() << ")}";
  return os;
}

std::ostream& operator<<(std::ostream& os, const RandomPalletOptions& options) {
  return os << "RandomPalletOptions{frames=" << options.frames << ", " << options.parts.size()
            << " parts, " << options.min_parts << ".." << options.max_parts
            << " per frame, min_gap_mm=" << options.min_gap_mm
            << ", allow_touching=" << (options.allow_touching ? "true" : "false")
            << ", slots=" << options.slot_rows << "x" << options.slot_cols << "}";
}

std::ostream& operator<<(std::ostream& os, const SweepOptions& options) {
  os << "SweepOptions{axis=" << options.axis << ", values=[";
  const std::vector<double> values = options.Values();
  for (size_t i = 0; i < values.size(); ++i) os << (i ? ", " : "") << values[i];
  return os << "]}";
}

std::ostream& operator<<(std::ostream& os, const DatasetSpec& spec) {
  os << "DatasetSpec{generator=" << spec.generator << ", seed=" << spec.seed << ", ";
  if (spec.generator == "thesis_protocol") os << spec.thesis_protocol;
  if (spec.generator == "random_pallet") os << spec.random_pallet;
  if (spec.generator == "sweep") os << spec.sweep;
  if (spec.generator == "scenes") os << spec.scenes.files.size() << " scene files";
  return os << "}";
}

bool IsDatasetSpecJson(const std::string& text) {
  const nlohmann::json root = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  return root.is_object() && root.contains("generator");
}

}  // namespace palletlab::scenes
