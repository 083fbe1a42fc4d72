#include "scenes/scene_json.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cad/part_catalogue.h"
#include "scenes/camera_json.h"
#include "scenes/json_reader.h"
#include "scenes/scene_json_value.h"

namespace palletlab::scenes {
namespace {

using nlohmann::json;

template <typename Enum>
struct EnumNames {
  std::vector<std::pair<Enum, std::string>> names;

  std::string Name(Enum value) const {
    for (const auto& [v, n] : names) {
      if (v == value) return n;
    }
    return "unknown";
  }
  std::vector<std::string> All() const {
    std::vector<std::string> all;
    for (const auto& [v, n] : names) all.push_back(n);
    return all;
  }
  Enum Read(JsonObjectReader& reader, const std::string& key, Enum fallback) const {
    std::string text = Name(fallback);
    reader.OptionalChoice(key, text, All());
    for (const auto& [v, n] : names) {
      if (n == text) return v;
    }
    return fallback;
  }
};

const EnumNames<MaterialModel> kMaterialModels{{{MaterialModel::kDiffuse, "diffuse"},
                                                {MaterialModel::kConductor, "conductor"},
                                                {MaterialModel::kPlastic, "plastic"},
                                                {MaterialModel::kGlass, "glass"}}};
const EnumNames<Grain> kGrains{{{Grain::kAlongX, "along_x"}, {Grain::kAroundZ, "around_z"}}};
const EnumNames<ClutterShape> kClutterShapes{
    {{ClutterShape::kBox, "box"}, {ClutterShape::kCylinder, "cylinder"}}};
const EnumNames<LightType> kLightTypes{{{LightType::kRectangle, "rectangle"},
                                        {LightType::kTube, "tube"},
                                        {LightType::kPoint, "point"},
                                        {LightType::kAmbient, "ambient"}}};

Material ReadMaterial(const json& value, const JsonLocation& at) {
  Material m;
  JsonObjectReader reader(value, at);
  // "base" starts from a preset, so a sweep can write {"base": "steel",
  // "roughness": 0.05}.
  std::string base;
  reader.Optional("base", base);
  if (!base.empty()) {
    const std::optional<Material> preset = MaterialPreset(base);
    if (!preset) ThrowJsonError(at.Child("base"), "unknown material preset '" + base + "'");
    m = *preset;
  }
  m.model = kMaterialModels.Read(reader, "model", m.model);
  m.grain = kGrains.Read(reader, "grain", m.grain);
  reader.Optional("albedo", m.albedo)
      .Optional("eta", m.eta)
      .Optional("kappa", m.kappa)
      .Optional("roughness", m.roughness)
      .Optional("anisotropy", m.anisotropy)
      .Optional("ior", m.ior)
      .Finish();
  return m;
}

json MaterialToJson(const Material& m) {
  return {{"model", kMaterialModels.Name(m.model)},
          {"albedo", ToJson(m.albedo)},
          {"eta", ToJson(m.eta)},
          {"kappa", ToJson(m.kappa)},
          {"roughness", m.roughness},
          {"anisotropy", m.anisotropy},
          {"grain", kGrains.Name(m.grain)},
          {"ior", m.ior}};
}

PalletSlot ReadSlot(const json& value, const JsonLocation& at) {
  PalletSlot slot;
  JsonObjectReader(value, at)
      .Optional("centre_mm", slot.centre_mm)
      .Optional("size_mm", slot.size_mm)
      .Optional("yaw_deg", slot.yaw_deg)
      .Finish();
  return slot;
}

Pallet ReadPallet(const json& value, const JsonLocation& at) {
  Pallet pallet;
  JsonObjectReader reader(value, at);
  reader.Optional("size_mm", pallet.size_mm)
      .Optional("thickness_mm", pallet.thickness_mm)
      .Optional("material", pallet.material)
      .OptionalArray<PalletSlot>("slots", pallet.slots, ReadSlot)
      .Finish();
  return pallet;
}

json PalletToJson(const Pallet& pallet) {
  json slots = json::array();
  for (const PalletSlot& s : pallet.slots) {
    slots.push_back({{"centre_mm", ToJson(s.centre_mm)},
                     {"size_mm", ToJson(s.size_mm)},
                     {"yaw_deg", s.yaw_deg}});
  }
  return {{"size_mm", ToJson(pallet.size_mm)},
          {"thickness_mm", pallet.thickness_mm},
          {"material", pallet.material},
          {"slots", slots}};
}

PlacedPart ReadPlacedPart(const json& value, const JsonLocation& at) {
  PlacedPart p;
  JsonObjectReader reader(value, at);
  reader.Optional("part", p.part)
      .Optional("mesh_file", p.mesh_file)
      .Optional("mesh_scale_to_mm", p.mesh_scale_to_mm)
      .Optional("material", p.material);
  if (const json* pose = reader.Find("world_from_part")) {
    Eigen::Isometry3d world_from_part;
    ReadJsonValue(*pose, at.Child("world_from_part"), world_from_part);
    p.world_from_part = world_from_part;
  }
  reader.Optional("stable_pose", p.stable_pose)
      .Optional("yaw_deg", p.yaw_deg)
      .Optional("xy_mm", p.xy_mm)
      .Finish();
  if (p.part.empty() == p.mesh_file.empty()) {
    ThrowJsonError(at, "give exactly one of 'part' (a catalogue name) and 'mesh_file'");
  }
  if (!p.part.empty() && !cad::IsCataloguePart(p.part)) {
    ThrowJsonError(at.Child("part"), cad::UnknownCataloguePartMessage(p.part));
  }
  if (p.world_from_part &&
      (reader.Has("stable_pose") || reader.Has("yaw_deg") || reader.Has("xy_mm"))) {
    ThrowJsonError(at,
                   "give either 'world_from_part' or "
                   "'stable_pose'/'yaw_deg'/'xy_mm', not both");
  }
  return p;
}

json PlacedPartToJson(const PlacedPart& p) {
  json out = json::object();
  if (!p.part.empty()) out["part"] = p.part;
  if (!p.mesh_file.empty()) {
    out["mesh_file"] = p.mesh_file;
    out["mesh_scale_to_mm"] = p.mesh_scale_to_mm;
  }
  out["material"] = p.material;
  if (p.world_from_part) {
    out["world_from_part"] = ToJson(*p.world_from_part);
  } else {
    out["stable_pose"] = p.stable_pose;
    out["yaw_deg"] = p.yaw_deg;
    out["xy_mm"] = ToJson(p.xy_mm);
  }
  return out;
}

ClutterItem ReadClutter(const json& value, const JsonLocation& at) {
  ClutterItem item;
  JsonObjectReader reader(value, at);
  item.shape = kClutterShapes.Read(reader, "shape", item.shape);
  reader.Optional("size_mm", item.size_mm)
      .Optional("world_from_item", item.world_from_item)
      .Optional("material", item.material)
      .Finish();
  return item;
}

json ClutterToJson(const ClutterItem& item) {
  return {{"shape", kClutterShapes.Name(item.shape)},
          {"size_mm", ToJson(item.size_mm)},
          {"world_from_item", ToJson(item.world_from_item)},
          {"material", item.material}};
}

PrintedCircle ReadPrintedCircle(const json& value, const JsonLocation& at) {
  PrintedCircle circle;
  JsonObjectReader(value, at)
      .Optional("centre_mm", circle.centre_mm)
      .Optional("radius_mm", circle.radius_mm)
      .Finish();
  return circle;
}

PrintedSheet ReadPrintedSheet(const json& value, const JsonLocation& at) {
  PrintedSheet sheet;
  JsonObjectReader reader(value, at);
  reader.Optional("size_mm", sheet.size_mm).Optional("thickness_mm", sheet.thickness_mm);
  if (const json* pose = reader.Find("world_from_sheet")) {
    Eigen::Isometry3d world_from_sheet;
    ReadJsonValue(*pose, at.Child("world_from_sheet"), world_from_sheet);
    sheet.world_from_sheet = world_from_sheet;
  }
  reader.Optional("xy_mm", sheet.xy_mm)
      .Optional("yaw_deg", sheet.yaw_deg)
      .Optional("paper_material", sheet.paper_material)
      .Optional("ink_material", sheet.ink_material)
      .OptionalArray<PrintedCircle>("circles", sheet.circles, ReadPrintedCircle)
      .Finish();
  if (sheet.world_from_sheet && (reader.Has("xy_mm") || reader.Has("yaw_deg"))) {
    ThrowJsonError(at, "give either 'world_from_sheet' or 'xy_mm'/'yaw_deg', not both");
  }
  return sheet;
}

json PrintedSheetToJson(const PrintedSheet& sheet) {
  json circles = json::array();
  for (const PrintedCircle& c : sheet.circles) {
    circles.push_back({{"centre_mm", ToJson(c.centre_mm)}, {"radius_mm", c.radius_mm}});
  }
  json out = {{"size_mm", ToJson(sheet.size_mm)},
              {"thickness_mm", sheet.thickness_mm},
              {"paper_material", sheet.paper_material},
              {"ink_material", sheet.ink_material},
              {"circles", circles}};
  if (sheet.world_from_sheet) {
    out["world_from_sheet"] = ToJson(*sheet.world_from_sheet);
  } else {
    out["xy_mm"] = ToJson(sheet.xy_mm);
    out["yaw_deg"] = sheet.yaw_deg;
  }
  return out;
}

Light ReadLight(const json& value, const JsonLocation& at) {
  Light light;
  JsonObjectReader reader(value, at);
  light.type = kLightTypes.Read(reader, "type", light.type);
  reader.Optional("position_mm", light.position_mm)
      .Optional("normal", light.normal)
      .Optional("axis", light.axis)
      .Optional("size_mm", light.size_mm)
      .Optional("radius_mm", light.radius_mm)
      .Optional("length_mm", light.length_mm)
      .Optional("radiance", light.radiance)
      .Finish();
  return light;
}

json LightToJson(const Light& light) {
  return {{"type", kLightTypes.Name(light.type)},
          {"position_mm", ToJson(light.position_mm)},
          {"normal", ToJson(light.normal)},
          {"axis", ToJson(light.axis)},
          {"size_mm", ToJson(light.size_mm)},
          {"radius_mm", light.radius_mm},
          {"length_mm", light.length_mm},
          {"radiance", ToJson(light.radiance)}};
}

Sensor ReadSensor(const json& value, const JsonLocation& at) {
  Sensor s;
  JsonObjectReader(value, at)
      .Optional("exposure", s.exposure)
      .Optional("full_well_electrons", s.full_well_electrons)
      .Optional("shot_noise", s.shot_noise)
      .Optional("read_noise_electrons", s.read_noise_electrons)
      .Optional("gain", s.gain)
      .Optional("bits", s.bits)
      .Optional("rgb", s.rgb)
      .Optional("defocus_blur_px", s.defocus_blur_px)
      .Optional("vignetting", s.vignetting)
      .Finish();
  return s;
}

json SensorToJson(const Sensor& s) {
  return {{"exposure", s.exposure},
          {"full_well_electrons", s.full_well_electrons},
          {"shot_noise", s.shot_noise},
          {"read_noise_electrons", s.read_noise_electrons},
          {"gain", s.gain},
          {"bits", s.bits},
          {"rgb", s.rgb},
          {"defocus_blur_px", s.defocus_blur_px},
          {"vignetting", s.vignetting}};
}

RenderSettings ReadRender(const json& value, const JsonLocation& at) {
  RenderSettings r;
  JsonObjectReader(value, at)
      .Optional("samples_per_pixel", r.samples_per_pixel)
      .Optional("max_depth", r.max_depth)
      .Optional("roulette_start_depth", r.roulette_start_depth)
      .Optional("seed", r.seed)
      .Optional("regularise_roughness", r.regularise_roughness)
      .Optional("indirect_clamp", r.indirect_clamp)
      .Optional("straight_through_glass", r.straight_through_glass)
      .Optional("smooth_shading", r.smooth_shading)
      .Optional("adaptive_max_samples_per_pixel", r.adaptive_max_samples_per_pixel)
      .Optional("adaptive_noise_grey", r.adaptive_noise_grey)
      .Finish();
  return r;
}

json RenderToJson(const RenderSettings& r) {
  return {{"samples_per_pixel", r.samples_per_pixel},
          {"max_depth", r.max_depth},
          {"roulette_start_depth", r.roulette_start_depth},
          {"seed", r.seed},
          {"regularise_roughness", r.regularise_roughness},
          {"indirect_clamp", r.indirect_clamp},
          {"straight_through_glass", r.straight_through_glass},
          {"smooth_shading", r.smooth_shading},
          {"adaptive_max_samples_per_pixel", r.adaptive_max_samples_per_pixel},
          {"adaptive_noise_grey", r.adaptive_noise_grey}};
}

}  // namespace

Scene SceneFromJsonValue(const json& value, const JsonLocation& at) {
  Scene scene = DefaultScene();
  JsonObjectReader reader(value, at);
  if (const json* v = reader.Find("pallet")) scene.pallet = ReadPallet(*v, at.Child("pallet"));
  reader.OptionalArray<PlacedPart>("parts", scene.parts, ReadPlacedPart)
      .OptionalArray<ClutterItem>("clutter", scene.clutter, ReadClutter)
      .OptionalArray<PrintedSheet>("printed_sheets", scene.printed_sheets, ReadPrintedSheet)
      .OptionalArray<Light>("lights", scene.lights, ReadLight);
  if (const json* v = reader.Find("rig")) scene.rig = ReadStereoRig(*v, at.Child("rig"));
  if (const json* v = reader.Find("sensor")) scene.sensor = ReadSensor(*v, at.Child("sensor"));
  if (const json* v = reader.Find("render")) scene.render = ReadRender(*v, at.Child("render"));
  if (const json* v = reader.Find("materials")) {
    const JsonLocation materials_at = at.Child("materials");
    if (!v->is_object()) ThrowJsonError(materials_at, "expected an object of named materials");
    for (const auto& [name, material] : v->items()) {
      scene.materials[name] = ReadMaterial(material, materials_at.Child(name));
    }
  }
  reader.Finish();
  try {
    CheckFields(scene);
  } catch (const std::invalid_argument& e) {
    // A field check names the field itself; prefix the location only inside a larger file.
    if (at.path.empty()) throw std::runtime_error(at.file + ": " + e.what());
    ThrowJsonError(at, e.what());
  }
  return scene;
}

Scene SceneFromJson(const std::string& text, const std::string& source) {
  const json root = ParseJsonText(text, source);
  return SceneFromJsonValue(root, JsonLocation{source, ""});
}

Scene ReadSceneFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  Scene scene = SceneFromJson(text.str(), file.string());
  const std::filesystem::path folder = std::filesystem::absolute(file).parent_path();
  for (PlacedPart& part : scene.parts) {
    if (!part.mesh_file.empty() && std::filesystem::path(part.mesh_file).is_relative())
      part.mesh_file = (folder / part.mesh_file).lexically_normal().string();
  }
  return scene;
}

json SceneToJsonValue(const Scene& scene) {
  json parts = json::array(), clutter = json::array(), lights = json::array();
  for (const PlacedPart& p : scene.parts) parts.push_back(PlacedPartToJson(p));
  for (const ClutterItem& c : scene.clutter) clutter.push_back(ClutterToJson(c));
  json sheets = json::array();
  for (const PrintedSheet& s : scene.printed_sheets) sheets.push_back(PrintedSheetToJson(s));
  for (const Light& l : scene.lights) lights.push_back(LightToJson(l));
  json materials = json::object();
  for (const auto& [name, m] : scene.materials) materials[name] = MaterialToJson(m);
  json out = {{"pallet", PalletToJson(scene.pallet)},
              {"parts", parts},
              {"clutter", clutter},
              {"lights", lights},
              {"rig", StereoRigToJson(scene.rig)},
              {"sensor", SensorToJson(scene.sensor)},
              {"render", RenderToJson(scene.render)},
              {"materials", materials}};
  // Written only when present, so the scene files of datasets without sheets keep their bytes.
  if (!scene.printed_sheets.empty()) out["printed_sheets"] = sheets;
  return out;
}

std::string SceneToJson(const Scene& scene) { return SceneToJsonValue(scene).dump(2) + "\n"; }

}  // namespace palletlab::scenes
